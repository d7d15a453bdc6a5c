// dexmond core: frames -> bus monitor -> sample sets -> model -> validity, messages, alarms.
#include "dexmon/daemon/core.hpp"

#include "dexmon/adapter/canopen_adapter.hpp"

#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <limits>

namespace dexmon::daemon {

Core::Core(const Config& cfg, ModelPort& model, publish::Sink& sink, LogPort& log, const std::string& source_name,
           publish::LatencyWindow* latency, MonoClockNs clock, const alarm::Table& alarms)
    : model_(model), sink_(sink), log_(log), latency_(latency), clock_(clock), adapter_(adapter::make_adapter(cfg)),
      bus_(*adapter_), alarms_(alarms, *this), msg_(source_name, *adapter_)
{
    configure(cfg);
}

void Core::configure(const Config& cfg)
{
    asm_.set_params(state::assembler_params(cfg));
    bus_.set_node_lost_us(std::llround(cfg.bus.node_lost_s * 1e6));
    decimation_ = cfg.publish.dexterity_decimation < 1 ? 1 : cfg.publish.dexterity_decimation;
    status_period_us_ = std::llround(cfg.publish.status_period_s * 1e6);
    msg_.set_oil(cfg.oil);
    health_.configure(cfg);
    alarms_.configure(cfg.alarms);
    slot_drops_.assign(size_t(alarms_.size()), 0);
    msg_.set_alarm_settings(alarms_);
    legacy_ack_ = cfg.commands.legacy_ack;
    verifier_.set_window(std::llround(cfg.commands.window_s * 1e6));
    shelve_max_us_ = std::llround(cfg.commands.shelve_max_s * 1e6);
    engineer_shelve_max_us_ = std::llround(cfg.commands.engineer_shelve_max_s * 1e6);
    suppression_ = cfg.suppression;
    launch_recovery_.hold_us = std::llround(cfg.suppression.launch_recovery_hold_s * 1e6);
    lag_bound_us_ = std::llround(cfg.live.lag_bound_s * 1e6);
}

void Core::set_source_stats(const can::SourceStats& s) noexcept
{
    src_ = s;
    if (s.lag_us > lag_max_us_) lag_max_us_ = s.lag_us;
    if (s.lag_us > lag_bound_us_)
        lagging_ = true;
    else if (s.lag_us == 0)
        lagging_ = false; // caught up: the socket was seen empty
}

void Core::reload(const Config& cfg)
{
    configure(cfg);
    if (started_) timeline_.set_status_period(status_period_us_, now_us_);
}

void Core::start(int64_t t) noexcept
{
    started_ = true;
    start_us_ = now_us_ = t;
    last_set_us_ = last_snapshot_us_ = t;
    timeline_.start(t, status_period_us_);
    bus_.start(t);
    asm_.start(t);
    e2e_.reset();
    for (const auto& e : start_events_) journal_event(t, e.first.c_str(), e.second.c_str());
}

alarm::State Core::alarm_state(int32_t code, int32_t instance) const noexcept
{
    int i = alarms_.find(code, instance);
    return i < 0 ? alarm::State::NORMAL : alarms_.slot(i).m.state();
}
bool Core::alarm_active(int32_t code, int32_t instance) const noexcept
{
    int i = alarms_.find(code, instance);
    return i >= 0 && alarms_.slot(i).m.active();
}
int64_t Core::alarm_changed_us(int32_t code, int32_t instance) const noexcept
{
    int i = alarms_.find(code, instance);
    return i < 0 ? 0 : alarms_.slot(i).m.changed_us();
}

int64_t Core::next_deadline_us() const noexcept
{
    if (!started_) return std::numeric_limits<int64_t>::max();
    return timeline_.next_deadline_us(asm_.next_deadline_us());
}

void Core::on_frame(const can::Frame& f) noexcept
{
    if (!started_) start(f.rx_us);
    if (f.rx_us < now_us_) ++late_frames_;
    advance(f.rx_us);
    const state::BusState before = bus_.bus_state();
    const adapter::Decoded& d = bus_.on_frame(f);
    if (bus_.bus_state() != before) { // at the frame's time, not the next tick
        bus_inputs();
        alarms_.update(alarm::kOnBusChange, inputs_, f.rx_us);
    }
    if (!d.accepted()) return;
    if (!first_frame_journaled_ && bus_.last_node_frame_us() >= 0) {
        first_frame_journaled_ = true;
        journal_event(f.rx_us, "first_frame", "the first frame of a node after start");
    }
    for (int i = 0; i < d.n; ++i) {
        const adapter::Reading& r = d.r[size_t(i)];
        bool closed = false;
        switch (r.kind) {
        case adapter::Reading::SYNC: closed = asm_.on_sync(r.counter, f.rx_us, set_); break;
        case adapter::Reading::JOINT: closed = asm_.on_joint(r, f.rx_us, set_); break;
        case adapter::Reading::MOTOR: asm_.on_motor(r, f.rx_us); break;
        case adapter::Reading::PRESSURE: asm_.on_pressure(r, f.rx_us); break;
        case adapter::Reading::NMT: break; // the bus monitor's
        case adapter::Reading::EMCY: emcy(r, f.rx_us); break;
        }
        if (closed) process_set(set_, false);
    }
}

// An emergency (CiA 301) is said in the log, its code named.
void Core::emcy(const adapter::Reading& r, int64_t t) noexcept
{
    char who[24] = "the pressure node";
    if (r.joint) std::snprintf(who, sizeof who, "joint %u", unsigned(r.joint));
    char text[160];
    std::snprintf(text, sizeof text, "EMCY from %s: error code 0x%04X (%s), error register 0x%02X", who, r.code,
                  adapter::emcy_name(r.code), r.error_register);
    log_.event(t, text);
}

void Core::advance(int64_t now_us) noexcept
{
    if (now_us <= 0) return;
    if (!started_) start(now_us);
    const int64_t gap_tick = timeline_.gap_tick_us(now_us);
    if (gap_tick >= 0) alarm_tick(gap_tick);
    timeline_.skip_gaps(now_us);
    for (;;) {
        int64_t t = 0;
        const Timeline::Due due = timeline_.next(asm_.next_deadline_us(), now_us, t);
        if (due == Timeline::Due::NONE) break;
        if (due == Timeline::Due::SET) {
            if (asm_.advance(t, set_)) process_set(set_, false);
        } else if (due == Timeline::Due::TICK) {
            alarm_tick(t);
            timeline_.ticked();
        } else {
            publish_status(t);
            timeline_.reported();
        }
    }
    if (now_us > now_us_) now_us_ = now_us;
}

// One log line per change of grouping mode, at most one a second (a flapping bus is
// summarised: the line says how many changes it stands for). On the alarm tick (changed
// false) the changes held back are said once their second is over.
void Core::log_sync_mode(int64_t t, bool changed) noexcept
{
    const bool s = asm_.sync_present();
    int64_t changes = 0;
    if (changed) {
        if (sync_logged_ && s == sync_state_) return;
        const bool first = !sync_logged_;
        sync_logged_ = true;
        sync_state_ = s;
        if (first && s) return; // the normal start: nothing to say
        if (!mode_log_.admit(t)) return;
        changes = mode_log_.suppressed() + 1;
    } else if ((changes = mode_log_.flush(t)) == 0) {
        return;
    }
    char text[160];
    int n = std::snprintf(text, sizeof text, "%s",
                          s ? "SYNC present: grouping sample sets by SYNC" : "no SYNC on the bus: grouping by arrival");
    if (changes > 1)
        std::snprintf(text + n, sizeof text - size_t(n), " (%" PRId64 " mode changes in the last second)", changes);
    log_.event(t, text);
}

void Core::process_set(const state::SampleSet& s, bool snapshot) noexcept
{
    if (snapshot) {
        last_snapshot_us_ = s.closed_us;
    } else {
        ++sets_seen_;
        last_set_us_ = s.closed_us;
        log_sync_mode(s.closed_us);
        if (shed(s)) return;
    }
    const double eval_us = evaluate(s);
    // a node is lost for a set when it was lost at the set's sample instant: a set completed
    // late is not blamed for time after it
    bool lost = false;
    for (int n = 0; n < state::kNumNodes; ++n) lost |= bus_.node_lost(n, s.t_us);
    const Validity v = judge(s, res_.out_of_limits, lost, res_.numeric_fault);
    if (!snapshot) health(s, v);
    sink_.joint_state(msg_.joint_state(s, v), s.trigger_rx_us);
    const dexmon_dexterity_t& dex = msg_.dexterity(s, v, res_, visc_, eval_us);
    if (dexterity_due(snapshot, v.valid())) sink_.dexterity(dex, s.trigger_rx_us);
    set_inputs(s, v);
    alarms_.update(alarm::kOnSet, inputs_, s.t_us);
}

double Core::evaluate(const state::SampleSet& s) noexcept
{
    for (int j = 0; j < kJoints; ++j) {
        in_.q_rad[j] = s.joints[size_t(j)].q_rad;
        in_.qd_rad_s[j] = s.joints[size_t(j)].qd_rad_s;
        in_.qdd_rad_s2[j] = s.joints[size_t(j)].qdd_rad_s2;
    }
    in_.pressure_pa = s.pressure_pa;
    in_.oil_temp_c = s.oil_temp_c;
    in_.viscosity_factor = 1.0;
    const estimate::Estimate& e = health_.estimate();
    visc_.measured = health_.measured_in_use();
    visc_.ratio = e.confident ? e.k : 1.0;
    visc_.confident = e.confident;
    const int64_t t0 = clock_ ? clock_() : 0;
    model_.evaluate(in_, res_);
    visc_.i_mean_table_m = res_.i_mean_m;
    if (visc_.measured) {
        in_.viscosity_factor = visc_.ratio;
        model_.evaluate_viscosity(in_, res_);
    }
    const int64_t t1 = clock_ ? clock_() : 0;
    ++evaluations_;
    const double us = double(t1 - t0) * 1e-3;
    eval_times_.add(us);
    return us;
}

// While dexmond lags (set_source_stats), a set less than kShedKeepUs after the last one kept
// is shed whole: counted, nothing evaluated or published for it.
bool Core::shed(const state::SampleSet& s) noexcept
{
    if (lagging_ && s.t_us - last_kept_us_ < kShedKeepUs && s.t_us >= last_kept_us_) {
        ++sets_shed_;
        return true;
    }
    last_kept_us_ = s.t_us;
    return false;
}

// A JOINT_MOTOR round that moved the estimate is published on ACTUATOR.
void Core::health(const state::SampleSet& s, const Validity& v) noexcept
{
    if (health_.on_set(s, v, in_, res_)) sink_.actuator(msg_.actuator(health_));
}

// DEXTERITY goes out for a snapshot, every decimation-th set, and on a change of validity.
bool Core::dexterity_due(bool snapshot, bool valid) noexcept
{
    if (!(snapshot || (sets_seen_ - 1) % decimation_ == 0 || !have_pub_ || valid != last_pub_valid_)) return false;
    have_pub_ = true;
    last_pub_valid_ = valid;
    return true;
}

void Core::set_inputs(const state::SampleSet& s, const Validity& v) noexcept
{
    inputs_.set_valid = v.valid();
    inputs_.i_mean_m = res_.i_mean_m;
    for (int j = 0; j < kJoints; ++j) {
        const double dry = res_.tau_mod_dry_nm[j];
        inputs_.torque_fraction[size_t(j)] = dry > 0 ? res_.tau_mod_nm[j] / dry : 0.0;
    }
    inputs_.manipulability_m3 = res_.manipulability_m3;
    inputs_.condition_number = res_.condition_number;
    inputs_.pressure_ok = s.pressure_seen && !s.pressure_stale && !s.pressure_fault;
    inputs_.pressure_mpa = s.pressure_pa * 1e-6;
    for (int j = 0; j < kJoints; ++j) {
        inputs_.joint_seen[size_t(j)] = s.joints[size_t(j)].seen;
        inputs_.drive_fault[size_t(j)] = s.joints[size_t(j)].drive_fault;
    }
    for (int j = 0; j < kJoints; ++j)
        inputs_.motor_disabled[size_t(j)] =
            s.joints[size_t(j)].seen && !(v.flags[size_t(j)] & state::kFlagMotorEnabled);
    const bool in_band = inputs_.pressure_ok && inputs_.pressure_mpa >= suppression_.launch_recovery_mpa[0] &&
                         inputs_.pressure_mpa <= suppression_.launch_recovery_mpa[1];
    inputs_.launch_recovery = launch_recovery_.step(in_band, s.t_us);
    const estimate::Estimate& e = health_.estimate();
    inputs_.viscosity_confident = e.confident;
    inputs_.viscosity_ratio = e.k;
    for (int j = 0; j < kJoints; ++j) {
        inputs_.friction_identified[size_t(j)] = e.joint[size_t(j)].friction_identified;
        inputs_.friction_factor[size_t(j)] = health_.friction_factor(j);
    }
}

// The per-node facts of a tick: awaited, lost, pre-operational; the bus's silence; the journal.
void Core::node_inputs(int64_t t) noexcept
{
    for (int n = 0; n < state::kNumNodes; ++n) {
        inputs_.node_lost[size_t(n)] = bus_.node_lost(n, t);
        inputs_.node_awaited[size_t(n)] = !bus_.node_heard(n);
        inputs_.node_preoperational[size_t(n)] = bus_.node_nmt_state(n) == int8_t(DXM_NMT_PRE_OPERATIONAL);
    }
    const int64_t last = bus_.last_node_frame_us();
    inputs_.bus_silence_s = last < 0 ? std::nan("") : double(t - last) * 1e-6;
    inputs_.journal_failed = journal_ && journal_->health() == journal::Health::FAILED;
}

void Core::bus_inputs() noexcept
{
    inputs_.bus_off = bus_.bus_state() == state::BusState::BUS_OFF;
    inputs_.error_passive = bus_.bus_state() == state::BusState::ERROR_PASSIVE;
}

void Core::alarm_tick(int64_t t) noexcept
{
    for (int j = 0; j < kJoints; ++j) inputs_.joint_stale[size_t(j)] = asm_.joint_stale(j, t);
    inputs_.pressure_stale = asm_.pressure_stale(t);
    node_inputs(t);
    bus_inputs();
    // the interface state as of t (a tick may run late, after the source saw a change)
    inputs_.interface_up = t >= src_.interface_changed_us ? src_.interface_up : !src_.interface_up;
    inputs_.e2e_errors_per_s = e2e_.tick(bus_.e2e_errors());
    inputs_.monitor_lagging = lagging_;
    drops_.tick(t, src_.kernel_drops);
    alarms_.update(alarm::kOnTick, inputs_, t);
    log_sync_mode(t, false);
    flush_rejections(t);
    if (t - last_set_us_ >= kSnapshotUs && t - last_snapshot_us_ >= kSnapshotUs) {
        state::SampleSet snap;
        asm_.snapshot(t, snap);
        process_set(snap, true);
    }
}

int Core::ack(int32_t code, int32_t instance, int64_t now_us) noexcept
{
    return alarms_.ack(code, instance, now_us < now_us_ ? now_us_ : now_us);
}

void Core::alarm_changed(const alarm::Slot& s, int64_t t_us) noexcept
{
    const size_t i = size_t(&s - &alarms_.slot(0));
    if (i < slot_drops_.size()) slot_drops_[i] = drops_.recent(src_.kernel_drops);
    const dexmon_alarm_t& m = msg_.alarm(s, i < slot_drops_.size() ? slot_drops_[i] : 0);
    char text[320];
    std::snprintf(text, sizeof text, "alarm %s [%s] %s", alarm::severity_name(s.m.params().severity),
                  alarm::state_name(s.m.state()), m.text);
    log_.event(t_us, text);
    if (journal_) journal_->transition(m, s.m.snapshot()); // before it is published
    sink_.alarm(m);
    verdicts_.changed(m.code, m.instance, m.state); // while a command is applied
}

void Core::publish_status(int64_t now_us) noexcept
{
    if (!started_) start(now_us);
    StatusFacts f;
    f.utime_us = now_us;
    f.start_us = start_us_;
    f.bus = &bus_;
    f.assembler = &asm_;
    f.source = &src_;
    f.evaluations = evaluations_;
    publish::LatencyWindow::Figures lat;
    if (latency_) {
        lat = latency_->take();
        f.latency = &lat;
    }
    f.eval_time_p50_us = eval_times_.median();
    f.lag_max_us = lag_max_us_;
    f.sets_shed = sets_shed_;
    lag_max_us_ = src_.lag_us; // the next period starts at the current lag
    f.commands = &commands_;
    if (journal_) {
        f.journal_state = int8_t(journal_->health());
        f.journal_error = journal_->error();
        f.journal_writes = journal_->writes();
        f.journal_failures = journal_->failures();
    }
    sink_.status(msg_.status(f));
    for (int i = 0; i < alarms_.size(); ++i)
        if (alarms_.slot(i).m.state() != alarm::State::NORMAL)
            sink_.alarm(msg_.alarm(alarms_.slot(i), slot_drops_[size_t(i)]));
}

} // namespace dexmon::daemon
