/* Every alarm rule of the table driven active and back through daemon::Core, on made-up
 * model results (a fake ModelPort) and a simulated bus, without the model or LCM linked in:
 * each row's first change is UNACKED at the time its rule, threshold and on-delay imply and
 * its next is RTN_UNACKED at the time the off-delay implies. A test-only alarm added through
 * the descriptor table alone is raised and cleared the same way. */
#include <linux/can/error.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <vector>

#include "daemon_bus.hpp"
#include "dexmon/daemon/core.hpp"

// CMocka last: its fail() macro would clash with the C++ headers.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cstdint>
extern "C" {
#include <cmocka.h>
}

using namespace dexmon;
using namespace dexmon::test;

namespace {

constexpr int64_t kTick = daemon::Timeline::kTickUs;
constexpr double kMu = 0.137; // the made-up table viscosity, Pa s

// The shipped YAML's alarm settings (host/config/deepsea_arm.yaml), written out: the core's
// test does not parse YAML.
alarm::AlarmsConfig shipped_alarms()
{
    const double n = std::nan("");
    using S = alarm::Severity;
    return {
        {"DEXTERITY_LOW", {true, S::WARNING, 0.2, 1.0, {0.30, 0.15, 0.02}}},
        {"TORQUE_BOUND_EXHAUSTED", {true, S::WARNING, 0.2, 1.0, {0.10, 0.02, n}}},
        {"BUS_SILENT", {true, S::CRITICAL, 0.5, 1.0, {0.1, n, n}}},
        {"SENSOR_STALE", {true, S::WARNING, 0.3, 0.5, {n, n, n}}},
        {"NODE_LOST", {true, S::CRITICAL, 0.0, 1.0, {n, n, n}}},
        {"E2E_ERRORS", {true, S::WARNING, 1.0, 5.0, {5.0, 1.0, n}}},
        {"CAN_BUS_OFF", {true, S::CRITICAL, 0.0, 1.0, {n, n, n}}},
        {"CAN_ERROR_PASSIVE", {true, S::WARNING, 0.0, 1.0, {n, n, n}}},
        {"DEPTH_RATING", {true, S::CRITICAL, 0.5, 2.0, {110, 1.0, n}}},
        {"NEAR_SINGULAR", {true, S::WARNING, 0.2, 1.0, {1.0e-3, 100, 0.1}}},
        {"OIL_VISCOSITY_DEVIATION", {true, S::WARNING, 10.0, 10.0, {0.25, 0.05, n}}},
        {"SEAL_FRICTION_HIGH", {true, S::WARNING, 10.0, 10.0, {1.5, 0.1, n}}},
        {"MONITOR_LAGGING", {true, S::WARNING, 0.0, 2.0, {n, n, n}}},
    };
}

// Made-up model results: a healthy arm unless a case changes them.
struct FakeModel : daemon::ModelPort {
    EvalResult r;
    FakeModel() { healthy(); }
    void healthy()
    {
        r.M.setZero(); // no load: the motor current is drag and seal friction alone
        r.nqd_nm.setZero();
        r.W_nm.setZero();
        r.g_nm.setZero();
        r.O_nm.setZero();
        r.mu_table_pa_s = kMu;
        r.i_mean_m = 0.5;
        r.tau_mod_nm.setConstant(10.0);
        r.tau_mod_dry_nm.setConstant(10.0);
        r.manipulability_m3 = 0.05;
        r.condition_number = 5;
        r.out_of_limits = 0;
    }
    void evaluate(const EvalInput&, EvalResult& out) noexcept override { out = r; }
    void evaluate_viscosity(const EvalInput&, EvalResult&) noexcept override {}
};

struct Env {
    FakeModel model;
    Recorder rec;
    NoLog log;
    FakeJournal journal;
    Arm arm;
    daemon::Core core;
    explicit Env(const alarm::Table& t = alarm::table(), const alarm::AlarmsConfig& extra = {})
        : core(config(extra), model, rec, log, "test", nullptr, nullptr, t)
    {
        for (double& v : arm.qd) v = 0;
        arm.pressure_mpa = 50;
        core.attach_journal(&journal);
    }
    static Config config(const alarm::AlarmsConfig& extra)
    {
        Config c; // the shipped actuators (doc/MODEL.md §5, §9)
        c.actuators.ratio = {160, 160, 160, 100, 100, 100};
        c.actuators.efficiency = {0.75, 0.75, 0.75, 0.75, 0.75, 0.75};
        c.actuators.c_v_m3 = {0.12, 0.12, 0.12, 0.12, 0.12, 0.12};
        c.actuators.torque_constant_nm_a = {0.30, 0.60, 0.40, 0.15, 0.15, 0.08};
        c.friction.coulomb_nm = {5, 5, 5, 2, 2, 1};
        c.alarms = shipped_alarms();
        c.alarms.insert(extra.begin(), extra.end());
        return c;
    }
    void run_s(double s)
    {
        for (int i = 0; i < int(std::lround(s * 500)); ++i) {
            const std::vector<Frame> fr = arm.period();
            for (const Frame& f : fr) core.on_frame(f);
            if (fr.empty()) core.advance(now()); // a silent bus: time goes on
        }
    }
    int64_t now() const { return T0 + 2000 * arm.k; } // SYNC time of the next period
};

Frame error_frame(uint32_t cls, uint8_t ctrl, int64_t t)
{
    Frame f;
    f.is_error = true;
    f.id = cls;
    f.dlc = 8;
    f.data[1] = ctrl;
    f.rx_us = t;
    return f;
}

int64_t tick_at_or_after(int64_t t) { return T0 + (t - T0 + kTick - 1) / kTick * kTick; }
int64_t tick_after(int64_t t) { return T0 + (t - T0) / kTick * kTick + kTick; }

// One row: `bad` at t_bad (a period start on the 10 ms tick grid, a PRESSURE and a
// HEARTBEAT period) for bad_s, then `good` at t_good; the times the alarm must go UNACKED and
// RTN_UNACKED, from the rule, the threshold and the delays.
struct Case {
    const char* name;
    int32_t code, instance;
    double bad_s, good_s;
    std::function<void(Env&)> bad, good;
    std::function<int64_t(int64_t t_bad)> t_on;
    std::function<int64_t(int64_t t_bad, int64_t t_good)> t_off;
};

std::vector<Case> cases()
{
    const int32_t DEX = DEXMON_ALARM_T_CODE_DEXTERITY_LOW, TORQUE = DEXMON_ALARM_T_CODE_TORQUE_BOUND_EXHAUSTED,
                  STALE = DEXMON_ALARM_T_CODE_SENSOR_STALE, LOST = DEXMON_ALARM_T_CODE_NODE_LOST,
                  E2E = DEXMON_ALARM_T_CODE_E2E_ERRORS, OFF = DEXMON_ALARM_T_CODE_CAN_BUS_OFF,
                  PASSIVE = DEXMON_ALARM_T_CODE_CAN_ERROR_PASSIVE, DEPTH = DEXMON_ALARM_T_CODE_DEPTH_RATING,
                  SING = DEXMON_ALARM_T_CODE_NEAR_SINGULAR, IFACE = DEXMON_ALARM_T_CODE_CAN_INTERFACE_DOWN,
                  SILENT = DEXMON_ALARM_T_CODE_BUS_SILENT, JOURNAL = DEXMON_ALARM_T_CODE_JOURNAL_FAILED,
                  LAGGING = DEXMON_ALARM_T_CODE_MONITOR_LAGGING;
    auto healthy = [](Env& e) { e.model.healthy(); };
    // value rules run on each set's sample instant (its SYNC): the first set with the new
    // result is the next period's; on-delay 0.2 s, off-delay 1 s
    auto on_02 = [](int64_t t) { return t + 200000; };
    auto off_1 = [](int64_t, int64_t t) { return t + 1000000; };
    return {
        {"I_mean 0.25 m: warning", DEX, 1, 1, 2, [](Env& e) { e.model.r.i_mean_m = 0.25; }, healthy, on_02, off_1},
        {"I_mean 0.10 m: critical", DEX, 2, 1, 2, [](Env& e) { e.model.r.i_mean_m = 0.10; }, healthy, on_02, off_1},
        {"joint 3 tau_mod at 5 % of dry", TORQUE, 3, 1, 2, [](Env& e) { e.model.r.tau_mod_nm[2] = 0.5; }, healthy,
         on_02, off_1},
        {"manipulability 1e-4 m^3 (min 1e-3)", SING, -1, 1, 2, [](Env& e) { e.model.r.manipulability_m3 = 1e-4; },
         healthy, on_02, off_1},
        {"condition number 150 (max 100)", SING, -1, 1, 2, [](Env& e) { e.model.r.condition_number = 150; }, healthy,
         on_02, off_1},
        // the new pressure comes in the period's PRESSURE (+1.4 ms): the next set has it
        {"pressure 115 MPa (rating 110)", DEPTH, -1, 1, 3, [](Env& e) { e.arm.pressure_mpa = 115; },
         [](Env& e) { e.arm.pressure_mpa = 100; }, [](int64_t t) { return t + 2000 + 500000; },
         [](int64_t, int64_t t) { return t + 2000 + 2000000; }},
        // stale 6 ms after joint 3's last frame (the previous period's, +300 us), from the next
        // tick, active after the on-delay 0.3 s; back from the tick at or after its first
        // frame, off-delay 0.5 s
        {"joint 3 silent", STALE, 3, 0.5, 1, [](Env& e) { e.arm.silent_joint = 3; },
         [](Env& e) { e.arm.silent_joint = 0; }, [](int64_t t) { return tick_after(t - 2000 + 300 + 6000) + 300000; },
         [](int64_t, int64_t t) { return tick_at_or_after(t + 300) + 500000; }},
        {"no PRESSURE", STALE, 16, 0.5, 1, [](Env& e) { e.arm.no_pressure = true; },
         [](Env& e) { e.arm.no_pressure = false; },
         [](int64_t t) { return tick_after(t - 20000 + 1400 + 100000) + 300000; },
         [](int64_t, int64_t t) { return tick_at_or_after(t + 1400) + 500000; }},
        // every node silent: the last node frame is the previous period's JOINT_STATE 6
        // (+600 us); more than 0.1 s later from the tick at t + 100 ms, on-delay 2 s; back
        // from the tick after the first frame (10 ms after t_good), off-delay 1 s
        {"the whole bus silent", SILENT, -1, 4, 2, [](Env& e) { e.arm.silent_bus = true; },
         [](Env& e) { e.arm.silent_bus = false; },
         [](int64_t t) { return tick_after(t - 2000 + 600 + 100000) + 500000; },
         [](int64_t, int64_t t) { return tick_after(t + 100) + 1000000; }},
        // HEARTBEAT once a second (+1.5 ms + node id); lost 3 s after the last one
        {"node 5 without HEARTBEAT", LOST, 5, 4, 2, [](Env& e) { e.arm.silent_node = 5; },
         [](Env& e) { e.arm.silent_node = 0; }, [](int64_t t) { return tick_after(t - 1000000 + 1505 + 3000000); },
         [](int64_t, int64_t t) { return tick_at_or_after(t + 1505) + 1000000; }},
        // joint 2 repeated every period: 500 dropped frames/s; more than 5 in the second
        // before a tick from the tick 20 ms in, on-delay 1 s; at most 3 from 1 s after the
        // last one (t_good - 1.8 ms), off-delay 5 s
        {"joint 2 frames repeated", E2E, -1, 2, 7, [](Env& e) { e.arm.repeat_joint = 2; },
         [](Env& e) { e.arm.repeat_joint = 0; }, [](int64_t t) { return t + 20000 + 1000000; },
         [](int64_t, int64_t t) { return t + 1000000 + 5000000; }},
        // bus state changes at the error frame's rx; the next data frame is ERROR_ACTIVE
        {"bus off", OFF, -1, 1, 2,
         [](Env& e) { e.arm.extra.push_back(error_frame(CAN_ERR_BUSOFF, 0, e.now() + 1700)); }, [](Env&) {},
         [](int64_t t) { return t + 1700; }, [](int64_t t, int64_t) { return tick_at_or_after(t + 2000 + 1000000); }},
        {"error passive", PASSIVE, -1, 1, 2,
         [](Env& e) { e.arm.extra.push_back(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_PASSIVE, e.now() + 1700)); },
         [](Env& e) { e.arm.extra.push_back(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_ACTIVE, e.now() + 1700)); },
         [](int64_t t) { return t + 1700; }, [](int64_t, int64_t t) { return tick_at_or_after(t + 1700 + 1000000); }},
        {"interface down", IFACE, -1, 1, 1,
         [](Env& e) {
             can::SourceStats s;
             s.interface_up = false;
             s.interface_changed_us = e.now();
             e.core.set_source_stats(s);
         },
         [](Env& e) {
             can::SourceStats s;
             s.interface_changed_us = e.now();
             e.core.set_source_stats(s);
         },
         [](int64_t t) { return t; }, [](int64_t, int64_t t) { return t; }},
        // the journal's health at the tick of the period's first frame
        {"journal cannot write", JOURNAL, -1, 1, 1, [](Env& e) { e.journal.h = journal::Health::FAILED; },
         [](Env& e) { e.journal.h = journal::Health::OK; }, [](int64_t t) { return t; },
         [](int64_t, int64_t t) { return t; }},
        // the source 0.6 s behind (bound 0.5 s) from the turn at t_bad, drained from t_good:
        // the ticks at those times, off-delay 2 s
        {"dexmond 0.6 s behind the bus", LAGGING, -1, 1, 3,
         [](Env& e) {
             can::SourceStats s;
             s.lag_us = 600000;
             e.core.set_source_stats(s);
         },
         [](Env& e) { e.core.set_source_stats(can::SourceStats{}); }, [](int64_t t) { return t; },
         [](int64_t, int64_t t) { return t + 2000000; }},
    };
}

