/* The alarm life cycle through daemon::Core, as an operator and the plant drive it, with what
 * each transition publishes on ALARM (state, cause, operator, shelve end, text) and journals;
 * the command path's security (forged, replayed, expired, unknown operator, truncated: rejected
 * and counted, never applied; a valid one applied); legacy ALARM_ACK off by default; restore;
 * nodes awaited until their first frame; a silent bus is one alarm. Commands are real signed
 * alarm_command_t bytes (command.hpp); the model is a fake, the bus simulated (daemon_bus.hpp). */
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "daemon_bus.hpp"
#include "dexmon/command/command.hpp"
#include "dexmon/daemon/core.hpp"
#include "dexmon_alarm_command_t.h"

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

constexpr int32_t DEX = DEXMON_ALARM_T_CODE_DEXTERITY_LOW, STALE = DEXMON_ALARM_T_CODE_SENSOR_STALE,
                  LOST = DEXMON_ALARM_T_CODE_NODE_LOST, SILENT = DEXMON_ALARM_T_CODE_BUS_SILENT,
                  DEPTH = DEXMON_ALARM_T_CODE_DEPTH_RATING;
constexpr int8_t ACK = DEXMON_ALARM_COMMAND_T_ACTION_ACK, SHELVE = DEXMON_ALARM_COMMAND_T_ACTION_SHELVE,
                 UNSHELVE = DEXMON_ALARM_COMMAND_T_ACTION_UNSHELVE, OOS = DEXMON_ALARM_COMMAND_T_ACTION_OUT_OF_SERVICE,
                 RTS = DEXMON_ALARM_COMMAND_T_ACTION_RETURN_TO_SERVICE;
constexpr int64_t S = 1000000, kTick = daemon::Timeline::kTickUs;
const char* const kChannel = "DEXMON_ALARM_COMMAND";

alarm::AlarmsConfig shipped_alarms()
{
    const double n = std::nan("");
    using Sev = alarm::Severity;
    return {
        {"DEXTERITY_LOW", {true, Sev::WARNING, 0.2, 1.0, {0.30, 0.15, 0.02}, false, alarm::kMotorsDisabled}},
        {"TORQUE_BOUND_EXHAUSTED", {true, Sev::WARNING, 0.2, 1.0, {0.10, 0.02, n}, false, alarm::kMotorsDisabled}},
        {"BUS_SILENT", {true, Sev::CRITICAL, 2.0, 1.0, {0.1, n, n}, false, alarm::kLaunchRecovery}},
        {"SENSOR_STALE",
         {true, Sev::WARNING, 0.3, 0.5, {n, n, n}, false, alarm::kLaunchRecovery | alarm::kNodePreoperational}},
        {"NODE_LOST", {true, Sev::CRITICAL, 0.0, 1.0, {n, n, n}, false, alarm::kLaunchRecovery}},
        {"E2E_ERRORS", {true, Sev::WARNING, 1.0, 5.0, {5.0, 1.0, n}}},
        {"CAN_BUS_OFF", {true, Sev::CRITICAL, 0.0, 1.0, {n, n, n}}},
        {"CAN_ERROR_PASSIVE", {true, Sev::WARNING, 0.0, 1.0, {n, n, n}}},
        {"DEPTH_RATING", {true, Sev::CRITICAL, 0.5, 2.0, {110, 1.0, n}, false, alarm::kLaunchRecovery}},
        {"NEAR_SINGULAR", {true, Sev::WARNING, 0.2, 1.0, {1.0e-3, 100, 0.1}, false, alarm::kMotorsDisabled}},
    };
}

struct FakeModel : daemon::ModelPort {
    EvalResult r;
    FakeModel() { healthy(); }
    void healthy()
    {
        r.i_mean_m = 0.5;
        r.tau_mod_nm.setConstant(10.0);
        r.tau_mod_dry_nm.setConstant(10.0);
        r.manipulability_m3 = 0.05;
        r.condition_number = 5;
        r.out_of_limits = 0;
    }
    void evaluate(const EvalInput&, EvalResult& out) noexcept override { out = r; }
    void evaluate_viscosity(const EvalInput&, EvalResult& out) noexcept override { out = r; }
};

