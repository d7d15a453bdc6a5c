/* Unit test of the daemon core without sockets: frames packed with the firmware codecs go
 * in, LCM messages come out through a recording Sink. I_mean equals the Evaluator called
 * directly on the same decoded state; output is invalid while a joint is stale; alarm
 * timing of DEXTERITY_LOW and SENSOR_STALE; acknowledgement; STATUS counts; no heap. */
#include <cmath>
#include <cstdlib>
#include <vector>

#include "daemon_bus.hpp"
#include "dexmon/daemon/core.hpp"
#include "dexmon/daemon/evaluator_model.hpp"
#include "dexmon/journal/sqlite_journal.hpp"

// CMocka last: its fail() macro would clash with the C++ headers.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cstdint>
extern "C" {
#include <cmocka.h>
}

// Counting mallocs by interposition needs glibc's allocator; ASan brings its own, so under
// SAN=1 the count is reported as unavailable (the default build asserts it).
#if defined(__SANITIZE_ADDRESS__)
#define DEXMON_COUNT_MALLOC 0
static bool g_count = false;
static long g_mallocs = 0;
#else
#define DEXMON_COUNT_MALLOC 1
extern "C" void* __libc_malloc(size_t);
extern "C" void* __libc_calloc(size_t, size_t);
extern "C" void* __libc_realloc(void*, size_t);
extern "C" void __libc_free(void*);

// Every malloc of the process while counting is on (interposed; glibc's real one below).
static bool g_count = false;
static long g_mallocs = 0;
extern "C" void* malloc(size_t n)
{
    if (g_count) ++g_mallocs;
    return __libc_malloc(n);
}
extern "C" void* calloc(size_t a, size_t b)
{
    if (g_count) ++g_mallocs;
    return __libc_calloc(a, b);
}
extern "C" void* realloc(void* p, size_t n)
{
    if (g_count) ++g_mallocs;
    return __libc_realloc(p, n);
}
extern "C" void free(void* p) { __libc_free(p); }
#endif

using namespace dexmon;
using namespace dexmon::test;

