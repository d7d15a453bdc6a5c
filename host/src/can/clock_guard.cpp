// The clock guard of the CAN sources (clock_guard.hpp): timestamp faults, clock steps, gaps.
#include "dexmon/can/clock_guard.hpp"

#include "dxm_frames.h"

#include <algorithm>

namespace dexmon::can {
namespace {

bool near(int64_t a, int64_t b) noexcept { return a - b <= ClockGuard::kMaxJumpUs && b - a <= ClockGuard::kMaxJumpUs; }

// The SYNC counter (1..240) of a SYNC frame, else -1.
int sync_counter(const Frame& f) noexcept
{
    if (f.is_error || f.is_extended || f.format != FrameFormat::CLASSIC || f.id != ClockGuard::kSyncId || f.dlc < 1)
        return -1;
    return f.data[0] >= 1 && f.data[0] <= DXM_SYNC_COUNTER_MAX ? f.data[0] : -1;
}

} // namespace

void ClockGuard::push(const Frame& f, int64_t where) noexcept
{
    const int64_t c = f.rx_us - offset_us_;
    if (!started_) {
        started_ = true;
        ref_us_ = c;
    }
    if (n_held_ == 0) {
        if (near(c, ref_us_)) {
            Frame g = f;
            g.rx_us = c;
            accept(g, where);
        } else {
            hold(f, where);
        }
        return;
    }
    if (near(c, ref_us_)) { // back on the reference: what was held stood alone
        fault_held();
        Frame g = f;
        g.rx_us = c;
        accept(g, where);
    } else if (near(f.rx_us, cand_last_raw_)) { // on the held run's time base
        hold(f, where);
        decide(false);
    } else {
        fault_held();
        hold(f, where);
    }
}

void ClockGuard::observe(int64_t now_us) noexcept
{
    if (!started_) {
        started_ = true;
        ref_us_ = now_us;
    }
    if (n_held_ == 0 && now_us > ref_us_) ref_us_ = now_us;
}

void ClockGuard::finish() noexcept
{
    if (n_held_ > 0) decide(true);
}

bool ClockGuard::pop(Frame& out) noexcept
{
    if (n_ready_ == 0) return false;
    out = q_[head_].f;
    head_ = (head_ + 1) % kCap;
    --n_ready_;
    return true;
}

bool ClockGuard::pop_event(Event& e) noexcept
{
    if (n_ev_ == 0) return false;
    e = ev_[ev_head_];
    ev_head_ = (ev_head_ + 1) % kEvents;
    --n_ev_;
    return true;
}

// An accepted frame (stamp corrected) becomes ready; it moves the reference, the last gap and
// the SYNC record.
void ClockGuard::accept(Frame f, int64_t where) noexcept
{
    at(n_ready_) = Item{f, where};
    ++n_ready_;
    const int64_t c = f.rx_us;
    if (c >= ref_us_) {
        last_gap_us_ = std::min(c - ref_us_, kMaxJumpUs);
        ref_us_ = c;
    }
    const int counter = sync_counter(f);
    if (counter < 0) return;
    if (n_sync_ > 0) {
        const int64_t dt = c - sync_us_[(n_sync_ - 1) % sync_us_.size()];
        if (dt <= 0 || dt > kMaxJumpUs) n_sync_ = 0; // not a period: start the record anew
    }
    sync_us_[n_sync_ % sync_us_.size()] = c;
    ++n_sync_;
    last_sync_counter_ = counter;
}

void ClockGuard::hold(const Frame& f, int64_t where) noexcept
{
    at(n_ready_ + n_held_) = Item{f, where};
    cand_last_raw_ = n_held_ == 0 ? f.rx_us : std::max(cand_last_raw_, f.rx_us);
    ++n_held_;
}

// Every held frame stood alone: delivered at the reference time.
void ClockGuard::fault_held() noexcept
{
    while (n_held_ > 0) {
        Item& it = at(n_ready_);
        event(Kind::FAULT, it.where, it.f.rx_us - offset_us_ - ref_us_);
        ++faults_;
        it.f.rx_us = ref_us_;
        const int counter = sync_counter(it.f);
        if (counter > 0) last_sync_counter_ = counter;
        --n_held_;
        ++n_ready_;
    }
}

// The held frames, corrected by offset + offset_change, become ready in order.
void ClockGuard::release_held(int64_t offset_change) noexcept
{
    offset_us_ += offset_change;
    while (n_held_ > 0) {
        const Item it = at(n_ready_);
        --n_held_;
        Frame g = it.f;
        g.rx_us -= offset_us_;
        accept(g, it.where);
    }
}

int ClockGuard::first_held_sync() noexcept
{
    for (size_t i = 0; i < n_held_; ++i)
        if (sync_counter(at(n_ready_ + i).f) > 0) return int(i);
    return -1;
}

// The median SYNC period of the record (robust to one missing SYNC), 0 without two SYNCs.
int64_t ClockGuard::sync_period_us() const noexcept
{
    const size_t n = std::min(n_sync_, sync_us_.size());
    if (n < 2) return 0;
    std::array<int64_t, 8> dt{};
    const size_t last = n_sync_ - 1, m = n - 1;
    for (size_t i = 0; i < m; ++i) { // insertion sort of the (at most 8) intervals
        int64_t v = sync_us_[(last - i) % sync_us_.size()] - sync_us_[(last - i - 1) % sync_us_.size()];
        size_t j = i;
        for (; j > 0 && dt[j - 1] > v; --j) dt[j] = dt[j - 1];
        dt[j] = v;
    }
    return dt[m / 2];
}

void ClockGuard::decide(bool at_end) noexcept
{
    const Item& first = at(n_ready_);
    const int64_t c1 = first.f.rx_us - offset_us_;
    if (int(n_held_) < kConfirm) {
        if (at_end) fault_held();
        return;
    }
    const int k = first_held_sync();
    const int counter = k < 0 ? -1 : sync_counter(at(n_ready_ + size_t(k)).f);
    if (c1 > ref_us_ || !bridge_steps_) { // forward: a step only if the bus ran on through it
        if (bridge_steps_ && k < 0 && last_sync_counter_ >= 0 && int(n_held_) < kHold && !at_end)
            return; // wait for a SYNC
        if (!bridge_steps_ || k < 0 || last_sync_counter_ < 0 ||
            counter != dxm_sync_next(uint8_t(last_sync_counter_))) {
            ++gaps_;
            event(Kind::GAP, first.where, c1 - ref_us_);
            release_held(0);
            ref_us_ = cand_last_raw_ - offset_us_; // the run's time is the time now (back too, live)
            return;
        }
    }
    // A step: where does the held run belong? One SYNC period (per counter step) after the
    // last SYNC, if that puts its first frame within kMaxJumpUs after the reference; else the
    // last inter-frame gap after the reference.
    int64_t delta = c1 - (ref_us_ + last_gap_us_);
    const int64_t period = sync_period_us();
    if (counter > 0 && last_sync_counter_ > 0 && period > 0 && n_sync_ > 0) {
        // the same counter again: a whole turn of the counter
        const int steps = int(dxm_sync_steps(unsigned(last_sync_counter_), unsigned(counter)));
        const int periods = steps == 0 ? int(DXM_SYNC_COUNTER_MAX) : steps;
        const int64_t last_sync = sync_us_[(n_sync_ - 1) % sync_us_.size()];
        const int64_t d = (at(n_ready_ + size_t(k)).f.rx_us - offset_us_) - (last_sync + periods * period);
        if (c1 - d >= ref_us_ && c1 - d - ref_us_ <= kMaxJumpUs) delta = d;
    }
    ++steps_;
    event(Kind::STEP, first.where, delta);
    release_held(delta);
}

void ClockGuard::event(Kind k, int64_t where, int64_t jump) noexcept
{
    if (n_ev_ == kEvents) return; // counted by the caller's counter, not kept
    ev_[(ev_head_ + n_ev_) % kEvents] = Event{k, where, jump};
    ++n_ev_;
}

bool RealtimeSteps::update(int64_t realtime_us, int64_t mono_us) noexcept
{
    const int64_t off = realtime_us - mono_us;
    if (!init_) {
        init_ = true;
        last_off_us_ = off;
        return false;
    }
    const int64_t d = off - last_off_us_;
    last_off_us_ = off; // slewing moves it slowly: followed, not bridged
    if (d <= ClockGuard::kMaxJumpUs && d >= -ClockGuard::kMaxJumpUs) return false;
    bridged_us_ += d;
    last_step_us_ = d;
    ++steps_;
    return true;
}

int64_t RealtimeSteps::correct(int64_t realtime_us, int64_t mono_us) const noexcept
{
    if (!init_) return realtime_us;
    const int64_t d = realtime_us - mono_us - last_off_us_;
    const bool step = d > ClockGuard::kMaxJumpUs || d < -ClockGuard::kMaxJumpUs;
    return realtime_us - bridged_us_ - (step ? d : 0);
}

} // namespace dexmon::can