void run_case(Env& e, const Case& c)
{
    e.run_s(2); // warm-up: every input seen, every window full; t_bad on every period grid
    const int64_t t_bad = e.now();
    c.bad(e);
    e.run_s(c.bad_s);
    const int64_t t_good = e.now();
    c.good(e);
    e.run_s(c.good_s);
    std::vector<AlarmRec> ch = changes(e.rec, c.code, c.instance);
    if (ch.size() < 2) fail_msg("%s: %zu changes of alarm %d #%d, want 2", c.name, ch.size(), c.code, c.instance);
    const int64_t want_off = c.t_off(t_bad, t_good);
    if (ch[0].state != 1 || !ch[0].active || ch[0].utime != c.t_on(t_bad))
        fail_msg("%s: first change state %d at %+lld us, want UNACKED at %+lld", c.name, ch[0].state,
                 (long long)(ch[0].utime - t_bad), (long long)(c.t_on(t_bad) - t_bad));
    if (ch[1].state != 3 || ch[1].active || ch[1].utime != want_off)
        fail_msg("%s: second change state %d at %+lld us after good, want RTN_UNACKED at %+lld", c.name, ch[1].state,
                 (long long)(ch[1].utime - t_good), (long long)(want_off - t_good));
    if (ch.size() != 2) fail_msg("%s: %zu changes, want 2", c.name, ch.size());
}

