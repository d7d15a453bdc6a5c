// Test helpers of the daemon core: the arm's bus as doc/PROTOCOL.md times it (frames packed by
// the firmware codecs, with faults on request) and a Sink that records what the core publishes.
#pragma once
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <functional>
#include <vector>

#include "dexmon/daemon/core.hpp"
#include "dxm_frames.h"

namespace dexmon::test {

using can::Frame;

constexpr int64_t T0 = 1702460000000000;
struct DexRec {
    int64_t utime;
    bool valid;
    int32_t reasons;
    double i_mean;
};
struct JsRec {
    int64_t utime;
    bool partial;
    double q[6], qd[6], qdd[6];
    int16_t flags[6];
    bool valid[6];
};
struct AlarmRec {
    int64_t utime, seq;
    int32_t code, instance;
    int8_t state, severity;
    bool active;
    double value, threshold;
    int8_t cause = 0;
    int64_t shelved_until = 0;
    std::string op, text;
    int64_t command_seq = 0;
};
inline AlarmRec alarm_rec(const dexmon_alarm_t& m)
{
    AlarmRec r{m.utime, m.seq,       m.code, m.instance, m.state, m.severity, bool(m.active),
               m.value, m.threshold, 0,      0,          "",      "",         0};
    r.cause = m.cause;
    r.shelved_until = m.shelved_until_us;
    r.op = m.operator_id;
    r.text = m.text;
    r.command_seq = m.command_seq;
    return r;
}
struct StatusRec {
    int64_t utime, total, ok_181, sets, evaluations;
    bool sync_present;
    std::array<bool, 7> awaited{};     // node_awaited
    std::array<int64_t, 9> commands{}; // applied, refused, rejected (5), legacy applied, ignored
    int8_t journal_state = 0;
    int64_t lag_us = 0, lag_max_us = 0, sets_shed = 0;
};

struct Recorder : publish::Sink {
    std::vector<DexRec> dex;
    std::vector<JsRec> js;
    std::vector<AlarmRec> alarms;
    std::vector<StatusRec> statuses;
    bool record = true;
    void joint_state(const dexmon_joint_state_t& m, int64_t) override
    {
        if (!record) return;
        JsRec r{m.utime, bool(m.partial), {}, {}, {}, {}, {}};
        for (int j = 0; j < 6; ++j) {
            r.q[j] = m.q_rad[j];
            r.qd[j] = m.qd_rad_s[j];
            r.qdd[j] = m.qdd_rad_s2[j];
            r.flags[j] = m.flags[j];
            r.valid[j] = m.valid[j];
        }
        js.push_back(r);
    }
    void dexterity(const dexmon_dexterity_t& m, int64_t) override
    {
        if (record) dex.push_back({m.utime, bool(m.valid), m.invalid_reasons, m.i_mean_m});
    }
    void status(const dexmon_monitor_status_t& m) override
    {
        if (!record) return;
        StatusRec r{m.utime, m.frames_total, m.frames_ok[1], m.sample_sets, m.evaluations, bool(m.sync_present)};
        for (int n = 0; n < 7; ++n) r.awaited[size_t(n)] = m.node_awaited[n];
        r.commands = {m.commands_applied,
                      m.commands_refused,
                      m.commands_rejected_malformed,
                      m.commands_rejected_unknown_operator,
                      m.commands_rejected_bad_mac,
                      m.commands_rejected_expired,
                      m.commands_rejected_replayed,
                      m.legacy_acks_applied,
                      m.legacy_acks_ignored};
        r.journal_state = m.journal_state;
        r.lag_us = m.lag_us;
        r.lag_max_us = m.lag_max_us;
        r.sets_shed = m.sets_shed;
        statuses.push_back(r);
    }
    void alarm(const dexmon_alarm_t& m) override
    {
        if (record) alarms.push_back(alarm_rec(m));
    }
    std::vector<std::vector<uint8_t>> results; // signed alarm_result_t encodings
    void result(const uint8_t* data, size_t n) override { results.emplace_back(data, data + n); }
    struct ActRec {
        int64_t utime;
        bool confident;
        double ratio, ratio_se, k[6], f_c[6];
        bool identified[6], friction_identified[6];
    };
    std::vector<ActRec> actuators;
    void actuator(const dexmon_actuator_health_t& m) override
    {
        if (!record) return;
        ActRec r{m.utime, bool(m.confident), m.viscosity_ratio, m.viscosity_ratio_se, {}, {}, {}, {}};
        for (int j = 0; j < 6; ++j) {
            r.k[j] = m.viscosity_ratio_joint[j];
            r.f_c[j] = m.seal_friction_nm[j];
            r.identified[j] = m.identified[j];
            r.friction_identified[j] = m.friction_identified[j];
        }
        actuators.push_back(r);
    }
};

Frame to_frame(const dxm_frame_t& d, int64_t t)
{
    Frame f;
    f.id = d.id;
    f.dlc = d.dlc;
    for (int i = 0; i < 8; ++i) f.data[i] = d.data[i];
    f.rx_us = t;
    return f;
}

// The arm's bus as doc/PROTOCOL.md times it, packed by the firmware codecs.
struct Arm {
    double q_deg[6] = {0, 30, -30, 0, 45, 0};
    double qd[6] = {0.05, -0.03, 0.02, 0, 0.04, 0};
    double pressure_mpa = 110.0;
    uint8_t silent_joint = 0;   // 1..6: that joint sends nothing
    uint8_t silent_node = 0;    // 1..6, 16: that node sends no HEARTBEAT
    uint8_t repeat_joint = 0;   // 1..6: that joint's JOINT_STATE goes out twice (E2E: REPEATED)
    bool no_pressure = false;   // the pressure node sends no PRESSURE
    bool silent_bus = false;    // nothing at all on the bus (the period passes)
    uint8_t preop_node = 0;     // 1..6, 16: that node's HEARTBEAT says PRE-OPERATIONAL
    bool motors_enabled = true; // every JOINT_STATE's motor_enabled
    std::vector<Frame> extra;   // frames to send after the next period's (then cleared)
    // JOINT_MOTOR current of joint j (0..5) at joint speed qd, A; unset: 0.1 A x joint number
    std::function<double(int j, double qd)> current_a;
    uint8_t sync = 0, js_c[7] = {}, jm_c[7] = {}, pr_c = 0;
    int64_t k = 0;           // period index
    double base_rad[6] = {}; // set_speed: q = base_rad + qd (t - base_t) from then on
    int64_t base_t[6] = {};
    bool based[6] = {};