command::Key key(const char* op, uint8_t fill, command::Role role = command::Role::OPERATOR)
{
    command::Key k;
    command::set(k.operator_id, op);
    std::memset(k.key, fill, sizeof k.key);
    k.role = role;
    return k;
}
// alice and bob may put alarms out of service, olga (role operator) not
const command::Key kAlice = key("alice", 0x11, command::Role::ENGINEER),
                   kBob = key("bob", 0x22, command::Role::ENGINEER), kOlga = key("olga", 0x44),
                   kMallory = key("mallory", 0x33);

Config config(const std::function<void(Config&)>& edit = {})
{
    Config c;
    c.alarms = shipped_alarms();
    c.suppression.launch_recovery_mpa = {0, 0.005};
    c.suppression.launch_recovery_hold_s = 5;
    if (edit) edit(c);
    return c;
}

struct Env {
    FakeModel model;
    Recorder rec;
    NoLog log;
    FakeJournal journal;
    Arm arm;
    daemon::Core core;
    int64_t seq = 100;
    explicit Env(const Config& c = config()) : core(c, model, rec, log, "test")
    {
        for (double& v : arm.qd) v = 0;
        arm.pressure_mpa = 50;
        core.attach_journal(&journal);
        command::KeySet ks;
        ks.keys[0] = kAlice;
        ks.keys[1] = kBob;
        ks.keys[2] = kOlga;
        ks.n = 3;
        core.set_keys(ks);
        core.verifier().set_arm("arm7");
    }
    void run_s(double s)
    {
        for (int i = 0; i < int(std::lround(s * 500)); ++i) {
            const std::vector<Frame> fr = arm.period();
            for (const Frame& f : fr) core.on_frame(f);
            if (fr.empty()) core.advance(now());
        }
    }
    int64_t now() const { return T0 + 2000 * arm.k; }
    // A signed command of key k (its operator), received and applied now.
    std::vector<uint8_t> wire(const command::Key& k, int8_t action, int32_t code, int32_t instance,
                              int64_t duration_us = 0, int64_t utime = 0, const char* channel = kChannel)
    {
        command::Command c;
        c.utime_us = utime ? utime : now();
        c.seq = ++seq;
        command::set(c.operator_id, k.operator_id);
        command::set(c.arm_id, "arm7");
        c.action = action;
        c.code = code;
        c.instance = instance;
        c.duration_us = duration_us;
        command::set(c.comment, "test");
        std::vector<uint8_t> out(command::kMaxWire);
        const int n = command::sign(c, k.key, channel, out.data(), out.size());
        out.resize(size_t(n));
        return out;
    }
    command::Verdict send(const std::vector<uint8_t>& w)
    {
        return core.command(w.data(), w.size(), kChannel, now(), now());
    }
    command::Verdict send(const command::Key& k, int8_t action, int32_t code, int32_t instance, int64_t dur = 0)
    {
        return send(wire(k, action, code, instance, dur));
    }
    const StatusRec& status()
    {
        core.publish_status(now());
        return rec.statuses.back();
    }
};

// What one published change must be.
struct Want {
    int8_t state;
    int8_t cause;
    const char* op;
    bool active;
    const char* text; // a part of the text ("" = any)
};

void expect(const AlarmRec& a, const Want& w, const char* where)
{
    if (a.state != w.state || a.cause != w.cause || a.op != w.op || a.active != w.active ||
        a.text.find(w.text) == std::string::npos)
        fail_msg("%s: published state %d cause %d op '%s' active %d text '%s', want %d %d '%s' %d '%s'", where, a.state,
                 a.cause, a.op.c_str(), a.active, a.text.c_str(), w.state, w.cause, w.op, w.active, w.text);
}

// Each row: from a healthy bus (2 s), `go` (commands, plant changes, time), then the changes of
// DEXTERITY_LOW #1 (or `code`/`inst`) published since the start must be exactly `want`, the
// journal must hold the same ones (journaled before published: same order and seq).
struct Row {
    const char* name;
    std::function<void(Env&)> go;
    std::vector<Want> want;
    int32_t code = DEX, inst = 1;
    std::function<Config()> cfg = [] { return config(); };
};