// The made-up drive: every joint moves, its speed stepping through six values both ways every
// 0.2 s, and draws the current of doc/MODEL.md §9 for a viscosity k x the table's and the seal
// frictions f_c (no load: the fake model's is zero).
struct Drive {
    double k = 1.0;
    std::array<double, 6> f_c{{5, 5, 5, 2, 2, 1}};
};
void drive(Env& e, const Drive& d)
{
    const Config c = Env::config({});
    e.arm.current_a = [c, d](int j, double qd) {
        const double I = c.actuators.ratio[j], ieta = I * c.actuators.efficiency[j];
        const double tau = d.k * c.actuators.c_v_m3[j] * kMu * I * qd + d.f_c[size_t(j)] * (qd > 0 ? 1 : -1) / ieta;
        return tau / c.actuators.torque_constant_nm_a[j];
    };
}
void run_moving(Env& e, double s)
{
    static const double v[6] = {0.08, -0.16, 0.24, -0.08, 0.16, -0.24};
    for (int i = 0; i < int(std::lround(s * 5)); ++i) {
        const int step = int(e.arm.k / 100);
        for (int j = 0; j < 6; ++j) e.arm.set_speed(j, v[(step + j) % 6], e.now());
        e.run_s(0.2);
    }
}

// OIL_VISCOSITY_DEVIATION and SEAL_FRICTION_HIGH run on the measured estimate: raised 10 s
// (on-delay) after the ACTUATOR messages begin to show, without a break, a confident estimate
// past the threshold; back 10 s (off-delay) after they begin to show it inside the threshold
// less the deadband (within the 2 ms between a JOINT_MOTOR's estimate and the set the rule
// reads it in). A break (not confident, or in the deadband) restarts the delay.
struct EstimateRow {
    const char* name;
    int32_t code, instance;
    Drive bad;
    std::function<bool(const Recorder::ActRec&)> past, back;
};