    double q_rad(int j, int64_t t) const
    {
        if (based[j]) return base_rad[j] + qd[j] * double(t - base_t[j]) * 1e-6;
        return q_deg[j] * M_PI / 180.0 + qd[j] * double(t - T0) * 1e-6;
    }
    int32_t counts(int j, int64_t t) const { return dxm_rad_to_counts(q_rad(j, t)); }
    // Joint j runs at qd_rad_s from time t on (the position continues).
    void set_speed(int j, double qd_rad_s, int64_t t)
    {
        base_rad[j] = q_rad(j, t);
        base_t[j] = t;
        based[j] = true;
        qd[j] = qd_rad_s;
    }
    // Frames of the next SYNC period, in bus order.
    std::vector<Frame> period()
    {
        std::vector<Frame> out;
        int64_t t = T0 + 2000 * k;
        if (silent_bus) {
            ++k;
            return out;
        }
        dxm_frame_t d;
        sync = uint8_t(sync % 240 + 1);
        dxm_sync_t s{sync};
        dxm_pack_sync(&s, &d);
        out.push_back(to_frame(d, t));
        for (int j = 1; j <= 6; ++j) {
            if (j == silent_joint) continue;
            dxm_joint_state_t js{};
            js.position_counts = counts(j - 1, t);
            js.velocity_e4rad_s = dxm_rad_s_to_velocity(qd[j - 1]);
            js.counter = js_c[j];
            js.motor_enabled = motors_enabled;
            js_c[j] = dxm_counter_next(js_c[j]);
            dxm_pack_joint_state(uint8_t(j), &js, &d);
            out.push_back(to_frame(d, t + 100 * j));
            if (j == repeat_joint) out.push_back(to_frame(d, t + 100 * j));
        }
        if (k % 10 == 0) {
            for (int j = 1; j <= 6; ++j) {
                dxm_joint_motor_t jm{};
                jm.current_ma = current_a ? int16_t(std::lround(current_a(j - 1, qd[j - 1]) * 1000)) : int16_t(100 * j);
                jm.counter = jm_c[j];
                jm_c[j] = dxm_counter_next(jm_c[j]);
                dxm_pack_joint_motor(uint8_t(j), &jm, &d);
                out.push_back(to_frame(d, t + 700 + 100 * j));
            }
            dxm_pressure_t p{};
            p.pressure_kpa = dxm_pa_to_kpa(pressure_mpa * 1e6);
            p.oil_temp_e2c = 250;
            p.counter = pr_c;
            pr_c = dxm_counter_next(pr_c);
            dxm_pack_pressure(&p, &d);
            if (!no_pressure) out.push_back(to_frame(d, t + 1400));
        }
        if (k % 500 == 0) {
            for (uint8_t n : {1, 2, 3, 4, 5, 6, 16}) {
                if (n == silent_node) continue;
                dxm_heartbeat_t h{n == preop_node ? uint8_t(DXM_NMT_PRE_OPERATIONAL) : uint8_t(DXM_NMT_OPERATIONAL)};
                dxm_pack_heartbeat(n, &h, &d);
                out.push_back(to_frame(d, t + 1500 + n));
            }
        }
        out.insert(out.end(), extra.begin(), extra.end());
        extra.clear();
        ++k;
        return out;
    }
};

struct NoLog : daemon::LogPort {
    void event(int64_t, const char*) noexcept override {}
};

// A journal that keeps what it is given (and can be made to fail).
struct FakeJournal : journal::Port {
    journal::Health h = journal::Health::OK;
    std::vector<AlarmRec> transitions;
    std::vector<alarm::Snapshot> snaps;
    std::vector<std::string> commands, events; // "verdict operator changed", "kind: text"
    std::vector<int64_t> seqs;                 // the seq of each authenticated command
    bool transition(const dexmon_alarm_t& m, const alarm::Snapshot& s) noexcept override
    {
        if (h == journal::Health::FAILED) return false;
        transitions.push_back(alarm_rec(m));
        snaps.push_back(s);
        return true;
    }
    bool command(const journal::CommandRecord& c) noexcept override
    {
        if (h == journal::Health::FAILED) return false;
        commands.push_back(std::string(c.verdict) + " " + c.operator_id + " " + std::to_string(c.changed));
        if (c.authenticated) seqs.push_back(c.seq);
        return true;
    }
    bool event(int64_t, const char* kind, const char* text) noexcept override
    {
        if (h == journal::Health::FAILED) return false;
        events.push_back(std::string(kind) + ": " + text);
        return true;
    }
    journal::Health health() const noexcept override { return h; }
    const char* error() const noexcept override { return h == journal::Health::FAILED ? "test: disk full" : ""; }
    int64_t writes() const noexcept override { return int64_t(transitions.size() + commands.size() + events.size()); }
    int64_t failures() const noexcept override { return 0; }
};

// State changes of one alarm (the repeats published with each STATUS keep their seq).
std::vector<AlarmRec> changes(const Recorder& r, int32_t code, int32_t inst)
{
    std::vector<AlarmRec> out;
    int64_t seq = 0;
    for (const AlarmRec& a : r.alarms)
        if (a.code == code && a.instance == inst && a.seq > seq) {
            out.push_back(a);
            seq = a.seq;
        }
    return out;
}
int64_t count_alarms(const Recorder& r, int32_t code, int32_t inst) { return int64_t(changes(r, code, inst).size()); }

} // namespace dexmon::test
