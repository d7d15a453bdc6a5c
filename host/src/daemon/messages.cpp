// dexmond's LCM messages from plain inputs (messages.hpp).
#include "dexmon/daemon/messages.hpp"

#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <ctime>

#ifndef DEXMON_VERSION
#error "DEXMON_VERSION is not defined (pkg/build.mk passes it)"
#endif

namespace dexmon::daemon {
namespace {

char* mut(const char* s) { return const_cast<char*>(s); }

// The slot's threshold (or deadband), 0 when the slot is missing or disabled (nothing these
// alarms watch is below 0; a NaN would make equal messages compare unequal once decoded).
double slot_setting(const alarm::Bank& b, int32_t code, int32_t instance, bool deadband)
{
    const int i = b.find(code, instance);
    if (i < 0 || !b.slot(i).m.params().enabled) return 0;
    return deadband ? b.slot(i).m.params().deadband : b.slot(i).threshold;
}

} // namespace

Messages::Messages(const std::string& source_name, const adapter::Adapter& bus)
{
    std::snprintf(source_, sizeof source_, "%s", source_name.c_str());
    wire_joint_state_and_dexterity();
    wire_status(bus);
    al_.text = text_;
    al_.operator_id = mut("");
    wire_actuator();
}

void Messages::wire_joint_state_and_dexterity()
{
    js_.num_joints = kJoints;
    publish::wire_arrays(js_, js_store_);
    dex_.num_joints = kJoints;
    publish::wire_arrays(dex_, dex_store_);
    dex_.oil = oil_;
    dex_.sync_counter = -1;
}

void Messages::wire_status(const adapter::Adapter& bus)
{
    st_.source = source_;
    st_.version = mut(DEXMON_VERSION);
    st_.protocol = mut(bus.name());
    st_.num_ids = int16_t(bus.messages().size());
    st_.num_nodes = int8_t(bus.nodes().size());
    st_store_.assign(publish::array_bytes(st_) / sizeof(uint64_t), 0);
    publish::wire_arrays(st_, st_store_);
    for (int i = 0; i < st_.num_ids; ++i) st_.can_id[i] = int16_t(bus.messages()[size_t(i)].can_id);
    for (int n = 0; n < st_.num_nodes; ++n) st_.node_id[n] = int8_t(bus.nodes()[size_t(n)].id);
    st_.journal_error = journal_error_;
}

void Messages::wire_actuator()
{
    ah_.num_joints = kJoints;
    publish::wire_arrays(ah_, ah_store_);
}

void Messages::set_oil(const std::string& oil) { std::snprintf(oil_, sizeof oil_, "%s", oil.c_str()); }

void Messages::set_alarm_settings(const alarm::Bank& bank) noexcept
{
    constexpr int32_t kLow = DEXMON_ALARM_T_CODE_DEXTERITY_LOW;
    dex_.dexterity_low_warning_m = slot_setting(bank, kLow, 1, false);
    dex_.dexterity_low_critical_m = slot_setting(bank, kLow, 2, false);
    dex_.dexterity_low_deadband_m = slot_setting(bank, kLow, 1, true);
    // TORQUE_BOUND_EXHAUSTED has one instance per joint, all from one section: joint 1's.
    dex_.torque_bound_fraction = slot_setting(bank, DEXMON_ALARM_T_CODE_TORQUE_BOUND_EXHAUSTED, 1, false);
}

const dexmon_joint_state_t& Messages::joint_state(const state::SampleSet& s, const Validity& v) noexcept
{
    js_.utime = s.t_us;
    js_.sync_counter = s.sync_counter;
    js_.partial = s.partial;
    for (int j = 0; j < kJoints; ++j) {
        const state::JointSample& q = s.joints[size_t(j)];
        js_.q_rad[j] = q.q_rad;
        js_.qd_rad_s[j] = q.qd_rad_s;
        js_.qdd_rad_s2[j] = q.qdd_rad_s2;
        js_.motor_current_a[j] = q.motor_current_a;
        js_.motor_speed_rad_s[j] = q.motor_speed_rad_s;
        js_.winding_temp_c[j] = q.winding_temp_c;
        js_.flags[j] = int16_t(v.flags[size_t(j)]);
        js_.valid[j] = v.joint_valid[size_t(j)];
    }
    return js_;
}

const dexmon_dexterity_t& Messages::dexterity(const state::SampleSet& s, const Validity& v, const EvalResult& r,
                                              const ViscosityFacts& visc, double eval_time_us) noexcept
{
    dex_.utime = s.t_us;
    dex_.valid = v.valid();
    dex_.invalid_reasons = int32_t(v.reasons);
    dex_.sync_counter = s.sync_counter;
    dex_.pressure_mpa = s.pressure_pa * 1e-6;
    dex_.depth_m = r.depth_m;
    dex_.oil_temperature_c = s.oil_temp_c;
    dex_.viscosity_cst = r.nu_cst;
    dex_.viscosity_pa_s = r.mu_pa_s;
    for (int j = 0; j < kJoints; ++j) {
        dex_.tau_v_nm[j] = r.tau_v_nm[j];
        dex_.tau_vref_nm[j] = r.tau_vref_nm[j];
        dex_.qd_lim_rad_s[j] = r.qd_lim_rad_s[j];
        dex_.tau_mod_nm[j] = r.tau_mod_nm[j];
        dex_.tau_mod_dry_nm[j] = r.tau_mod_dry_nm[j];
    }
    for (int i = 0; i < 3; ++i) {
        dex_.axis_accel_m_s2[i] = r.axes_m_s2[i];
        for (int k = 0; k < 3; ++k) dex_.axis_dir[i][k] = r.axis_dirs(k, i);
        dex_.centre_m_s2[i] = r.centre_m_s2[i];
        dex_.v_max_m_s[i] = r.v_max_m_s[i];
        dex_.dis_m[i] = r.dis_m[i];
    }
    dex_.i_mean_m = r.i_mean_m;
    dex_.manipulability_m3 = r.manipulability_m3;
    dex_.condition_number = r.condition_number;
    dex_.eval_time_us = eval_time_us;
    dex_.viscosity_source = visc.measured ? DEXMON_DEXTERITY_T_VISCOSITY_MEASURED : DEXMON_DEXTERITY_T_VISCOSITY_TABLE;
    dex_.viscosity_table_pa_s = r.mu_table_pa_s;
    dex_.viscosity_ratio = visc.ratio;
    dex_.viscosity_confident = visc.confident;
    dex_.i_mean_table_m = visc.i_mean_table_m;
    return dex_;
}

const dexmon_actuator_health_t& Messages::actuator(const ActuatorHealth& h) noexcept
{
    const estimate::Estimate& e = h.estimate();
    ah_.utime = h.utime();
    ah_.confident = e.confident;
    ah_.steady = e.steady;
    ah_.viscosity_ratio = e.k;
    ah_.viscosity_ratio_se = e.k_se;
    ah_.viscosity_table_pa_s = h.mu_table_pa_s();
    ah_.viscosity_measured_pa_s = e.k * h.mu_table_pa_s();
    ah_.joints_identified = int8_t(e.joints_identified);
    for (int j = 0; j < kJoints; ++j) {
        const estimate::JointEstimate& o = e.joint[size_t(j)];
        ah_.identified[j] = o.identified;
        ah_.friction_identified[j] = o.friction_identified;
        ah_.viscosity_ratio_joint[j] = o.k;
        ah_.viscosity_ratio_joint_se[j] = o.k_se;
        ah_.b_nm_s_rad[j] = o.b_nm_s_rad;
        ah_.tau_v_measured_nm[j] = o.tau_v_nm;
        ah_.seal_friction_nm[j] = o.f_c_nm;
        ah_.seal_friction_se_nm[j] = o.f_c_se_nm;
        ah_.residual_rms_nm[j] = o.residual_rms_nm;
        ah_.samples[j] = o.samples;
    }
    return ah_;
}

// The bus's counters, the source's and the nodes' states of a STATUS.
void Messages::status_bus(const StatusFacts& f) noexcept
{
    const state::BusMonitor& bus = *f.bus;
    const auto& c = bus.counts();
    for (int i = 0; i < st_.num_ids; ++i) {
        st_.frames_ok[i] = c[size_t(i)].ok;
        st_.frames_ok_some_lost[i] = c[size_t(i)].ok_some_lost;
        st_.frames_lost[i] = c[size_t(i)].lost;
        st_.frames_repeated[i] = c[size_t(i)].repeated;
        st_.frames_wrong_crc[i] = c[size_t(i)].wrong_crc;
        st_.frames_invalid[i] = c[size_t(i)].invalid;
    }
    st_.frames_total = bus.frames_total();
    st_.frames_unknown_id = bus.frames_unknown_id();
    st_.malformed_lines = f.source->malformed_lines;
    st_.kernel_drops = f.source->kernel_drops;
    st_.bus_errors = bus.error_frames();
    st_.bus_state = int8_t(bus.bus_state());
    st_.interface_reopens = f.source->reopens;
    st_.read_errors = f.source->read_errors;
    st_.timestamp_faults = f.source->timestamp_faults;
    st_.clock_steps = f.source->clock_steps;
    for (int n = 0; n < state::kNumNodes; ++n) {
        st_.node_nmt_state[n] = bus.node_nmt_state(n);
        st_.node_lost[n] = bus.node_lost(n, f.utime_us);
        st_.node_awaited[n] = !bus.node_heard(n);
        st_.node_heartbeat_age_s[n] = bus.heartbeat_age_s(n, f.utime_us);
    }
}

const dexmon_monitor_status_t& Messages::status(const StatusFacts& f) noexcept
{
    st_.utime = f.utime_us;
    st_.uptime_s = double(f.utime_us - f.start_us) * 1e-6;
    status_bus(f);
    st_.sync_present = f.assembler->sync_seen(f.utime_us);
    st_.sample_sets = f.assembler->sets();
    st_.sample_sets_partial = f.assembler->partial_sets();
    st_.evaluations = f.evaluations;
    if (f.latency) {
        st_.latency_p50_us = f.latency->p50_us;
        st_.latency_p99_us = f.latency->p99_us;
        st_.latency_max_us = f.latency->max_us;
    }
    st_.eval_time_p50_us = f.eval_time_p50_us;
    st_.lag_us = f.source->lag_us;
    st_.lag_max_us = f.lag_max_us;
    st_.sets_shed = f.sets_shed;
    status_operations(f);
    return st_;
}

// The commands' counters and the journal's health of a STATUS.
void Messages::status_operations(const StatusFacts& f) noexcept
{
    if (f.commands) {
        const CommandCounts& c = *f.commands;
        st_.commands_applied = c.applied;
        st_.commands_refused = c.refused;
        st_.commands_rejected_malformed = c.rejected[1];
        st_.commands_rejected_unknown_operator = c.rejected[2];
        st_.commands_rejected_bad_mac = c.rejected[3];
        st_.commands_rejected_expired = c.rejected[4];
        st_.commands_rejected_replayed = c.rejected[5];
        st_.commands_rejected_other_arm = c.rejected[6];
        st_.commands_rejected_seq_ahead = c.rejected[7];
        st_.commands_dropped = c.dropped;
        st_.legacy_acks_applied = c.legacy_applied;
        st_.legacy_acks_ignored = c.legacy_ignored;
    }
    st_.journal_state = f.journal_state;
    std::snprintf(journal_error_, sizeof journal_error_, "%s", f.journal_error ? f.journal_error : "");
    st_.journal_writes = f.journal_writes;
    st_.journal_write_failures = f.journal_failures;
}

namespace {
// "NAME #i: 0.2898 m below 0.3 m" / "back from" (value alarms), "NAME #i: active" / "cleared"
// (state alarms), "NAME #i: no value yet". A change of the condition says what the condition
// did; any other change (an ack, a shelve ...) where the value stands against the threshold.
int condition_text(char* out, size_t room, const alarm::Slot& s)
{
    const alarm::Descriptor& row = *s.row;
    char inst[16] = "";
    if (s.instance >= 0) std::snprintf(inst, sizeof inst, " #%d", int(s.instance));
    if (!s.m.has_value()) return std::snprintf(out, room, "%s%s: no value yet", row.name, inst);
    if (!row.value_alarm())
        return std::snprintf(out, room, "%s%s: %s", row.name, inst, s.change_active ? "active" : "cleared");
    const bool low = row.direction == alarm::Direction::LOW;
    const bool beyond = s.m.cause() == alarm::Cause::CONDITION
                            ? s.change_active
                            : (low ? s.change_value < s.threshold : s.change_value > s.threshold);
    const char* u = std::strcmp(row.unit, "1") == 0 ? "" : row.unit;
    const char* sp = *u ? " " : "";
    return std::snprintf(out, room, "%s%s: %.4g%s%s %s %.4g%s%s", row.name, inst, s.change_value, sp, u,
                         beyond ? (low ? "below" : "above") : "back from", s.threshold, sp, u);
}

// What a state beyond the annunciation adds to the text (messages.hpp).
void state_suffix(char* at, size_t room, const alarm::Slot& s)
{
    const char* op = s.operator_id;
    switch (s.m.state()) {
    case alarm::State::LATCHED: std::snprintf(at, room, "; latched: an ack resets it"); break;
    case alarm::State::SHELVED: {
        const time_t t = time_t(s.m.shelved_until_us() / 1000000);
        tm u{};
        gmtime_r(&t, &u);
        char when[32];
        std::strftime(when, sizeof when, "%Y-%m-%d %H:%M:%S", &u);
        std::snprintf(at, room, "; shelved until %s UTC%s%s", when, *op ? " by " : "", op);
        break;
    }
    case alarm::State::SUPPRESSED: std::snprintf(at, room, "; suppressed by design"); break;
    case alarm::State::OUT_OF_SERVICE:
        std::snprintf(at, room, "; out of service%s%s%s", *op ? " (" : "", op, *op ? ")" : "");
        break;
    default: break;
    }
}
} // namespace

const dexmon_alarm_t& Messages::alarm(const alarm::Slot& s, int64_t kernel_drops) noexcept
{
    const alarm::Descriptor& row = *s.row;
    al_.utime = s.m.changed_us();
    al_.seq = s.seq;
    al_.code = row.code;
    al_.name = mut(row.name);
    al_.instance = s.instance;
    al_.severity = int8_t(s.m.params().severity);
    al_.state = int8_t(s.m.state());
    al_.active = s.change_active;
    al_.value = s.change_value;
    al_.threshold = s.threshold;
    al_.unit = mut(row.unit);
    al_.shelved_until_us = s.m.shelved_until_us();
    al_.cause = int8_t(s.m.cause());
    al_.operator_id = mut(s.operator_id);
    al_.command_seq = s.command_seq;
    const int n = condition_text(text_, sizeof text_, s);
    if (n > 0 && size_t(n) < sizeof text_) state_suffix(text_ + n, sizeof text_ - size_t(n), s);
    const size_t used = std::strlen(text_);
    if (row.needs_frames && kernel_drops > 0 && used < sizeof text_)
        std::snprintf(text_ + used, sizeof text_ - used,
                      "; %" PRId64 " frames dropped by the kernel from dexmond's socket in the last 10 s: the lost "
                      "frames may be dexmond's, not the bus's",
                      kernel_drops);
    return al_;
}

} // namespace dexmon::daemon