void test_alarm_rules_measured_rows(void**)
{
    const EstimateRow rows[] = {
        {"oil 1.4x the table",
         DEXMON_ALARM_T_CODE_OIL_VISCOSITY_DEVIATION,
         -1,
         {1.4, {{5, 5, 5, 2, 2, 1}}},
         [](const Recorder::ActRec& a) { return a.confident && std::fabs(a.ratio - 1) > 0.25; },
         [](const Recorder::ActRec& a) { return a.confident && std::fabs(a.ratio - 1) < 0.20; }},
        {"joint 2 seal friction doubled",
         DEXMON_ALARM_T_CODE_SEAL_FRICTION_HIGH,
         2,
         {1.0, {{5, 10, 5, 2, 2, 1}}},
         [](const Recorder::ActRec& a) { return a.friction_identified[1] && a.f_c[1] / 5 > 1.5; },
         [](const Recorder::ActRec& a) { return a.friction_identified[1] && a.f_c[1] / 5 < 1.4; }},
    };
    for (const EstimateRow& r : rows) {
        Env e;
        drive(e, Drive{});
        run_moving(e, 20);
        const int64_t t_bad = e.now();
        drive(e, r.bad);
        run_moving(e, 30);
        const int64_t t_good = e.now();
        drive(e, Drive{});
        run_moving(e, 40);
        std::vector<AlarmRec> ch = changes(e.rec, r.code, r.instance);
        if (ch.size() != 2) fail_msg("%s: %zu alarm changes, want 2", r.name, ch.size());
        // the start of the last unbroken run of f before `until`
        auto run_start = [&](int64_t from, int64_t until, const std::function<bool(const Recorder::ActRec&)>& f) {
            int64_t start = -1;
            for (const Recorder::ActRec& a : e.rec.actuators)
                if (a.utime >= from && a.utime < until) start = f(a) ? (start < 0 ? a.utime : start) : -1;
            return start;
        };
        const int64_t t_past = run_start(t_bad, ch[0].utime, r.past), t_back = run_start(t_good, ch[1].utime, r.back);
        if (t_past < 0 || t_back < 0)
            fail_msg("%s: no run of the estimate past the threshold (%lld) or back (%lld) before the changes", r.name,
                     (long long)t_past, (long long)t_back);
        const int64_t on = ch[0].utime - (t_past + 10000000), off = ch[1].utime - (t_back + 10000000);
        if (ch[0].state != 1 || on < 0 || on > 4000 || ch[1].state != 3 || off < 0 || off > 4000)
            fail_msg("%s: UNACKED %+lld us and RTN_UNACKED %+lld us after estimate + on/off-delay (states %d %d)",
                     r.name, (long long)on, (long long)off, ch[0].state, ch[1].state);
    }
}