enum : int8_t { N_ = 0, U_ = 1, A_ = 2, R_ = 3, L_ = 4, F_ = 5, G_ = 6, H_ = 7 };
enum : int8_t {
    C_COND = DEXMON_ALARM_T_CAUSE_CONDITION,
    C_ACK = DEXMON_ALARM_T_CAUSE_ACK,
    C_SHELVE = DEXMON_ALARM_T_CAUSE_SHELVE,
    C_UNSHELVE = DEXMON_ALARM_T_CAUSE_UNSHELVE,
    C_EXPIRED = DEXMON_ALARM_T_CAUSE_SHELVE_EXPIRED,
    C_OOS = DEXMON_ALARM_T_CAUSE_OUT_OF_SERVICE,
    C_RTS = DEXMON_ALARM_T_CAUSE_RETURN_TO_SERVICE,
    C_SUP = DEXMON_ALARM_T_CAUSE_SUPPRESSED,
    C_UNSUP = DEXMON_ALARM_T_CAUSE_UNSUPPRESSED,
};

void raise(Env& e)
{
    e.model.r.i_mean_m = 0.25;
    e.run_s(0.5);
}
void clear(Env& e)
{
    e.model.healthy();
    e.run_s(1.5);
}

std::vector<Row> rows()
{
    const Want up{U_, C_COND, "", true, "0.25 m below 0.3 m"};
    return {
        {"ack by command (B->C)",
         [](Env& e) {
             raise(e);
             e.send(kAlice, ACK, DEX, 1);
         },
         {up, {A_, C_ACK, "alice", true, "below"}}},
        {"shelve while unacked (B->F), an ack meanwhile changes nothing",
         [](Env& e) {
             raise(e);
             e.send(kAlice, SHELVE, DEX, 1, 2 * S);
             e.send(kAlice, ACK, DEX, 1);
         },
         {up, {F_, C_SHELVE, "alice", true, "; shelved until 2023-12-13 09:33:24 UTC by alice"}}},
        {"auto-unshelve while active (F->B)",
         [](Env& e) {
             raise(e);
             e.send(kAlice, SHELVE, DEX, 1, 2 * S);
             e.run_s(2.1);
         },
         {up, {F_, C_SHELVE, "alice", true, "shelved"}, {U_, C_EXPIRED, "", true, "below"}}},
        {"auto-unshelve while inactive (F->A)",
         [](Env& e) {
             raise(e);
             e.send(kAlice, SHELVE, DEX, 1, 3 * S);
             clear(e);
             e.run_s(1.6);
         },
         {up, {F_, C_SHELVE, "alice", true, "shelved"}, {N_, C_EXPIRED, "", false, "back from"}}},
        {"unshelve by command (F->B)",
         [](Env& e) {
             raise(e);
             e.send(kAlice, SHELVE, DEX, 1, 60 * S);
             e.send(kBob, UNSHELVE, DEX, 1);
         },
         {up, {F_, C_SHELVE, "alice", true, "shelved"}, {U_, C_UNSHELVE, "bob", true, "below"}}},
        {"suppression starting and ending while active (B->G->B)",
         [](Env& e) {
             raise(e);
             e.arm.motors_enabled = false;
             e.run_s(0.1);
             e.arm.motors_enabled = true;
             e.run_s(0.1);
         },
         {up, {G_, C_SUP, "", true, "; suppressed by design"}, {U_, C_UNSUP, "", true, "below"}}},
        {"out of service while shelved (F->H), return to service (H->B)",
         [](Env& e) {
             raise(e);
             e.send(kAlice, SHELVE, DEX, 1, 60 * S);
             e.send(kBob, OOS, DEX, 1);
             e.send(kBob, RTS, DEX, 1);
         },
         {up,
          {F_, C_SHELVE, "alice", true, "shelved"},
          {H_, C_OOS, "bob", true, "; out of service (bob)"},
          {U_, C_RTS, "bob", true, "below"}}},
        {"latching: back to normal waits in LATCHED for the reset (B->E->A)",
         [](Env& e) {
             raise(e);
             clear(e);
             e.send(kAlice, ACK, DEX, 1);
         },
         {up, {L_, C_COND, "", false, "; latched: an ack resets it"}, {N_, C_ACK, "alice", false, "back from"}},
         DEX,
         1,
         [] { return config([](Config& c) { c.alarms["DEXTERITY_LOW"].latching = true; }); }},
        {"a node pre-operational suppresses its own SENSOR_STALE",
         [](Env& e) {
             e.arm.preop_node = 3;
             e.run_s(1.0); // the next HEARTBEAT says so
             e.arm.silent_joint = 3;
             e.run_s(1.0);
         },
         {{G_, C_SUP, "", false, "SENSOR_STALE #3: cleared; suppressed by design"}},
         STALE,
         3},
        {"launch and recovery: DEPTH_RATING suppressed after 5 s in the band, back 5 s after",
         [](Env& e) {
             e.arm.pressure_mpa = 0.003;
             e.run_s(5.1);
             e.arm.pressure_mpa = 50;
             e.run_s(5.1);
         },
         {{G_, C_SUP, "", false, "suppressed"}, {N_, C_UNSUP, "", false, "DEPTH_RATING: 50 MPa back from 110 MPa"}},
         DEPTH,
         -1},
    };
}

