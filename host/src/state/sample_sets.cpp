// SampleAssembler: SYNC / arrival grouping, staleness, encoder mapping, q-double-dot filter.
#include "dexmon/state/sample_sets.hpp"

#include <cmath>
#include <limits>

namespace dexmon::state {

AssemblerParams assembler_params(const Config& cfg)
{
    AssemblerParams p;
    const BusConfig& b = cfg.bus;
    p.sync_period_us = std::llround(b.sync_period_s * 1e6);
    p.joint_stale_us = std::llround(b.joint_stale_periods * b.sync_period_s * 1e6);
    p.pressure_stale_us = std::llround(b.pressure_stale_s * 1e6);
    p.partial_after_us = std::llround(b.partial_after_periods * b.sync_period_s * 1e6);
    p.motor_stale_us = 3 * DXM_MOTOR_EVERY_N_SYNC * p.sync_period_us;
    p.no_sync_after_us = p.joint_stale_us;
    p.offset_rad = cfg.encoders.offset_rad;
    p.sign = cfg.encoders.sign;
    return p;
}

void SampleAssembler::start(int64_t now_us) noexcept
{
    if (started_) return;
    started_ = true;
    start_us_ = now_us;
}

int64_t SampleAssembler::joint_stale_at_us(int j) const noexcept
{
    return (latest_[j].seen ? latest_[j].rx_us : start_us_) + p_.joint_stale_us;
}

int64_t SampleAssembler::pressure_stale_at_us() const noexcept
{
    return (pressure_seen_ ? pressure_rx_us_ : start_us_) + p_.pressure_stale_us;
}

bool SampleAssembler::joint_stale(int j, int64_t now_us) const noexcept
{
    return started_ && now_us > joint_stale_at_us(j);
}

bool SampleAssembler::pressure_stale(int64_t now_us) const noexcept
{
    return started_ && now_us > pressure_stale_at_us();
}

void SampleAssembler::open(int64_t t_us, int32_t counter) noexcept
{
    open_ = true;
    open_t_us_ = t_us;
    open_counter_ = counter;
    open_mask_ = 0;
}

void SampleAssembler::close(int64_t closed_us, int64_t trigger_rx_us, SampleSet& out) noexcept
{
    fill(open_t_us_, open_counter_, open_mask_, closed_us, trigger_rx_us, out);
    ++sets_;
    if (out.partial) ++partial_sets_;
    open_ = false;
}

void SampleAssembler::snapshot(int64_t now_us, SampleSet& out) const noexcept { fill(now_us, -1, 0, now_us, 0, out); }

void SampleAssembler::fill(int64_t t_us, int32_t counter, uint8_t mask, int64_t closed_us, int64_t trigger_rx_us,
                           SampleSet& out) const noexcept
{
    out.t_us = t_us;
    out.closed_us = closed_us;
    out.trigger_rx_us = trigger_rx_us;
    out.sync_counter = counter;
    out.present_mask = mask;
    out.partial = mask != (1u << kJoints) - 1;
    for (int j = 0; j < kJoints; ++j) {
        JointSample s = latest_[j];
        s.present = (mask >> j) & 1u;
        s.stale = closed_us > joint_stale_at_us(j);
        s.qdd_rad_s2 = qdd_[j];
        if (s.stale) s.flags |= kFlagStale;
        if (!s.motor_seen || closed_us - s.motor_rx_us > p_.motor_stale_us) s.flags |= kFlagMotorStale;
        out.joints[j] = s;
    }
    out.pressure_pa = pressure_pa_;
    out.oil_temp_c = oil_temp_c_;
    out.pressure_seen = pressure_seen_;
    out.pressure_stale = closed_us > pressure_stale_at_us();
    out.pressure_fault = pressure_fault_;
}

bool SampleAssembler::on_sync(int32_t counter, int64_t rx_us, SampleSet& out) noexcept
{
    start(rx_us);
    bool closed = false;
    if (open_) {
        close(rx_us, 0, out);
        closed = true;
    }
    mode_ = Mode::SYNC;
    any_sync_ = true;
    last_sync_us_ = rx_us;
    first_js_us_ = -1;
    open(rx_us, counter);
    return closed;
}

int64_t SampleAssembler::sync_dt_us(int32_t prev_counter, int32_t counter, int64_t rx_dt_us) const noexcept
{
    const int64_t wrap = DXM_SYNC_COUNTER_MAX, period = p_.sync_period_us;
    // the usual case, the next SYNC less than half a wrap after: one period, no division
    if (counter == prev_counter + 1 && rx_dt_us < wrap / 2 * period) return period;
    const int64_t steps = dxm_sync_steps(unsigned(prev_counter), unsigned(counter));
    const int64_t by_rx = (rx_dt_us + period / 2) / period; // periods by the receive times
    const int64_t n = steps + wrap * ((by_rx - steps + wrap / 2) / wrap);
    return n > 0 ? n * period : rx_dt_us;
}

void SampleAssembler::store_joint(const adapter::Reading& r, int64_t rx_us) noexcept
{
    int j = r.joint - 1;
    JointSample& s = latest_[j];
    double sign = p_.sign[j] < 0 ? -1.0 : 1.0;
    s.q_rad = sign * (r.a - p_.offset_rad[j]);
    s.qd_rad_s = sign * r.b;
    s.flags = uint16_t((s.flags & ~r.flags_mask) | (r.flags & r.flags_mask));
    s.drive_fault = r.fault;
    s.seen = true;
    s.rx_us = rx_us;
    // sample time: the SYNC instant when the frame belongs to a SYNC set, else its arrival
    const bool in_sync_set = open_ && mode_ == Mode::SYNC;
    int64_t t = in_sync_set ? open_t_us_ : rx_us;
    const int32_t counter = in_sync_set ? open_counter_ : -1;
    sample_t_us_[j] = t;
    if (have_prev_[j]) {
        int64_t dt_us = t - prev_t_us_[j];
        if (dt_us == 0) return; // a repeat within one set: keep the estimate
        if (counter > 0 && prev_counter_[j] > 0 && dt_us > 0) dt_us = sync_dt_us(prev_counter_[j], counter, dt_us);
        if (dt_us > 0 && dt_us <= p_.joint_stale_us) {
            double dt = double(dt_us) * 1e-6;
            double raw = (s.qd_rad_s - prev_qd_[j]) / dt;
            if (dt_us != gain_dt_us_) {
                double tau = 1.0 / (2.0 * M_PI * p_.qdd_cutoff_hz);
                gain_ = dt / (dt + tau);
                gain_dt_us_ = dt_us;
            }
            qdd_[j] += gain_ * (raw - qdd_[j]);
        } else {
            qdd_[j] = 0.0;
        }
    }
    have_prev_[j] = true;
    prev_qd_[j] = s.qd_rad_s;
    prev_t_us_[j] = t;
    prev_counter_[j] = counter;
}

bool SampleAssembler::on_joint(const adapter::Reading& r, int64_t rx_us, SampleSet& out) noexcept
{
    start(rx_us);
    const uint8_t joint = r.joint;
    if (joint < 1 || joint > kJoints) return false;
    uint8_t bit = uint8_t(1u << (joint - 1));
    if (mode_ == Mode::UNKNOWN && first_js_us_ < 0) first_js_us_ = rx_us;
    // JOINT_STATE keeps coming without SYNC: group by arrival
    if ((mode_ == Mode::SYNC && rx_us - last_sync_us_ > p_.no_sync_after_us) ||
        (mode_ == Mode::UNKNOWN && rx_us - first_js_us_ > p_.no_sync_after_us)) {
        mode_ = Mode::ARRIVAL;
        first_js_us_ = -1;
    }
    bool closed = false;
    if (mode_ == Mode::ARRIVAL) {
        if (open_ && ((open_mask_ & bit) || rx_us - open_t_us_ >= p_.sync_period_us / 2)) {
            close(rx_us, 0, out);
            closed = true;
        }
        if (!open_) open(rx_us, -1);
    }
    if (!open_) { // SYNC mode between sets, or UNKNOWN: keep the value only
        ++orphans_;
        store_joint(r, rx_us);
        return closed;
    }
    store_joint(r, rx_us);
    open_mask_ |= bit;
    if (open_mask_ == (1u << kJoints) - 1) {
        close(rx_us, rx_us, out);
        return true; // (closed is false here: a set just opened by a repeat cannot be full)
    }
    return closed;
}

void SampleAssembler::on_motor(const adapter::Reading& r, int64_t rx_us) noexcept
{
    start(rx_us);
    if (r.joint < 1 || r.joint > kJoints) return;
    int j = r.joint - 1;
    JointSample& s = latest_[j];
    double sign = p_.sign[j] < 0 ? -1.0 : 1.0;
    s.motor_current_a = sign * r.a;
    s.motor_speed_rad_s = sign * r.b;
    s.winding_temp_c = r.c;
    s.motor_seen = true;
    s.flags = uint16_t((s.flags & ~r.flags_mask) | (r.flags & r.flags_mask));
    s.motor_rx_us = rx_us;
}

void SampleAssembler::on_pressure(const adapter::Reading& r, int64_t rx_us) noexcept
{
    start(rx_us);
    pressure_seen_ = true;
    pressure_pa_ = r.a;
    oil_temp_c_ = r.b;
    pressure_fault_ = r.fault;
    pressure_rx_us_ = rx_us;
}

int64_t SampleAssembler::next_deadline_us() const noexcept
{
    return open_ ? open_t_us_ + p_.partial_after_us : std::numeric_limits<int64_t>::max();
}

bool SampleAssembler::advance(int64_t now_us, SampleSet& out) noexcept
{
    start(now_us);
    if (!open_ || now_us < open_t_us_ + p_.partial_after_us) return false;
    close(open_t_us_ + p_.partial_after_us, 0, out);
    return true;
}

bool SampleAssembler::sync_seen(int64_t now_us) const noexcept
{
    return any_sync_ && now_us - last_sync_us_ <= p_.no_sync_after_us;
}

} // namespace dexmon::state