void test_alarm_rules_each_row_active_and_back(void**)
{
    std::vector<bool> covered(size_t(alarm::table().n), false);
    for (const Case& c : cases()) {
        Env e;
        run_case(e, c);
        for (int i = 0; i < alarm::table().n; ++i)
            if (alarm::table().rows[i].code == c.code) covered[size_t(i)] = true;
    }
    for (int i = 0; i < alarm::table().n; ++i) {
        // the estimate's rows: test_alarm_rules_measured_rows; DRIVE_FAULT needs a CiA 402 drive
        // (this arm speaks the dexmon protocol): tests/py/test_canopen_replay.py
        const int32_t code = alarm::table().rows[i].code;
        if (!covered[size_t(i)] && code != DEXMON_ALARM_T_CODE_OIL_VISCOSITY_DEVIATION &&
            code != DEXMON_ALARM_T_CODE_SEAL_FRICTION_HIGH && code != DEXMON_ALARM_T_CODE_DRIVE_FAULT)
            fail_msg("row %s has no case", alarm::table().rows[i].name);
    }
}

// The message of a value alarm carries the value at the change and the threshold crossed;
// the other alarms of a healthy bus stay NORMAL.
void test_alarm_rules_message_and_quiet_neighbours(void**)
{
    Env e;
    run_case(e, cases()[0]); // I_mean 0.25 m: warning
    std::vector<AlarmRec> ch = changes(e.rec, DEXMON_ALARM_T_CODE_DEXTERITY_LOW, 1);
    assert_true(ch[0].value == 0.25 && ch[0].threshold == 0.30 && ch[0].severity == 2);
    assert_true(ch[1].value == 0.5);
    std::vector<AlarmRec> all = e.rec.alarms;
    for (const AlarmRec& a : all)
        if (!(a.code == DEXMON_ALARM_T_CODE_DEXTERITY_LOW && a.instance == 1))
            fail_msg("alarm %d #%d changed (state %d) on a healthy bus", a.code, a.instance, a.state);
}