void test_alarm_commands_each_transition_published(void**)
{
    for (const Row& r : rows()) {
        Env e(r.cfg());
        e.run_s(2);
        r.go(e);
        const std::vector<AlarmRec> ch = changes(e.rec, r.code, r.inst);
        if (ch.size() != r.want.size())
            fail_msg("%s: %zu changes published, want %zu (last: %s)", r.name, ch.size(), r.want.size(),
                     ch.empty() ? "-" : ch.back().text.c_str());
        std::vector<AlarmRec> journaled;
        for (const AlarmRec& a : e.journal.transitions)
            if (a.code == r.code && a.instance == r.inst) journaled.push_back(a);
        for (size_t i = 0; i < ch.size(); ++i) {
            char where[200];
            std::snprintf(where, sizeof where, "%s, change %zu", r.name, i);
            expect(ch[i], r.want[i], where);
            if (i >= journaled.size() || journaled[i].seq != ch[i].seq || journaled[i].state != ch[i].state)
                fail_msg("%s: the journal does not hold change %zu as published", where, i);
        }
    }
}

// A shelve's end is the command's time plus its duration, and it ends at the first tick at or
// after it (10 ms grid from T0).
void test_alarm_commands_shelve_end_exact(void**)
{
    Env e;
    e.run_s(2);
    raise(e);
    const int64_t t = e.now() + 777; // mid-period: the end is off the tick grid
    e.core.advance(t);
    const std::vector<uint8_t> w = e.wire(kAlice, SHELVE, DEX, 1, 3 * S, t);
    assert_int_equal(int(e.core.command(w.data(), w.size(), kChannel, t, t)), int(command::Verdict::OK));
    e.run_s(3.1);
    const std::vector<AlarmRec> ch = changes(e.rec, DEX, 1);
    assert_int_equal(ch.size(), 3);
    assert_true(ch[1].shelved_until == t + 3 * S && ch[1].utime == t);
    assert_true(ch[1].command_seq == e.seq && ch[0].command_seq == 0 && ch[2].command_seq == 0); // the command's
    const int64_t due = T0 + (t + 3 * S - T0 + kTick - 1) / kTick * kTick;
    assert_true(ch[2].utime == due && ch[2].shelved_until == 0);
}

