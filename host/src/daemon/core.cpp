// dexmond core: frames -> bus monitor -> sample sets -> evaluator -> alarms -> Sink.
#include "dexmon/daemon/core.hpp"

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

namespace dexmon::daemon {
namespace {

enum Code : int32_t {
    DEXTERITY_LOW = 1, TORQUE_BOUND_EXHAUSTED = 2, SENSOR_STALE = 3, NODE_LOST = 4, E2E_ERRORS = 5,
    CAN_BUS_OFF = 6, CAN_ERROR_PASSIVE = 7, DEPTH_RATING = 8, NEAR_SINGULAR = 9, CAN_INTERFACE_DOWN = 10,
};

alarm::Severity severity_of(Severity s)
{
    switch (s) {
    case Severity::info: return alarm::Severity::ADVISORY;
    case Severity::warning: return alarm::Severity::WARNING;
    case Severity::critical: return alarm::Severity::CRITICAL;
    }
    return alarm::Severity::WARNING;
}

alarm::Params params_of(const AlarmConfig& a, alarm::Direction dir, double threshold, double deadband)
{
    alarm::Params p;
    p.enabled = a.enabled;
    p.direction = dir;
    p.threshold = threshold;
    p.deadband = deadband;
    p.on_delay_us = std::llround(a.on_delay_s * 1e6);
    p.off_delay_us = std::llround(a.off_delay_s * 1e6);
    p.severity = severity_of(a.severity);
    return p;
}

alarm::Params boolean_params(const AlarmConfig& a) { return params_of(a, alarm::Direction::HIGH, 0.5, 0.0); }

char* mut(const char* s) { return const_cast<char*>(s); }

} // namespace

Core::Core(const Config& cfg, const ArmModel& model, publish::Sink& sink, const std::string& source_name,
           publish::LatencyWindow* latency, MonoClockNs clock)
    : sink_(sink), latency_(latency), clock_(clock)
{
    std::snprintf(source_, sizeof source_, "%s", source_name.c_str());
    // alarm slots, fixed for the life of the core
    i_dex_warn_ = add_slot(DEXTERITY_LOW, 1, "DEXTERITY_LOW", "m");
    i_dex_crit_ = add_slot(DEXTERITY_LOW, 2, "DEXTERITY_LOW", "m");
    i_torque_ = add_slot(TORQUE_BOUND_EXHAUSTED, 1, "TORQUE_BOUND_EXHAUSTED", "1");
    for (int j = 2; j <= kJoints; ++j) add_slot(TORQUE_BOUND_EXHAUSTED, j, "TORQUE_BOUND_EXHAUSTED", "1");
    i_stale_ = add_slot(SENSOR_STALE, 1, "SENSOR_STALE", "1");
    for (int j = 2; j <= kJoints; ++j) add_slot(SENSOR_STALE, j, "SENSOR_STALE", "1");
    add_slot(SENSOR_STALE, DXM_NODE_PRESSURE, "SENSOR_STALE", "1");
    i_lost_ = add_slot(NODE_LOST, state::kNodeIds[0], "NODE_LOST", "1");
    for (int n = 1; n < state::kNumNodes; ++n) add_slot(NODE_LOST, state::kNodeIds[size_t(n)], "NODE_LOST", "1");
    i_e2e_ = add_slot(E2E_ERRORS, -1, "E2E_ERRORS", "1/s");
    i_bus_off_ = add_slot(CAN_BUS_OFF, -1, "CAN_BUS_OFF", "1");
    i_passive_ = add_slot(CAN_ERROR_PASSIVE, -1, "CAN_ERROR_PASSIVE", "1");
    i_depth_ = add_slot(DEPTH_RATING, -1, "DEPTH_RATING", "MPa");
    i_singular_ = add_slot(NEAR_SINGULAR, -1, "NEAR_SINGULAR", "1");
    i_iface_ = add_slot(CAN_INTERFACE_DOWN, -1, "CAN_INTERFACE_DOWN", "1");
    configure(cfg);
    eval_ = std::make_unique<Evaluator>(model, cfg);

    // message storage
    js_.num_joints = kJoints;
    js_.q_rad = jsa_.q;
    js_.qd_rad_s = jsa_.qd;
    js_.qdd_rad_s2 = jsa_.qdd;
    js_.motor_current_a = jsa_.cur;
    js_.motor_speed_rad_s = jsa_.spd;
    js_.winding_temp_c = jsa_.temp;
    js_.flags = jsa_.flags;
    js_.valid = jsa_.valid;
    dex_.num_joints = kJoints;
    dex_.tau_v_nm = dxa_.tau_v;
    dex_.tau_vref_nm = dxa_.tau_vref;
    dex_.qd_lim_rad_s = dxa_.qd_lim;
    dex_.tau_mod_nm = dxa_.tau_mod;
    dex_.oil = oil_;
    dex_.sync_counter = -1;
    st_.source = source_;
    st_.num_ids = state::kNumIds;
    for (int i = 0; i < state::kNumIds; ++i) sta_.can_id[i] = int16_t(state::kProtocolIds[size_t(i)]);
    st_.can_id = sta_.can_id;
    st_.frames_ok = sta_.ok;
    st_.frames_ok_some_lost = sta_.ok_some_lost;
    st_.frames_lost = sta_.lost;
    st_.frames_repeated = sta_.repeated;
    st_.frames_wrong_crc = sta_.wrong_crc;
    st_.frames_invalid = sta_.invalid;
    st_.num_nodes = state::kNumNodes;
    for (int n = 0; n < state::kNumNodes; ++n) sta_.node_id[n] = int8_t(state::kNodeIds[size_t(n)]);
    st_.node_id = sta_.node_id;
    st_.node_nmt_state = sta_.nmt;
    st_.node_lost = sta_.lost_flag;
    al_.text = text_;
}

int Core::add_slot(int32_t code, int32_t instance, const char* name, const char* unit)
{
    Slot& s = slots_[size_t(n_slots_)];
    s.code = code;
    s.instance = instance;
    s.name = name;
    s.unit = unit;
    return n_slots_++;
}

void Core::configure(const Config& cfg)
{
    asm_.set_params(state::assembler_params(cfg));
    bus_.set_node_lost_us(std::llround(cfg.bus.node_lost_s * 1e6));
    decimation_ = cfg.publish.dexterity_decimation < 1 ? 1 : cfg.publish.dexterity_decimation;
    status_period_us_ = std::max<int64_t>(std::llround(cfg.publish.status_period_s * 1e6), kTickUs);
    std::snprintf(oil_, sizeof oil_, "%s", cfg.oil.c_str());

    const AlarmsConfig& a = cfg.alarms;
    using alarm::Direction;
    alarm::Params w = params_of(a.dexterity_low, Direction::LOW, a.dexterity_low.threshold, a.dexterity_low.deadband);
    w.severity = alarm::Severity::WARNING;
    alarm::Params c = params_of(a.dexterity_low, Direction::LOW, a.dexterity_low.critical, a.dexterity_low.deadband);
    c.severity = alarm::Severity::CRITICAL;
    auto set = [this](int i, const alarm::Params& p) {
        slots_[size_t(i)].m.set_params(p);
        slots_[size_t(i)].threshold = p.threshold;
    };
    set(i_dex_warn_, w);
    set(i_dex_crit_, c);
    const AlarmConfig& t = a.torque_bound_exhausted;
    for (int j = 0; j < kJoints; ++j) set(i_torque_ + j, params_of(t, Direction::LOW, t.threshold, t.deadband));
    for (int k = 0; k < kJoints + 1; ++k) set(i_stale_ + k, boolean_params(a.sensor_stale));
    for (int n = 0; n < state::kNumNodes; ++n) set(i_lost_ + n, boolean_params(a.node_lost));
    set(i_e2e_, params_of(a.e2e_errors, Direction::HIGH, a.e2e_errors.threshold, a.e2e_errors.deadband));
    set(i_bus_off_, boolean_params(a.can_bus_off));
    set(i_passive_, boolean_params(a.can_error_passive));
    set(i_depth_, params_of(a.depth_rating, Direction::HIGH, a.depth_rating.threshold, a.depth_rating.deadband));
    set(i_singular_, params_of(a.near_singular, Direction::HIGH, 1.0, a.near_singular.deadband));
    manip_min_ = a.near_singular.threshold;
    cond_max_ = a.near_singular.condition_max;
    alarm::Params iface;
    iface.severity = alarm::Severity::CRITICAL;
    set(i_iface_, iface);
}

void Core::reload(const Config& cfg, const ArmModel& model)
{
    auto e = std::make_unique<Evaluator>(model, cfg);
    configure(cfg);
    eval_ = std::move(e);
    if (started_) next_status_us_ = std::min(next_status_us_, now_us_ + status_period_us_);
}

void Core::start(int64_t t) noexcept
{
    started_ = true;
    start_us_ = now_us_ = t;
    last_set_us_ = last_snapshot_us_ = t;
    next_tick_us_ = t;
    next_status_us_ = t + status_period_us_;
    bus_.start(t);
    asm_.start(t);
    e2e_ring_.fill(0);
}

int Core::find(int32_t code, int32_t instance) const noexcept
{
    for (int i = 0; i < n_slots_; ++i)
        if (slots_[size_t(i)].code == code && slots_[size_t(i)].instance == instance) return i;
    return -1;
}

alarm::State Core::alarm_state(int32_t code, int32_t instance) const noexcept
{
    int i = find(code, instance);
    return i < 0 ? alarm::State::NORMAL : slots_[size_t(i)].m.state();
}
bool Core::alarm_active(int32_t code, int32_t instance) const noexcept
{
    int i = find(code, instance);
    return i >= 0 && slots_[size_t(i)].m.active();
}
int64_t Core::alarm_changed_us(int32_t code, int32_t instance) const noexcept
{
    int i = find(code, instance);
    return i < 0 ? 0 : slots_[size_t(i)].m.changed_us();
}

int64_t Core::next_deadline_us() const noexcept
{
    if (!started_) return std::numeric_limits<int64_t>::max();
    return std::min({asm_.next_deadline_us(), next_tick_us_, next_status_us_});
}

void Core::on_frame(const can::Frame& f) noexcept
{
    if (!started_) start(f.rx_us);
    if (f.rx_us < now_us_) ++late_frames_;
    advance(f.rx_us);
    state::BusState before = bus_.bus_state();
    state::Event ev = bus_.on_frame(f);
    if (bus_.bus_state() != before) bus_alarms(f.rx_us); // at the frame's time, not the next tick
    if (!ev.accepted) return;
    state::SampleSet& set = set_;
    bool closed = false;
    switch (ev.kind) {
    case DXM_KIND_SYNC: closed = asm_.on_sync(ev.sync.counter, f.rx_us, set); break;
    case DXM_KIND_JOINT_STATE: closed = asm_.on_joint_state(ev.index, ev.joint_state, f.rx_us, set); break;
    case DXM_KIND_JOINT_MOTOR: asm_.on_joint_motor(ev.index, ev.joint_motor, f.rx_us); break;
    case DXM_KIND_PRESSURE: asm_.on_pressure(ev.pressure, f.rx_us); break;
    default: break;
    }
    if (closed) process_set(set);
}

void Core::advance(int64_t now_us) noexcept
{
    if (now_us <= 0) return;
    if (!started_) start(now_us);
    // A long silence (a gap in a log, a stopped process): do not replay thousands of ticks.
    if (now_us - next_tick_us_ > 100 * kTickUs) {
        alarm_tick(next_tick_us_);
        next_tick_us_ += (now_us - next_tick_us_) / kTickUs * kTickUs;
    }
    if (now_us - next_status_us_ > 2 * status_period_us_)
        next_status_us_ += (now_us - next_status_us_) / status_period_us_ * status_period_us_;
    for (;;) {
        int64_t ta = asm_.next_deadline_us();
        int64_t t = std::min({ta, next_tick_us_, next_status_us_});
        if (t > now_us) break;
        if (t == ta) {
            if (asm_.advance(t, set_)) process_set(set_);
        } else if (t == next_tick_us_) {
            alarm_tick(t);
            next_tick_us_ += kTickUs;
        } else {
            publish_status(t);
            next_status_us_ += status_period_us_;
        }
    }
    if (now_us > now_us_) now_us_ = now_us;
}

// One stderr line per change of grouping mode, at most one a second (a flapping bus is
// summarised: the next line says how many changes it stands for).
void Core::log_sync_mode(int64_t t) noexcept
{
    bool s = asm_.sync_present();
    if (sync_logged_ && s == sync_state_ && mode_suppressed_ == 0) return;
    bool first = !sync_logged_;
    if (!first && s != sync_state_) ++mode_suppressed_;
    sync_logged_ = true;
    sync_state_ = s;
    if (first && s) return; // the normal start: nothing to say
    if (!first && t - mode_log_us_ < 1000000) return;
    std::fprintf(stderr, "dexmond: t=%" PRId64 " us: %s", t,
                 s ? "SYNC present: grouping sample sets by SYNC" : "no SYNC on the bus: grouping by arrival");
    if (mode_suppressed_ > 1) std::fprintf(stderr, " (%" PRId64 " mode changes in the last second)", mode_suppressed_);
    std::fputc('\n', stderr);
    mode_log_us_ = t;
    mode_suppressed_ = 0;
}

void Core::process_set(const state::SampleSet& s, bool snapshot) noexcept
{
    const int64_t t = s.closed_us;
    if (snapshot) {
        last_snapshot_us_ = t;
    } else {
        ++sets_seen_;
        last_set_us_ = t;
        log_sync_mode(t);
    }
    // the sample instant (SYNC rx time; a snapshot's or an arrival set's own time): a node is
    // lost for a set when it was lost at the instant the set samples; a set completed late is
    // not blamed for time after it
    const int64_t ts = s.t_us;
    uint32_t reasons = s.invalid_reasons;
    for (int n = 0; n < state::kNumNodes; ++n)
        if (bus_.node_lost(n, ts)) reasons |= state::kInvalidNodeLost;

    for (int j = 0; j < kJoints; ++j) {
        in_.q_rad[j] = s.joints[size_t(j)].q_rad;
        in_.qd_rad_s[j] = s.joints[size_t(j)].qd_rad_s;
        in_.qdd_rad_s2[j] = s.joints[size_t(j)].qdd_rad_s2;
    }
    in_.pressure_pa = s.pressure_pa;
    in_.oil_temp_c = s.oil_temp_c;
    int64_t t0 = clock_ ? clock_() : 0;
    eval_->evaluate(in_, res_);
    int64_t t1 = clock_ ? clock_() : 0;
    ++evaluations_;
    double eval_us = double(t1 - t0) * 1e-3;
    eval_ns_[size_t(eval_n_++ % int64_t(eval_ns_.size()))] = eval_us;
    if (res_.out_of_limits) reasons |= state::kInvalidOutOfLimits;
    const bool valid = reasons == 0;

    // JOINT_STATE, every set
    js_.utime = s.t_us;
    js_.sync_counter = s.sync_counter;
    js_.partial = s.partial;
    for (int j = 0; j < kJoints; ++j) {
        const state::JointSample& q = s.joints[size_t(j)];
        jsa_.q[j] = q.q_rad;
        jsa_.qd[j] = q.qd_rad_s;
        jsa_.qdd[j] = q.qdd_rad_s2;
        jsa_.cur[j] = q.motor_current_a;
        jsa_.spd[j] = q.motor_speed_rad_s;
        jsa_.temp[j] = q.winding_temp_c;
        uint16_t fl = q.flags | ((res_.out_of_limits >> j) & 1u ? state::kFlagOutOfLimits : 0);
        jsa_.flags[j] = int16_t(fl);
        jsa_.valid[j] = q.present && q.seen && !q.stale && !(fl & (state::kFlagEncoderFault | state::kFlagOutOfLimits));
    }
    sink_.joint_state(js_, s.trigger_rx_us);

    // DEXTERITY, decimated (and on every validity change)
    dex_.utime = s.t_us;
    dex_.valid = valid;
    dex_.invalid_reasons = int32_t(reasons);
    dex_.sync_counter = s.sync_counter;
    dex_.pressure_mpa = s.pressure_pa * 1e-6;
    dex_.depth_m = res_.depth_m;
    dex_.oil_temperature_c = s.oil_temp_c;
    dex_.viscosity_cst = res_.nu_cst;
    dex_.viscosity_pa_s = res_.mu_pa_s;
    for (int j = 0; j < kJoints; ++j) {
        dxa_.tau_v[j] = res_.tau_v_nm[j];
        dxa_.tau_vref[j] = res_.tau_vref_nm[j];
        dxa_.qd_lim[j] = res_.qd_lim_rad_s[j];
        dxa_.tau_mod[j] = res_.tau_mod_nm[j];
    }
    for (int i = 0; i < 3; ++i) {
        dex_.axis_accel_m_s2[i] = res_.axes_m_s2[i];
        for (int k = 0; k < 3; ++k) dex_.axis_dir[i][k] = res_.axis_dirs(k, i);
        dex_.centre_m_s2[i] = res_.centre_m_s2[i];
        dex_.v_max_m_s[i] = res_.v_max_m_s[i];
        dex_.dis_m[i] = res_.dis_m[i];
    }
    dex_.i_mean_m = res_.i_mean_m;
    dex_.manipulability_m3 = res_.manipulability_m3;
    dex_.condition_number = res_.condition_number;
    dex_.eval_time_us = eval_us;
    if (snapshot || (sets_seen_ - 1) % decimation_ == 0 || !have_pub_ || valid != last_pub_valid_) {
        sink_.dexterity(dex_, s.trigger_rx_us);
        have_pub_ = true;
        last_pub_valid_ = valid;
    }

    // value alarms, at the sample instant too: a set completed late by a busy bus or a
    // lagging process does not shift when the condition began
    if (valid) {
        update(i_dex_warn_, res_.i_mean_m, ts);
        update(i_dex_crit_, res_.i_mean_m, ts);
        for (int j = 0; j < kJoints; ++j) {
            double dry = res_.tau_mod_dry_nm[j];
            update(i_torque_ + j, dry > 0 ? res_.tau_mod_nm[j] / dry : 0.0, ts);
        }
        double r_m = manip_min_ > 0 ? (res_.manipulability_m3 > 0 ? manip_min_ / res_.manipulability_m3
                                                                  : std::numeric_limits<double>::infinity())
                                    : 0.0;
        double r_c = res_.condition_number / cond_max_;
        update(i_singular_, std::max(r_m, r_c), ts);
    } else {
        update_invalid(i_dex_warn_, ts);
        update_invalid(i_dex_crit_, ts);
        for (int j = 0; j < kJoints; ++j) update_invalid(i_torque_ + j, ts);
        update_invalid(i_singular_, ts);
    }
    if (s.pressure_seen && !s.pressure_stale && !s.pressure_fault)
        update(i_depth_, s.pressure_pa * 1e-6, ts);
    else
        update_invalid(i_depth_, ts);
}

void Core::alarm_tick(int64_t t) noexcept
{
    for (int j = 0; j < kJoints; ++j) update(i_stale_ + j, asm_.joint_stale(j, t) ? 1.0 : 0.0, t);
    update(i_stale_ + kJoints, asm_.pressure_stale(t) ? 1.0 : 0.0, t);
    for (int n = 0; n < state::kNumNodes; ++n) update(i_lost_ + n, bus_.node_lost(n, t) ? 1.0 : 0.0, t);
    bus_alarms(t);
    // the interface state as of t (a tick may run late, after the source saw a change)
    bool up = t >= src_.interface_changed_us ? src_.interface_up : !src_.interface_up;
    update(i_iface_, up ? 0.0 : 1.0, t);
    // E2E errors over the last 1 s (100 ticks back); during the first second, since the start
    const int64_t n = int64_t(e2e_ring_.size()); // 101
    int64_t cur = bus_.e2e_errors();
    int64_t old = e2e_ticks_ >= n - 1 ? e2e_ring_[size_t((e2e_ticks_ + 1) % n)] : 0;
    e2e_ring_[size_t(e2e_ticks_ % n)] = cur;
    ++e2e_ticks_;
    update(i_e2e_, double(cur - old), t);
    if (mode_suppressed_ && t - mode_log_us_ >= 1000000) log_sync_mode(t);
    if (t - last_set_us_ >= kSnapshotUs && t - last_snapshot_us_ >= kSnapshotUs) {
        state::SampleSet snap;
        asm_.snapshot(t, snap);
        process_set(snap, true);
    }
}

void Core::bus_alarms(int64_t t) noexcept
{
    update(i_bus_off_, bus_.bus_state() == state::BusState::BUS_OFF ? 1.0 : 0.0, t);
    update(i_passive_, bus_.bus_state() == state::BusState::ERROR_PASSIVE ? 1.0 : 0.0, t);
}

void Core::update(int i, double v, int64_t t) noexcept
{
    if (slots_[size_t(i)].m.update(v, t)) emit_alarm(i, t);
}

void Core::update_invalid(int i, int64_t t) noexcept
{
    if (slots_[size_t(i)].m.update_invalid(t)) emit_alarm(i, t);
}

int Core::ack(int32_t code, int32_t instance, int64_t now_us) noexcept
{
    if (now_us < now_us_) now_us = now_us_;
    int changed = 0;
    for (int i = 0; i < n_slots_; ++i) {
        Slot& s = slots_[size_t(i)];
        if ((code != -1 && s.code != code) || (instance != -1 && s.instance != instance)) continue;
        if (s.m.ack(now_us)) {
            emit_alarm(i, now_us);
            ++changed;
        }
    }
    return changed;
}

void Core::fill_alarm(int i) noexcept
{
    const Slot& s = slots_[size_t(i)];
    al_.utime = s.m.changed_us();
    al_.seq = s.seq;
    al_.code = s.code;
    al_.name = mut(s.name);
    al_.instance = s.instance;
    al_.severity = int8_t(s.m.params().severity);
    al_.state = int8_t(s.m.state());
    al_.active = s.m.active();
    al_.value = s.change_value;
    al_.threshold = s.threshold;
    al_.unit = mut(s.unit);
    const char* dir = s.m.params().direction == alarm::Direction::LOW ? "below" : "above";
    char inst[16] = "";
    if (s.instance >= 0) std::snprintf(inst, sizeof inst, " #%d", int(s.instance));
    switch (s.code) {
    case DEXTERITY_LOW:
    case TORQUE_BOUND_EXHAUSTED:
    case E2E_ERRORS:
    case DEPTH_RATING:
    case NEAR_SINGULAR:
    {
        const char* u = std::strcmp(s.unit, "1") == 0 ? "" : s.unit;
        std::snprintf(text_, sizeof text_, "%s%s: %.4g%s%s %s %.4g%s%s", s.name, inst, s.change_value, *u ? " " : "",
                      u, s.m.active() ? dir : "back from", s.threshold, *u ? " " : "", u);
    }
        break;
    default:
        std::snprintf(text_, sizeof text_, "%s%s: %s", s.name, inst, s.m.active() ? "active" : "cleared");
        break;
    }
}

void Core::emit_alarm(int i, int64_t t) noexcept
{
    Slot& s = slots_[size_t(i)];
    s.seq = ++alarm_seq_;
    s.change_value = s.m.last_value();
    fill_alarm(i);
    std::fprintf(stderr, "dexmond: t=%" PRId64 " us: alarm %s [%s] %s\n", t, alarm::severity_name(s.m.params().severity),
                 alarm::state_name(s.m.state()), text_);
    sink_.alarm(al_);
}

void Core::publish_status(int64_t now_us) noexcept
{
    if (!started_) start(now_us);
    st_.utime = now_us;
    st_.uptime_s = double(now_us - start_us_) * 1e-6;
    const auto& c = bus_.counts();
    for (int i = 0; i < state::kNumIds; ++i) {
        sta_.ok[i] = c[size_t(i)].ok;
        sta_.ok_some_lost[i] = c[size_t(i)].ok_some_lost;
        sta_.lost[i] = c[size_t(i)].lost;
        sta_.repeated[i] = c[size_t(i)].repeated;
        sta_.wrong_crc[i] = c[size_t(i)].wrong_crc;
        sta_.invalid[i] = c[size_t(i)].invalid;
    }
    st_.frames_total = bus_.frames_total();
    st_.frames_unknown_id = bus_.frames_unknown_id();
    st_.malformed_lines = src_.malformed_lines;
    st_.kernel_drops = src_.kernel_drops;
    st_.bus_errors = bus_.error_frames();
    st_.bus_state = int8_t(bus_.bus_state());
    st_.interface_reopens = src_.reopens;
    for (int n = 0; n < state::kNumNodes; ++n) {
        sta_.nmt[n] = bus_.node_nmt_state(n);
        sta_.lost_flag[n] = bus_.node_lost(n, now_us);
    }
    st_.sync_present = asm_.sync_seen(now_us);
    st_.sample_sets = asm_.sets();
    st_.sample_sets_partial = asm_.partial_sets();
    st_.evaluations = evaluations_;
    if (latency_) {
        const publish::LatencyWindow::Figures f = latency_->take();
        st_.latency_p50_us = f.p50_us;
        st_.latency_p99_us = f.p99_us;
        st_.latency_max_us = f.max_us;
    }
    size_t ne = size_t(std::min<int64_t>(eval_n_, int64_t(eval_ns_.size())));
    if (ne) {
        std::copy(eval_ns_.begin(), eval_ns_.begin() + long(ne), scratch_.begin());
        std::nth_element(scratch_.begin(), scratch_.begin() + long((ne - 1) / 2), scratch_.begin() + long(ne));
        st_.eval_time_p50_us = scratch_[(ne - 1) / 2];
    } // else: no evaluation this period, keep the last median
    eval_n_ = 0;
    sink_.status(st_);
    for (int i = 0; i < n_slots_; ++i)
        if (slots_[size_t(i)].m.state() != alarm::State::NORMAL) {
            fill_alarm(i);
            sink_.alarm(al_);
        }
}

} // namespace dexmon::daemon