// A new alarm is one row and its rule: here an alarm on I_mean above a threshold, added to a
// copy of the table in this test only; the core publishes it like the shipped ones.
double rule_i_mean_high(const alarm::Inputs& in, int, const std::array<double, 2>&)
{
    return in.set_valid ? in.i_mean_m : std::nan("");
}

void test_alarm_rules_test_only_row(void**)
{
    std::vector<alarm::Descriptor> rows(alarm::table().begin(), alarm::table().end());
    rows.push_back({99,
                    "DEXTERITY_HIGH",
                    "m",
                    alarm::kSingle,
                    alarm::Direction::HIGH,
                    alarm::kOnSet,
                    true,
                    {{{"threshold_m"}, {"deadband_m"}}},
                    alarm::setting_threshold,
                    rule_i_mean_high});
    const alarm::Table t{rows.data(), int(rows.size())};
    Env e(t, {{"DEXTERITY_HIGH", {true, alarm::Severity::ADVISORY, 0.1, 0.3, {0.6, 0.05, std::nan("")}}}});
    e.run_s(2);
    const int64_t t_bad = e.now();
    e.model.r.i_mean_m = 0.7;
    e.run_s(1);
    const int64_t t_good = e.now();
    e.model.healthy();
    e.run_s(1);
    std::vector<AlarmRec> ch = changes(e.rec, 99, -1);
    assert_int_equal(ch.size(), 2);
    assert_true(ch[0].state == 1 && ch[0].utime == t_bad + 100000 && ch[0].value == 0.7 && ch[0].threshold == 0.6);
    assert_int_equal(ch[0].severity, 1); // info -> ADVISORY
    assert_true(ch[1].state == 3 && ch[1].utime == t_good + 300000);
    assert_true(e.core.alarm_known(99, -1));
}

} // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_alarm_rules_each_row_active_and_back),
        cmocka_unit_test(test_alarm_rules_message_and_quiet_neighbours),
        cmocka_unit_test(test_alarm_rules_test_only_row),
        cmocka_unit_test(test_alarm_rules_measured_rows),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