// Forged, replayed, expired, unknown operator, truncated, another channel: rejected, counted in
// STATUS, journaled, never applied; a valid command is applied once.
void test_alarm_commands_security(void**)
{
    Env e;
    e.run_s(2);
    raise(e);
    const std::vector<uint8_t> good = e.wire(kAlice, ACK, DEX, 1);
    command::Key forger = kBob; // bob's key, alice's name
    command::set(forger.operator_id, "alice");
    const std::vector<uint8_t> forged = e.wire(forger, ACK, DEX, 1);
    std::vector<uint8_t> flipped = good;
    flipped[flipped.size() - command::kMacBytes - 3] ^= 1; // in the comment, "test"
    std::vector<uint8_t> bad_mac = good;
    bad_mac.back() ^= 0x80;
    const std::vector<uint8_t> old = e.wire(kAlice, ACK, DEX, 1, 0, e.now() - 31 * S);
    const std::vector<uint8_t> future = e.wire(kAlice, ACK, DEX, 1, 0, e.now() + 31 * S);
    const std::vector<uint8_t> stranger = e.wire(kMallory, ACK, DEX, 1);
    const std::vector<uint8_t> other_arm = e.wire(kAlice, ACK, DEX, 1, 0, 0, "ARM2_ALARM_COMMAND");
    const std::vector<uint8_t> truncated(good.begin(), good.end() - 1);
    struct Case {
        const char* name;
        std::vector<uint8_t> w;
        command::Verdict want;
    };
    using V = command::Verdict;
    const Case cases[] = {
        {"truncated by one byte", truncated, V::MALFORMED},
        {"empty", {}, V::MALFORMED},
        {"another operator's key", forged, V::BAD_MAC},
        {"a comment byte flipped", flipped, V::BAD_MAC},
        {"a MAC bit flipped", bad_mac, V::BAD_MAC},
        {"signed for another arm's channel", other_arm, V::BAD_MAC},
        {"31 s old", old, V::EXPIRED},
        {"31 s ahead", future, V::EXPIRED},
        {"an operator without a key", stranger, V::UNKNOWN_OPERATOR},
        {"the valid one", good, V::OK},
        {"the valid one again", good, V::REPLAYED},
    };
    for (const Case& c : cases) {
        const int64_t changes_before = count_alarms(e.rec, DEX, 1);
        const V v = e.send(c.w);
        if (v != c.want) fail_msg("%s: %s, want %s", c.name, command::verdict_name(v), command::verdict_name(c.want));
        const int64_t applied = count_alarms(e.rec, DEX, 1) - changes_before;
        if (applied != (c.want == V::OK)) fail_msg("%s: %lld alarm changes", c.name, (long long)applied);
    }
    assert_int_equal(int(e.core.alarm_state(DEX, 1)), int(alarm::State::ACKED));
    const StatusRec& st = e.status();
    const std::array<int64_t, 9> want = {1, 0, 2, 1, 4, 2, 1, 0, 0};
    for (size_t i = 0; i < want.size(); ++i)
        if (st.commands[i] != want[i])
            fail_msg("STATUS counter %zu: %lld, want %lld", i, (long long)st.commands[i], (long long)want[i]);
    assert_int_equal(e.journal.commands.size(), 11);
    assert_string_equal(e.journal.commands[0].c_str(), "rejected: malformed  0");
    assert_string_equal(e.journal.commands[9].c_str(), "applied alice 1");
    assert_true(e.journal.seqs.size() == 1 && e.journal.seqs[0] == e.core.verifier().last_seq("alice"));
}

// An authenticated command that cannot be applied is refused: journaled with why, counted.
void test_alarm_commands_refused(void**)
{
    Env e;
    e.run_s(2);
    struct Case {
        int8_t action;
        int32_t code, instance;
        int64_t dur;
        const char* why;
    };
    const Case cases[] = {
        {SHELVE, DEX, 1, 7 * 86400 * S + 1, "refused: shelve duration outside (0, commands.shelve_max_s]"},
        {SHELVE, -1, -1, S, "refused: only an acknowledgement may name every alarm (code -1)"},
        {OOS, 77, -1, 0, "refused: no such alarm code"},
        {ACK, DEX, 9, 0, "refused: no such alarm instance"},
    };
    for (const Case& c : cases) {
        assert_int_equal(int(e.send(kAlice, c.action, c.code, c.instance, c.dur)), int(command::Verdict::OK));
        if (e.journal.commands.back() != std::string(c.why) + " alice 0")
            fail_msg("journaled '%s', want '%s'", e.journal.commands.back().c_str(), c.why);
    }
    assert_int_equal(e.status().commands[1], 4);
    assert_int_equal(count_alarms(e.rec, DEX, 1), 0);
}

// Unauthenticated ALARM_ACK: ignored unless commands.legacy_ack (counted, journaled).
void test_alarm_commands_legacy_ack(void**)
{
    for (bool legacy : {false, true}) {
        Env e(config([&](Config& c) { c.commands.legacy_ack = legacy; }));
        e.run_s(2);
        raise(e);
        const int k = e.core.legacy_ack(DEX, -1, "agent", e.now(), e.now());
        assert_int_equal(k, legacy ? 1 : -1); // #1 active (the critical #2 is not)
        assert_int_equal(int(e.core.alarm_state(DEX, 1)), int(legacy ? alarm::State::ACKED : alarm::State::UNACKED));
        const StatusRec& st = e.status();
        assert_int_equal(st.commands[7], legacy ? 1 : 0);
        assert_int_equal(st.commands[8], legacy ? 0 : 1);
        assert_string_equal(e.journal.commands.back().c_str(),
                            legacy ? "applied: unauthenticated ALARM_ACK agent 1"
                                   : "ignored: unauthenticated ALARM_ACK (commands.legacy_ack is false) agent 0");
    }
}