namespace {

constexpr int32_t DEX_LOW = DEXMON_ALARM_T_CODE_DEXTERITY_LOW, SENSOR_STALE = DEXMON_ALARM_T_CODE_SENSOR_STALE;

struct Fixture {
    Config cfg;
    ArmModel model;
    Recorder rec;
    NoLog log;
    std::unique_ptr<daemon::EvaluatorModel> evaluator;
    std::unique_ptr<daemon::Core> core;
    Fixture()
    {
        cfg = load_config("host/config/deepsea_arm.yaml");
        model = load_arm_model(cfg.urdf_path, cfg);
        evaluator = std::make_unique<daemon::EvaluatorModel>(model, cfg);
        core = std::make_unique<daemon::Core>(cfg, *evaluator, rec, log, "test");
    }
    void run(Arm& arm, int periods)
    {
        for (int i = 0; i < periods; ++i)
            for (const Frame& f : arm.period()) core->on_frame(f);
    }
};

// Every published I_mean equals a direct Evaluator call on the decoded state of the same
// set (q from the JOINT_STATE message = the codec's counts -> rad, qd, qdd, pressure).
void test_daemon_pipeline_i_mean_matches_evaluator(void** state)
{
    (void)state;
    Fixture fx;
    Arm arm;
    arm.pressure_mpa = 45.0;
    fx.run(arm, 400);
    Evaluator direct(fx.model, fx.cfg);
    assert_int_equal(fx.rec.dex.size(), fx.rec.js.size());
    assert_true(fx.rec.dex.size() >= 399);
    size_t valid = 0;
    for (size_t i = 0; i < fx.rec.dex.size(); ++i) {
        const DexRec& d = fx.rec.dex[i];
        const JsRec& j = fx.rec.js[i];
        assert_true(d.utime == j.utime);
        EvalInput in;
        for (int k = 0; k < 6; ++k) {
            in.q_rad[k] = j.q[k];
            in.qd_rad_s[k] = j.qd[k];
            in.qdd_rad_s2[k] = j.qdd[k];
        }
        in.pressure_pa = i == 0 ? 0.0 : dxm_kpa_to_pa(dxm_pa_to_kpa(45e6)); // set 0: no PRESSURE yet
        in.oil_temp_c = 2.5;
        EvalResult r;
        direct.evaluate(in, r);
        if (std::fabs(d.i_mean - r.i_mean_m) > 1e-12 * std::fabs(r.i_mean_m))
            fail_msg("set %zu: published I_mean %.15g, direct %.15g", i, d.i_mean, r.i_mean_m);
        // the decoded q is the codec's: counts of the arm's angle
        assert_true(std::fabs(j.q[1] - dxm_counts_to_rad(arm.counts(1, j.utime))) < 1e-12);
        valid += d.valid;
    }
    // the first sets lack the pressure (sent at +1.4 ms): NO_DATA; all others valid
    assert_false(fx.rec.dex[0].valid);
    assert_int_equal(fx.rec.dex[0].reasons, state::kInvalidNoData);
    assert_int_equal(valid, fx.rec.dex.size() - 1);
    // at rest at q_typ the daemon gives doc/MODEL.md §7's Table 2 column (+-0.001 m)
    struct {
        double mpa, want;
    } table2[] = {{45.0, 0.384}, {70.0, 0.276}, {110.0, 0.122}};
    for (const auto& c : table2) {
        Fixture rest;
        Arm still;
        for (double& v : still.qd) v = 0;
        still.pressure_mpa = c.mpa;
        rest.run(still, 5);
        const DexRec& d = rest.rec.dex.back();
        assert_true(d.valid);
        if (std::fabs(d.i_mean - c.want) > 0.001)
            fail_msg("%g MPa: I_mean %.4f, doc/MODEL.md %.3f", c.mpa, d.i_mean, c.want);
    }
    // qdd estimated from the node's velocity: constant velocity -> 0 (first set: filter start)
    for (int k = 0; k < 6; ++k) assert_true(std::fabs(fx.rec.js.back().qdd[k]) < 1e-9);
}

// Joint 3 falls silent for 100 ms: sets are partial and the output invalid at once, the
// joint stale after 3 SYNC periods: its sets invalid at once; 100 ms of silence raises no
// SENSOR_STALE (its on-delay, 0.3 s, outlasts it: jitter never chatters), 0.5 s does: #3 goes
// active 0.3 s after the first 10 ms alarm tick that saw it stale, clears 0.5 s (off-delay)
// after the joint is back; acknowledgement ends it.
void test_daemon_pipeline_stale_joint_invalid(void** state)
{
    (void)state;
    Fixture fx;
    Arm arm;
    arm.pressure_mpa = 10.0;
    fx.run(arm, 250); // 0.5 s
    size_t before = fx.rec.dex.size();
    assert_true(fx.rec.dex.back().valid);
    arm.silent_joint = 3;
    fx.run(arm, 50); // 100 ms silent
    arm.silent_joint = 0;
    fx.run(arm, 400);
    // the last frame of joint 3 was at T0 + 2000*249 + 300; stale after + 6000 us
    int64_t last3 = T0 + 2000 * 249 + 300;
    for (size_t i = before; i < before + 50; ++i) {
        const DexRec& d = fx.rec.dex[i];
        const JsRec& j = fx.rec.js[i];
        assert_false(d.valid);
        assert_true(d.reasons & state::kInvalidPartialSet);
        assert_true(j.partial);
        assert_false(j.valid[2]);
        // closed by the next SYNC 2 ms after its own: stale once that is > last3 + 6000
        bool stale = d.utime + 2000 > last3 + 6000;
        if (bool(d.reasons & state::kInvalidJointStale) != stale || bool(j.flags[2] & 64) != stale)
            fail_msg("set at %+lld us: reasons %d flags %d, stale expected %d", (long long)(d.utime - T0), d.reasons,
                     j.flags[2], stale);
    }
    // the first set with joint 3 back closes complete and valid
    assert_true(fx.rec.dex[before + 50].valid);
    assert_true(fx.rec.js[before + 50].valid[2]);
    assert_int_equal(count_alarms(fx.rec, SENSOR_STALE, 3), 0);
    // 0.5 s silent from period 700
    arm.silent_joint = 3;
    fx.run(arm, 250);
    arm.silent_joint = 0;
    fx.run(arm, 400);
    last3 = T0 + 2000 * 699 + 300;
    // SENSOR_STALE #3: stale from the first alarm tick (10 ms grid from T0) after last3 + 6000,
    // active 0.3 s later
    int64_t stale_at = last3 + 6000;
    int64_t tick = T0 + ((stale_at - T0) / 10000 + 1) * 10000;
    assert_int_equal(count_alarms(fx.rec, SENSOR_STALE, 3), 2);
    std::vector<AlarmRec> ch = changes(fx.rec, SENSOR_STALE, 3);
    const AlarmRec* up = &ch[0];
    const AlarmRec* rtn = &ch[1];
    assert_true(up->utime == tick + 300000);
    assert_int_equal(up->state, 1); // UNACKED
    assert_true(up->active);
    // back: first frame at T0 + 2000*950 + 300 -> not stale from the tick at/after it; the
    // off-delay 0.5 s runs from that tick
    int64_t back = T0 + 2000 * 950 + 300;
    int64_t back_tick = T0 + ((back - T0 + 9999) / 10000) * 10000;
    assert_true(rtn->utime == back_tick + 500000);
    assert_int_equal(rtn->state, 3); // RTN_UNACKED
    assert_int_equal(fx.core->ack(SENSOR_STALE, 3, back_tick + 600000), 1);
    assert_int_equal(int(fx.core->alarm_state(SENSOR_STALE, 3)), 0);
    assert_int_equal(fx.core->ack(SENSOR_STALE, 3, back_tick + 600000), 0);
    // no other joint was ever stale
    assert_int_equal(count_alarms(fx.rec, SENSOR_STALE, 1), 0);
}

// 110 MPa: I_mean 0.122 m is below both levels: warning (#1) and critical (#2) go active
// exactly 1.5 s (the YAML's on-delay) after the first valid set's SYNC (value alarms run on
// sample instants); ack of #2 -> ACKED; the pressure falls to 10 MPa (I_mean ~0.47 m): both
// clear 1 s later, #1 -> RTN_UNACKED, #2 -> NORMAL.
void test_daemon_pipeline_dexterity_low_alarm(void** state)
{
    (void)state;
    Fixture fx;
    Arm arm;
    arm.pressure_mpa = 110.0;
    fx.run(arm, 1000); // to T0 + 2 s
    // first valid set: the one of period 1 (pressure arrived at T0+1400), SYNC at T0 + 2000
    // (it closes 600 us later); the alarms are updated at SYNC times 2000 us apart
    int64_t first_valid = T0 + 2000;
    assert_true(fx.rec.dex[1].valid);
    assert_true(fx.rec.dex[1].i_mean < 0.15);
    for (int inst : {1, 2}) {
        assert_int_equal(int(fx.core->alarm_state(DEX_LOW, inst)), 1);
        assert_true(fx.core->alarm_changed_us(DEX_LOW, inst) == first_valid + 1500000);
    }
    assert_int_equal(fx.core->ack(DEX_LOW, 2, T0 + 2000000), 1);
    assert_int_equal(int(fx.core->alarm_state(DEX_LOW, 2)), 2); // ACKED
    assert_int_equal(int(fx.core->alarm_state(DEX_LOW, 1)), 1); // still UNACKED
    arm.pressure_mpa = 10.0;                                    // from the next PRESSURE frame, at T0 + 2000000 + 1400
    fx.run(arm, 750);                                           // to T0 + 3.5 s
    // the first set closed after that frame: period 1000's, its SYNC at T0 + 2000000 + 2000
    int64_t clear_from = T0 + 2000000 + 2000;
    assert_true(fx.core->alarm_changed_us(DEX_LOW, 1) == clear_from + 1000000);
    assert_true(fx.core->alarm_changed_us(DEX_LOW, 2) == clear_from + 1000000);
    assert_int_equal(int(fx.core->alarm_state(DEX_LOW, 1)), 3); // RTN_UNACKED
    assert_int_equal(int(fx.core->alarm_state(DEX_LOW, 2)), 0); // NORMAL
    assert_true(fx.rec.dex.back().i_mean > 0.32);
    // events published: #1 UNACKED, RTN_UNACKED; #2 UNACKED, ACKED, NORMAL; seq increasing
    std::vector<int> s1, s2;
    int64_t seq = 0;
    for (const AlarmRec& a : fx.rec.alarms) {
        if (a.code != DEX_LOW) continue;
        if (a.seq > seq) { // a state change (repeats with the status carry the old seq)
            (a.instance == 1 ? s1 : s2).push_back(a.state);
            seq = a.seq;
        }
        assert_int_equal(a.severity, a.instance == 1 ? 2 : 3);
    }
    assert_true((s1 == std::vector<int>{1, 3}));
    assert_true((s2 == std::vector<int>{1, 2, 0}));
    // the NEAR_SINGULAR / TORQUE alarms of this posture stay quiet
    assert_int_equal(count_alarms(fx.rec, 9, -1), 0);
}

// STATUS once a second of data time, counting exactly the frames before it; no heap
// allocation per frame after warm-up; a replay-speed-independent result by construction.
void test_daemon_pipeline_status_and_no_heap(void** state)
{
    (void)state;
    Fixture fx;
    Arm arm;
    arm.pressure_mpa = 70.0;
    fx.run(arm, 600); // warm-up, 1.2 s
    assert_int_equal(fx.rec.statuses.size(), 1);
    const StatusRec& s = fx.rec.statuses[0];
    assert_true(s.utime == T0 + 1000000);
    // frames with rx < T0 + 1 s: 500 periods of SYNC + 6 JS, 50 x (6 JM + PRESSURE), 7 HB
    assert_int_equal(s.total, 500 * 7 + 50 * 7 + 7);
    assert_int_equal(s.ok_181, 500);
    assert_int_equal(s.sets, 500);
    assert_true(s.sync_present);
    fx.rec.record = false;
    std::vector<std::vector<Frame>> periods;
    for (int i = 0; i < 1000; ++i) periods.push_back(arm.period());
    g_mallocs = 0;
    g_count = true;
    for (const auto& p : periods)
        for (const Frame& f : p) fx.core->on_frame(f);
    g_count = false;
    if (DEXMON_COUNT_MALLOC)
        assert_int_equal(g_mallocs, 0);
    else
        print_message("heap allocations not counted under ASan (see the default build)\n");
    assert_true(fx.core->evaluations() == 1600);
}

// 2 s as above with the SQLite journal attached (a temporary file): the journal is written
// at start and on alarm changes only, so the frames still allocate nothing.
void test_daemon_pipeline_no_heap_with_journal(void** state)
{
    (void)state;
    char dir[] = "/tmp/dxm-pipeline.XXXXXX";
    assert_non_null(mkdtemp(dir));
    const std::string path = std::string(dir) + "/journal.sqlite";
    journal::SqliteJournal j({path, 90, false});
    assert_int_equal(int(j.health()), int(journal::Health::OK));
    Fixture fx;
    fx.core->attach_journal(&j);
    Arm arm;
    arm.pressure_mpa = 70.0;
    fx.run(arm, 1000); // warm-up: DEXTERITY_LOW #1 is raised (journaled) within it, at 1.5 s
    assert_true(j.writes() >= 2);
    const int64_t writes = j.writes();
    fx.rec.record = false; // the recorder itself allocates
    std::vector<std::vector<Frame>> periods;
    for (int i = 0; i < 1000; ++i) periods.push_back(arm.period());
    g_mallocs = 0;
    g_count = true;
    for (const auto& p : periods)
        for (const Frame& f : p) fx.core->on_frame(f);
    g_count = false;
    assert_true(j.writes() == writes); // no change in the window: nothing written
    if (DEXMON_COUNT_MALLOC) assert_int_equal(g_mallocs, 0);
    assert_int_equal(std::system((std::string("rm -rf ") + dir).c_str()), 0);
}

// A silent bus: no set forms, so every 100 ms (alarm ticks at T0 + k*10 ms, first one at
// least 100 ms after the last set) an invalid DEXTERITY of the held values is published.
void test_daemon_pipeline_silent_bus(void** state)
{
    (void)state;
    Fixture fx;
    Arm arm;
    fx.run(arm, 100); // last set: SYNC at T0 + 198000, closed at + 600
    size_t n = fx.rec.dex.size();
    assert_int_equal(n, 100);
    fx.core->advance(T0 + 550000);
    assert_int_equal(fx.rec.dex.size(), n + 3);
    const int64_t want_t[3] = {T0 + 300000, T0 + 400000, T0 + 500000};
    for (size_t i = 0; i < 3; ++i) {
        const DexRec& d = fx.rec.dex[n + i];
        assert_true(d.utime == want_t[i]);
        assert_false(d.valid);
        assert_int_equal(d.reasons,
                         state::kInvalidJointStale | state::kInvalidPressureStale | state::kInvalidPartialSet);
        assert_true(std::fabs(d.i_mean - fx.rec.dex[n - 1].i_mean) < 1e-3); // held values
        assert_false(fx.rec.js[n + i].valid[0]);
    }
    // frames again: sets resume at once
    arm.k = 275;
    fx.run(arm, 1);
    assert_int_equal(fx.rec.dex.size(), n + 4);
}

} // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_daemon_pipeline_i_mean_matches_evaluator),
        cmocka_unit_test(test_daemon_pipeline_stale_joint_invalid),
        cmocka_unit_test(test_daemon_pipeline_dexterity_low_alarm),
        cmocka_unit_test(test_daemon_pipeline_status_and_no_heap),
        cmocka_unit_test(test_daemon_pipeline_no_heap_with_journal),
        cmocka_unit_test(test_daemon_pipeline_silent_bus),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
