/* The daemon core on the 22# tank excerpt the live tests replay (build/.../tests/excerpts,
 * demo/build.mk), read through the candump-log source, with an operator stand-in that
 * acknowledges at chosen bus times: what the live test cannot pin down on a busy machine (when
 * an ack lands relative to the alarm's next change) is exact here. The published DEXTERITY_LOW
 * changes equal, time for time, those of an ISA-18.2 machine written again from alarm.hpp's
 * comment, driven by the published I_mean series and the acks where the core applied them;
 * each schedule row exercises the change kinds it names (the live test's schedule: every kind
 * the live tank test used to require of its run). */
#include <cmath>
#include <cstdio>
#include <memory>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "dexmon/can/candump_log.hpp"
#include "dexmon/daemon/core.hpp"
#include "dexmon/daemon/evaluator_model.hpp"
#include "dexmon/daemon/ports.hpp"

// CMocka last: its fail() macro would clash with the C++ headers.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cstdint>
extern "C" {
#include <cmocka.h>
}

#ifndef DEXMON_EXCERPTS_DIR
#define DEXMON_EXCERPTS_DIR "build/default/tests/excerpts"
#endif

using namespace dexmon;

namespace {

constexpr int32_t kDexLow = 1;
enum : int8_t { NORMAL = 0, UNACKED = 1, ACKED = 2, RTN_UNACKED = 3 };
const char* name(int s) { return s == 0 ? "NORMAL" : s == 1 ? "UNACKED" : s == 2 ? "ACKED" : "RTN_UNACKED"; }

struct Dex {
    int64_t utime;
    bool valid;
    double i_mean;
};
struct Change { // one DEXTERITY_LOW state change
    int64_t utime;
    int32_t instance;
    int8_t state;
    bool by_ack;
    bool operator==(const Change& o) const
    {
        return std::tie(utime, instance, state, by_ack) == std::tie(o.utime, o.instance, o.state, o.by_ack);
    }
};
struct AckCall {
    size_t after_dex; // DEXTERITY messages published before the core got it
    int64_t t_us;
    int32_t instance;
};

// What the core publishes; the alarm events (seq increasing: not the repeats with STATUS) of
// DEXTERITY_LOW, and every other alarm event as (code, instance, state, seq) for the agent.
struct Tape : publish::Sink {
    std::vector<Dex> dex;
    std::vector<dexmon_alarm_t> events; // state changes of every alarm, in order
    int64_t last_seq = 0;
    void joint_state(const dexmon_joint_state_t&, int64_t) override {}
    void dexterity(const dexmon_dexterity_t& m, int64_t) override
    {
        dex.push_back({m.utime, bool(m.valid), m.i_mean_m});
    }
    void status(const dexmon_monitor_status_t&) override {}
    void actuator(const dexmon_actuator_health_t&) override {}
    void alarm(const dexmon_alarm_t& m) override
    {
        if (m.seq <= last_seq) return;
        last_seq = m.seq;
        dexmon_alarm_t a = m;
        a.text = nullptr; // points into the core's buffer
        events.push_back(a);
    }
};

// dxm_ack_agent's rules: DELAY after an event of (code, instance) in STATE, an ack for that
// alarm, once per event.
struct Rule {
    int32_t instance;
    int8_t state;
};
struct Row {
    const char* name;
    std::vector<Rule> rules;
    int64_t delay_us;
    std::set<std::tuple<int, int, bool>> must;   // (instance, state, by_ack) that must occur
    std::set<std::tuple<int, int, bool>> mustnt; // ... and that must not
};

// The second machine (alarm.hpp's comment; LOW direction): the state, active flag and the
// running delay, on the published series.
struct Machine {
    double th, db;
    int64_t on_us, off_us;
    int8_t state = NORMAL;
    bool active = false, pending = false;
    int64_t since = 0, last = 0;
    // true when the state changed
    bool update(double v, int64_t t)
    {
        t = std::max(t, last);
        last = t;
        const bool want = active ? v > th + db : v < th;
        if (!want) return pending = false;
        if (!pending) pending = true, since = t;
        if (t - since < (active ? off_us : on_us)) return false;
        pending = false;
        active = !active;
        state = active ? UNACKED : state == ACKED ? NORMAL : RTN_UNACKED;
        return true;
    }
    void invalid(int64_t t) { last = std::max(t, last); } // no value: the delays run on
    bool ack()
    {
        if (state == UNACKED) return state = ACKED, true;
        if (state == RTN_UNACKED) return state = NORMAL, true;
        return false;
    }
};

std::vector<Change> expected(const Config& cfg, const std::vector<Dex>& dex, const std::vector<AckCall>& acks)
{
    const alarm::AlarmConfig& a = cfg.alarms.at("DEXTERITY_LOW"); // value: warning_m, critical_m, deadband_m
    const int64_t on = std::llround(a.on_delay_s * 1e6), off = std::llround(a.off_delay_s * 1e6);
    Machine m[3] = {{}, {a.value[0], a.value[2], on, off}, {a.value[1], a.value[2], on, off}};
    std::vector<Change> out;
    size_t k = 0;
    for (size_t i = 0; i <= dex.size(); ++i) {
        for (; k < acks.size() && acks[k].after_dex == i; ++k)
            if (m[acks[k].instance].ack())
                out.push_back({acks[k].t_us, acks[k].instance, m[acks[k].instance].state, true});
        if (i == dex.size()) break;
        for (int inst : {1, 2}) {
            if (!dex[i].valid) {
                m[inst].invalid(dex[i].utime);
                continue;
            }
            if (m[inst].update(dex[i].i_mean, dex[i].utime)) out.push_back({dex[i].utime, inst, m[inst].state, false});
        }
    }
    return out;
}

struct Run {
    Tape tape;
    std::vector<AckCall> acks;
    std::set<int64_t> ack_seqs; // the events the core emitted inside ack()
    std::vector<Change> published;
};

// The excerpt through the core, frame by frame at its own rx times; the agent's acks go in at
// their bus times (after the core has advanced to them, as dexmond applies a received ack).
struct NoLog : daemon::LogPort {
    void event(int64_t, const char*) noexcept override {}
};

void replay(const Row& row, const Config& cfg, const ArmModel& model, Run& run)
{
    daemon::EvaluatorModel evaluator(model, cfg);
    NoLog log;
    daemon::Core core(cfg, evaluator, run.tape, log, "replay:excerpt");
    can::ReplayOptions opt;
    opt.fast = true;
    auto src = can::open_candump_log(DEXMON_EXCERPTS_DIR "/tank_hydraulic_22.log", opt);
    struct Due {
        int64_t t_us;
        int32_t instance;
    };
    std::vector<Due> due;
    size_t seen = 0; // alarm events the agent has looked at
    can::Frame frames[can::kMaxBatch];
    for (;;) {
        const size_t n = src->next_batch(frames, can::kMaxBatch, 0);
        if (n == 0 && src->stats().at_end) break;
        for (size_t f = 0; f < n; ++f) {
            for (; seen < run.tape.events.size(); ++seen) { // the agent watches ALARM
                const dexmon_alarm_t& e = run.tape.events[seen];
                for (const Rule& r : row.rules)
                    if (e.code == kDexLow && e.instance == r.instance && e.state == r.state)
                        due.push_back({e.utime + row.delay_us, e.instance});
            }
            for (size_t d = 0; d < due.size();) {
                if (due[d].t_us > frames[f].rx_us) {
                    ++d;
                    continue;
                }
                core.advance(due[d].t_us);
                run.acks.push_back({run.tape.dex.size(), due[d].t_us, due[d].instance});
                const size_t before = run.tape.events.size();
                core.ack(kDexLow, due[d].instance, due[d].t_us);
                for (size_t e = before; e < run.tape.events.size(); ++e) run.ack_seqs.insert(run.tape.events[e].seq);
                due.erase(due.begin() + long(d));
            }
            core.on_frame(frames[f]);
        }
    }
    core.advance(core.now_us());
    for (const dexmon_alarm_t& e : run.tape.events)
        if (e.code == kDexLow) run.published.push_back({e.utime, e.instance, e.state, run.ack_seqs.count(e.seq) > 0});
}

// 137 us after a multiple of 100 ms: never a SYNC's rx time (the excerpt's are on a 1 ms grid).
const int64_t kAgentDelay = 300137, kLateDelay = 2000137;
const Row kRows[] = {
    {"test_daemon_excerpt_acks_as_the_live_test_schedules",
     {{1, RTN_UNACKED}, {2, UNACKED}},
     kAgentDelay,
     {{1, UNACKED, false},
      {1, RTN_UNACKED, false},
      {1, NORMAL, true},
      {2, UNACKED, false},
      {2, ACKED, true},
      {2, NORMAL, false}},
     {{1, ACKED, true}}},
    {"test_daemon_excerpt_acks_while_active",
     {{1, UNACKED}, {2, UNACKED}},
     kLateDelay,
     {{1, UNACKED, false},
      {1, ACKED, true},
      {1, NORMAL, false},
      {2, UNACKED, false},
      {2, ACKED, true},
      {2, NORMAL, false}},
     {{1, RTN_UNACKED, false}, {2, RTN_UNACKED, false}}},
    {"test_daemon_excerpt_no_acks",
     {},
     kAgentDelay,
     {{1, UNACKED, false}, {1, RTN_UNACKED, false}, {2, UNACKED, false}, {2, RTN_UNACKED, false}},
     {{1, NORMAL, false}, {2, NORMAL, false}, {1, ACKED, true}, {2, ACKED, true}}},
};

void test_daemon_excerpt(void** state)
{
    const Row& row = *static_cast<const Row*>(*state);
    const Config cfg = load_config("host/config/deepsea_arm.yaml");
    const ArmModel model = load_arm_model(cfg.urdf_path, cfg);
    Run run;
    replay(row, cfg, model, run);
    assert_true(run.tape.dex.size() > 9000); // 9650 sets of the excerpt
    const std::vector<Change> want = expected(cfg, run.tape.dex, run.acks);
    for (const Change& c : run.published)
        std::printf("# DEXTERITY_LOW #%d -> %s at %+.6f s%s\n", c.instance, name(c.state),
                    double(c.utime - 1765000000000000) * 1e-6, c.by_ack ? " (ack)" : "");
    if (!(run.published == want)) {
        for (const Change& c : want)
            std::printf("# expected #%d -> %s at %+.6f s%s\n", c.instance, name(c.state),
                        double(c.utime - 1765000000000000) * 1e-6, c.by_ack ? " (ack)" : "");
        fail_msg("%zu published DEXTERITY_LOW changes, the machine on the published series gives %zu (or other ones)",
                 run.published.size(), want.size());
    }
    std::set<std::tuple<int, int, bool>> kinds;
    for (const Change& c : run.published) kinds.insert({c.instance, c.state, c.by_ack});
    for (const auto& k : row.must)
        if (!kinds.count(k))
            fail_msg("#%d -> %s %s did not happen", std::get<0>(k), name(std::get<1>(k)),
                     std::get<2>(k) ? "by an ack" : "by the threshold");
    for (const auto& k : row.mustnt)
        if (kinds.count(k))
            fail_msg("#%d -> %s %s happened", std::get<0>(k), name(std::get<1>(k)),
                     std::get<2>(k) ? "by an ack" : "by the threshold");
}

} // namespace

int main()
{
    std::vector<CMUnitTest> t;
    for (const Row& r : kRows) // one test per schedule, named by it
        t.push_back(CMUnitTest{r.name, test_daemon_excerpt, nullptr, nullptr, const_cast<Row*>(&r)});
    return _cmocka_run_group_tests("daemon_excerpt", t.data(), t.size(), nullptr, nullptr);
}