// More than 10 rejections a second: 10 journaled, the rest summed up in one event.
void test_alarm_commands_reject_flood(void**)
{
    Env e;
    e.run_s(2);
    const std::vector<uint8_t> junk(40, 0xAB);
    for (int i = 0; i < 25; ++i) e.core.command(junk.data(), junk.size(), kChannel, e.now() + i, e.now());
    assert_int_equal(e.journal.commands.size(), 10);
    e.run_s(1.1); // the second is over: its summary is journaled by the alarm tick, unprompted
    assert_string_equal(e.journal.events.back().c_str(),
                        "commands: 15 more rejected commands or acks not journaled (more than 10 a second)");
    e.core.command(junk.data(), junk.size(), kChannel, e.now(), e.now());
    assert_int_equal(e.journal.commands.size(), 11);
    assert_int_equal(e.status().commands[2], 26);
}

// The result of the last command: decoded, its MAC checked under k (daemon_bus's recorder).
struct Result {
    int outcome = 0;
    std::string text;
    int changed = 0;
};
Result last_result(Env& e, const command::Key& k)
{
    assert_false(e.rec.results.empty());
    const std::vector<uint8_t>& w = e.rec.results.back();
    assert_true(command::wire_mac_ok(k.key, "DEXMON_ALARM_RESULT", w.data(), w.size()));
    dexmon_alarm_result_t m;
    assert_int_equal(dexmon_alarm_result_t_decode(w.data(), 0, int(w.size()), &m), int(w.size()));
    Result r{m.outcome, m.text, m.num_changed};
    dexmon_alarm_result_t_decode_cleanup(&m);
    return r;
}

// Roles: olga (operator) may not put an alarm out of service nor shelve beyond shelve_max_s,
// an engineer may; JOURNAL_FAILED is never shelved; each verdict answered, signed with the
// signer's key; a journal that cannot record a command refuses it (not applied, seq kept).
void test_alarm_commands_roles_and_results(void**)
{
    Env e;
    e.run_s(2);
    raise(e);
    const struct {
        const command::Key& k;
        int8_t action;
        int32_t code, instance;
        int64_t dur;
        int outcome;
        const char* text;
    } rows[] = {
        {kOlga, OOS, DEX, 1, 0, DEXMON_ALARM_RESULT_T_OUTCOME_REFUSED,
         "refused: role operator: out of service and return to service need the engineer role"},
        {kOlga, SHELVE, DEX, 1, 8 * 3600 * S + 1, DEXMON_ALARM_RESULT_T_OUTCOME_REFUSED,
         "refused: role operator: shelves longer than commands.shelve_max_s need the engineer role"},
        {kAlice, SHELVE, DEXMON_ALARM_T_CODE_JOURNAL_FAILED, -1, S, DEXMON_ALARM_RESULT_T_OUTCOME_REFUSED,
         "refused: JOURNAL_FAILED stays in service: it says that commands are not being recorded"},
        {kAlice, SHELVE, DEX, 1, 8 * 3600 * S + 1, DEXMON_ALARM_RESULT_T_OUTCOME_APPLIED, "applied"},
        {kOlga, UNSHELVE, DEX, 1, 0, DEXMON_ALARM_RESULT_T_OUTCOME_APPLIED, "applied"},
    };
    for (const auto& r : rows) {
        e.send(r.k, r.action, r.code, r.instance, r.dur);
        const Result got = last_result(e, r.k);
        if (got.outcome != r.outcome || got.text != r.text)
            fail_msg("%s: %d '%s', want %d '%s'", r.k.operator_id, got.outcome, got.text.c_str(), r.outcome, r.text);
    }
    assert_int_equal(int(e.core.alarm_state(DEX, 1)), int(alarm::State::UNACKED));
    assert_int_equal(last_result(e, kOlga).changed, 1);
    // the journal down: refused, nothing changes, the same bytes are REPLAYED after
    e.journal.h = journal::Health::FAILED;
    const std::vector<uint8_t> w = e.wire(kOlga, ACK, DEX, 1);
    assert_int_equal(int(e.send(w)), int(command::Verdict::OK));
    const Result down = last_result(e, kOlga);
    assert_int_equal(down.outcome, DEXMON_ALARM_RESULT_T_OUTCOME_REFUSED);
    assert_true(down.text.rfind("refused: the journal cannot record it", 0) == 0);
    assert_int_equal(int(e.core.alarm_state(DEX, 1)), int(alarm::State::UNACKED));
    assert_int_equal(int(e.send(w)), int(command::Verdict::REPLAYED));
    assert_int_equal(last_result(e, kOlga).outcome, DEXMON_ALARM_RESULT_T_OUTCOME_REJECTED);
    // a forgery gets no answer
    const size_t n = e.rec.results.size();
    e.send(e.wire(kMallory, ACK, DEX, 1));
    assert_int_equal(e.rec.results.size(), n);
}

// A core restored from another's journal publishes its non-NORMAL alarms as they were (same seq,
// state, shelve end) and numbers on from there; the restored ones go on by the rules.
void test_alarm_commands_restore(void**)
{
    Env a;
    a.run_s(2);
    raise(a);
    a.send(kAlice, SHELVE, DEX, 1, 60 * S);
    std::vector<journal::AlarmState> states;
    for (size_t i = 0; i < a.journal.transitions.size(); ++i) {
        const AlarmRec& t = a.journal.transitions[i];
        journal::AlarmState s{t.code, t.instance, t.seq, a.journal.snaps[i], t.op, t.state};
        states.push_back(s);
    }
    Env b;
    b.model.r.i_mean_m = 0.25; // still low: the restored alarm stays active
    assert_int_equal(b.core.restore(states), int(states.size()));
    const AlarmRec& last = a.rec.alarms.back();
    assert_int_equal(b.rec.alarms.size(), 1); // only DEXTERITY_LOW #1 is not NORMAL
    const AlarmRec& r = b.rec.alarms[0];
    assert_true(r.seq == last.seq && r.state == F_ && r.shelved_until == last.shelved_until && r.op == "alice");
    assert_true(r.text == last.text);
    b.run_s(1);
    b.send(kAlice, UNSHELVE, DEX, 1);
    const AlarmRec& next = b.rec.alarms.back();
    assert_true(next.seq == last.seq + 1 && next.state == U_ && next.op == "alice");
}

// No alarm before the first frames: time alone (no bus) raises nothing; a node never heard (the
// pressure node, silent) raises nothing, is awaited in STATUS, and the output is invalid.
void test_alarm_commands_no_alarm_before_first_frame(void**)
{
    Env e;
    for (int i = 1; i <= 500; ++i) e.core.advance(T0 - 5 * S + i * kTick);
    assert_int_equal(e.rec.alarms.size(), 0);
    const StatusRec st0 = e.status();
    for (bool w : st0.awaited) assert_true(w);
    assert_true(!e.rec.dex.empty() && !e.rec.dex.back().valid);
    e.arm.no_pressure = true;
    e.arm.silent_node = 16;
    e.run_s(5);
    assert_int_equal(e.rec.alarms.size(), 0);
    const StatusRec& st = e.status();
    for (int n = 0; n < 7; ++n) assert_int_equal(st.awaited[size_t(n)], n == 6);
    assert_false(e.rec.dex.back().valid);
    assert_true(e.rec.dex.back().reasons & state::kInvalidNoData);
}

// A silent bus is one BUS_SILENT alarm, not the seven SENSOR_STALE and seven NODE_LOST it
// would otherwise be (they are, with BUS_SILENT disabled).
void test_alarm_commands_silent_bus_one_alarm(void**)
{
    for (bool first_out : {true, false}) {
        Env e(config([&](Config& c) { c.alarms["BUS_SILENT"].enabled = first_out; }));
        e.run_s(2);
        e.arm.silent_bus = true;
        e.run_s(4);
        int per_node = 0;
        for (int32_t inst : {1, 2, 3, 4, 5, 6, 16})
            per_node += int(count_alarms(e.rec, STALE, inst) + count_alarms(e.rec, LOST, inst));
        assert_int_equal(per_node, first_out ? 0 : 14);
        assert_int_equal(count_alarms(e.rec, SILENT, -1), first_out ? 1 : 0);
    }
}

} // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_alarm_commands_each_transition_published),
        cmocka_unit_test(test_alarm_commands_shelve_end_exact),
        cmocka_unit_test(test_alarm_commands_security),
        cmocka_unit_test(test_alarm_commands_refused),
        cmocka_unit_test(test_alarm_commands_legacy_ack),
        cmocka_unit_test(test_alarm_commands_reject_flood),
        cmocka_unit_test(test_alarm_commands_roles_and_results),
        cmocka_unit_test(test_alarm_commands_restore),
        cmocka_unit_test(test_alarm_commands_no_alarm_before_first_frame),
        cmocka_unit_test(test_alarm_commands_silent_bus_one_alarm),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
