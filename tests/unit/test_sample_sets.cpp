/* Unit test of the bus monitor and the sample-set assembler on frames packed with the
 * firmware codecs: SYNC grouping, partial sets, staleness timeouts to the microsecond (the
 * latest state's and a closed set's flags), arrival grouping without SYNC, encoder
 * offset/sign and the q-double-dot filter. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cstdint>
extern "C" {
#include <cmocka.h>
}

#include <cmath>
#include <vector>

#include "dexmon/adapter/dexmon_adapter.hpp"
#include "dexmon/state/bus_monitor.hpp"
#include "dexmon/daemon/validity.hpp"
#include "dexmon/state/sample_sets.hpp"
#include "dexmon_frames.hpp"

using namespace dexmon::state;
using dexmon::can::Frame;

namespace {

using dexmon::test::Bus;
using dexmon::test::T0;

// A set's invalid reasons as the daemon decides them from its facts (no node lost, in limits).
uint32_t reasons(const SampleSet& s) { return dexmon::daemon::judge(s, 0, false, false).reasons; }

// What the daemon core does with frames, without the model: monitor, then assembler.
struct Harness {
    dexmon::adapter::DexmonAdapter bus;
    BusMonitor mon{bus};
    SampleAssembler as;
    std::vector<SampleSet> sets;
    explicit Harness(const AssemblerParams& p = {}) : as(p) {}
    void advance(int64_t t)
    {
        SampleSet s;
        while (as.advance(t, s)) sets.push_back(s);
    }
    void feed(const Frame& f)
    {
        advance(f.rx_us);
        const dexmon::adapter::Decoded& d = mon.on_frame(f);
        if (!d.accepted()) return;
        for (int i = 0; i < d.n; ++i) {
            const dexmon::adapter::Reading& r = d.r[size_t(i)];
            SampleSet s;
            bool got = false;
            switch (r.kind) {
            case dexmon::adapter::Reading::SYNC: got = as.on_sync(r.counter, f.rx_us, s); break;
            case dexmon::adapter::Reading::JOINT: got = as.on_joint(r, f.rx_us, s); break;
            case dexmon::adapter::Reading::MOTOR: as.on_motor(r, f.rx_us); break;
            case dexmon::adapter::Reading::PRESSURE: as.on_pressure(r, f.rx_us); break;
            case dexmon::adapter::Reading::NMT:
            case dexmon::adapter::Reading::EMCY: break;
            }
            if (got) sets.push_back(s);
        }
    }
};

// One SYNC period at t: SYNC, then joints in `mask` 100 us apart from t + 100 us.
void period(Harness& h, Bus& b, int64_t t, uint8_t mask = 0x3F, bool with_sync = true)
{
    if (with_sync) h.feed(b.sync_f(t));
    for (int j = 1; j <= 6; ++j)
        if (mask & (1u << (j - 1))) h.feed(b.js_f(j, 262144 * (j % 2 ? 1 : -1), int16_t(1000 * j), t + 100 * j));
}

void test_sample_sets_sync_grouping(void** state)
{
    (void)state;
    AssemblerParams p;
    p.offset_rad[1] = 0.1; // joint 2
    p.sign[2] = -1;        // joint 3
    Harness h(p);
    Bus b;
    h.feed(b.pr_f(45000, 250, T0 - 500));
    for (int k = 0; k < 3; ++k) period(h, b, T0 + 2000 * k);
    assert_int_equal(h.sets.size(), 3);
    for (int k = 0; k < 3; ++k) {
        const SampleSet& s = h.sets[size_t(k)];
        assert_true(s.t_us == T0 + 2000 * k);
        assert_true(s.closed_us == T0 + 2000 * k + 600); // the sixth joint completes it
        assert_true(s.trigger_rx_us == s.closed_us);
        assert_int_equal(s.sync_counter, k + 1);
        assert_false(s.partial);
        assert_int_equal(s.present_mask, 0x3F);
        assert_int_equal(reasons(s), 0);
        assert_true(std::fabs(s.pressure_pa - 45e6) < 1e-6);
        assert_true(std::fabs(s.oil_temp_c - 2.5) < 1e-12);
    }
    const SampleSet& s = h.sets[2];
    // 262144 counts = pi/2; joint 2 = -(pi/2) - 0.1; joint 3 = -(+pi/2)
    assert_true(std::fabs(s.joints[0].q_rad - M_PI / 2) < 1e-12);
    assert_true(std::fabs(s.joints[1].q_rad - (-M_PI / 2 - 0.1)) < 1e-12);
    assert_true(std::fabs(s.joints[2].q_rad - (-M_PI / 2)) < 1e-12);
    assert_true(std::fabs(s.joints[2].qd_rad_s - (-0.3)) < 1e-12);
    assert_true(std::fabs(s.joints[5].qd_rad_s - 0.6) < 1e-12);
    assert_int_equal(s.joints[0].flags, kFlagMotorEnabled | kFlagMotorStale); // no JOINT_MOTOR yet
    assert_true(h.as.sync_present());
    assert_int_equal(h.as.sets(), 3);
    assert_int_equal(h.as.partial_sets(), 0);
}

struct PartialCase {
    const char* name;
    uint8_t masks[4]; // joints sent in periods 0..3
    bool sync[4];     // SYNC sent in period k
    size_t n_sets;
    // expected per set
    int64_t t_off[4], closed_off[4];
    uint8_t present[4];
    uint32_t reasons[4];
};

// Pressure is fresh throughout; times relative to T0; periods 2000 us apart; the stream
// ends after period 3 and time runs on to T0 + 8000 + 3000.
const PartialCase kPartial[] = {
    {"all complete",
     {0x3F, 0x3F, 0x3F, 0x3F},
     {1, 1, 1, 1},
     4,
     {0, 2000, 4000, 6000},
     {600, 2600, 4600, 6600},
     {0x3F, 0x3F, 0x3F, 0x3F},
     {0, 0, 0, 0}},
    {"joint 6 lost once: closed by the next SYNC",
     {0x3F, 0x1F, 0x3F, 0x3F},
     {1, 1, 1, 1},
     4,
     {0, 2000, 4000, 6000},
     {600, 4000, 4600, 6600},
     {0x3F, 0x1F, 0x3F, 0x3F},
     {0, 16, 0, 0}},
    {"last set incomplete: closed 1.5 periods after its SYNC",
     {0x3F, 0x3F, 0x3F, 0x3D},
     {1, 1, 1, 1},
     4,
     {0, 2000, 4000, 6000},
     {600, 2600, 4600, 9000},
     {0x3F, 0x3F, 0x3F, 0x3D},
     {0, 0, 0, 16}},
    // joint 4 silent from period 1: last rx at T0+400, stale after T0+6400 (3 periods)
    {"joint 4 silent goes stale after 3 periods",
     {0x3F, 0x37, 0x37, 0x37},
     {1, 1, 1, 1},
     4,
     {0, 2000, 4000, 6000},
     {600, 4000, 6000, 9000},
     {0x3F, 0x37, 0x37, 0x37},
     {0, 16, 16, 16 | 1}},
    // SYNC of period 2 lost: its joint frames are orphans, the set of period 1 closes at its deadline
    {"a lost SYNC",
     {0x3F, 0x3F, 0x3F, 0x3F},
     {1, 1, 0, 1},
     3,
     {0, 2000, 6000, 0},
     {600, 2600, 6600, 0},
     {0x3F, 0x3F, 0x3F, 0},
     {0, 0, 0, 0}},
};

void test_sample_sets_partial_and_stale(void** state)
{
    (void)state;
    for (const PartialCase& c : kPartial) {
        Harness h;
        Bus b;
        for (int k = 0; k < 4; ++k) {
            int64_t t = T0 + 2000 * k;
            if (k % 2 == 0) h.feed(b.pr_f(1000, 200, t + 50));
            period(h, b, t, c.masks[k], c.sync[k]);
        }
        h.advance(T0 + 6000 + 3000);
        if (h.sets.size() != c.n_sets) fail_msg("%s: %zu sets, want %zu", c.name, h.sets.size(), c.n_sets);
        for (size_t i = 0; i < c.n_sets; ++i) {
            const SampleSet& s = h.sets[i];
            if (s.t_us != T0 + c.t_off[i] || s.closed_us != T0 + c.closed_off[i] || s.present_mask != c.present[i] ||
                reasons(s) != c.reasons[i] || s.partial != (c.present[i] != 0x3F))
                fail_msg("%s: set %zu: t %+lld closed %+lld mask %02x reasons %u partial %d", c.name, i,
                         (long long)(s.t_us - T0), (long long)(s.closed_us - T0), s.present_mask, reasons(s),
                         s.partial);
        }
    }
}

// Timeouts at their exact boundaries: joint 3 periods, pressure 100 ms, node 3 s.
void test_sample_sets_timeouts(void** state)
{
    (void)state;
    Harness h;
    Bus b;
    h.feed(b.hb_f(3, T0));
    h.feed(b.pr_f(1000, 200, T0));
    h.feed(b.sync_f(T0));
    h.feed(b.js_f(2, 0, 0, T0 + 100));
    assert_true(h.as.joint_stale_at_us(1) == T0 + 100 + 6000);
    assert_false(h.as.joint_stale(1, T0 + 6100));
    assert_true(h.as.joint_stale(1, T0 + 6101));
    // never seen: stale joint_stale_us after the start (the first frame, T0)
    assert_false(h.as.joint_stale(0, T0 + 6000));
    assert_true(h.as.joint_stale(0, T0 + 6001));
    assert_false(h.as.pressure_stale(T0 + 100000));
    assert_true(h.as.pressure_stale(T0 + 100001));
    int n3 = dxm_node_slot(3), n16 = dxm_node_slot(16);
    assert_false(h.mon.node_lost(n3, T0 + 3000000));
    assert_true(h.mon.node_lost(n3, T0 + 3000001));
    assert_true(h.mon.node_lost_at_us(n16) == T0 + 3000000); // never seen: from the start
    assert_int_equal(h.mon.node_nmt_state(n3), 5);
    assert_int_equal(h.mon.node_nmt_state(n16), -1);
    // The set closes partial at T0 + 3000 with joint 2 present, the rest never seen: NO_DATA
    h.advance(T0 + 3000);
    assert_int_equal(h.sets.size(), 1);
    assert_int_equal(h.sets[0].present_mask, 0x02);
    assert_int_equal(reasons(h.sets[0]), kInvalidPartialSet | kInvalidNoData);
    assert_false(h.sets[0].joints[0].stale);
    // pressure fault bit and encoder fault bit
    h.feed(b.pr_f(1000, 200, T0 + 4000, true));
    h.feed(b.sync_f(T0 + 4000));
    for (int j = 1; j <= 6; ++j) h.feed(b.js_f(j, 0, 0, T0 + 4000 + 10 * j, j == 5));
    assert_int_equal(h.sets.size(), 2);
    assert_int_equal(reasons(h.sets[1]), kInvalidPressureFault | kInvalidEncoderFault);
    assert_true(h.sets[1].joints[4].flags & kFlagEncoderFault);
    assert_false(h.sets[1].joints[3].flags & kFlagEncoderFault);
}

// The stale flags of a closed set at their boundaries: joint 4's last rx at T0 + 400 and the
// pressure's at T0 + 50; a set opened 3000 us before closed_off closes partial at its
// deadline, closed_off, without joint 4. Stale when closed_us - last rx > the timeout (6000 us,
// 100000 us): not at it.
struct StaleCase {
    const char* name;
    int64_t closed_off;
    bool joint4_stale, pressure_stale;
};
const StaleCase kStale[] = {
    {"joint 4 at its timeout", 6400, false, false},
    {"joint 4 1 us past it", 6401, true, false},
    {"pressure at its timeout", 100050, true, false},
    {"pressure 1 us past it", 100051, true, true},
};

void test_sample_sets_stale_flags_in_a_closed_set(void** state)
{
    (void)state;
    for (const StaleCase& c : kStale) {
        Harness h;
        Bus b;
        h.feed(b.pr_f(1000, 200, T0 + 50));
        period(h, b, T0);
        period(h, b, T0 + c.closed_off - 3000, 0x37);
        h.advance(T0 + c.closed_off - 1);
        if (h.sets.size() != 1) fail_msg("%s: %zu sets before the deadline, want 1", c.name, h.sets.size());
        h.advance(T0 + c.closed_off);
        if (h.sets.size() != 2) fail_msg("%s: %zu sets, want 2", c.name, h.sets.size());
        const SampleSet& s = h.sets[1];
        assert_true(s.closed_us == T0 + c.closed_off);
        assert_int_equal(s.present_mask, 0x37);
        const JointSample& j4 = s.joints[3];
        const uint32_t want = kInvalidPartialSet | (c.joint4_stale ? kInvalidJointStale : 0u) |
                              (c.pressure_stale ? kInvalidPressureStale : 0u);
        if (j4.stale != c.joint4_stale || bool(j4.flags & kFlagStale) != c.joint4_stale ||
            s.pressure_stale != c.pressure_stale || reasons(s) != want)
            fail_msg("%s: joint 4 stale %d (flag %d), pressure stale %d, reasons %u; want %d, %d, %u", c.name, j4.stale,
                     bool(j4.flags & kFlagStale), s.pressure_stale, reasons(s), c.joint4_stale, c.pressure_stale, want);
        for (int j : {0, 1, 2, 4, 5}) assert_false(s.joints[size_t(j)].stale); // present in the set
        // the same verdict as the latest state's at that time
        assert_int_equal(h.as.joint_stale(3, s.closed_us), c.joint4_stale);
        assert_int_equal(h.as.pressure_stale(s.closed_us), c.pressure_stale);
    }
}

// Without SYNC: grouping by arrival after no_sync_after_us (3 periods) of JOINT_STATE.
void test_sample_sets_arrival_grouping(void** state)
{
    (void)state;
    Harness h;
    Bus b;
    for (int k = 0; k < 10; ++k) {
        h.feed(b.pr_f(1000, 200, T0 + 2000 * k + 50));
        period(h, b, T0 + 2000 * k, 0x3F, false);
    }
    assert_false(h.as.sync_present());
    // first JOINT_STATE at T0+100: arrival mode from T0+6101; the frame of period 3 at
    // T0+6100 is still an orphan, so the first set opens at T0+6200 (joints 2..6) and is
    // closed partial by joint 1 of period 4 (1.9 ms later: the next burst); then in step.
    assert_int_equal(h.as.orphan_frames(), 3 * 6 + 1);
    assert_int_equal(h.sets.size(), 7);
    assert_true(h.sets[0].t_us == T0 + 6200);
    assert_true(h.sets[0].closed_us == T0 + 8100);
    assert_int_equal(h.sets[0].present_mask, 0x3E);
    assert_int_equal(reasons(h.sets[0]), kInvalidPartialSet);
    for (size_t i = 1; i < h.sets.size(); ++i) {
        assert_int_equal(h.sets[i].sync_counter, -1);
        assert_true(h.sets[i].t_us == T0 + 8100 + 2000 * int64_t(i - 1));
        assert_true(h.sets[i].closed_us == h.sets[i].t_us + 500);
        assert_false(h.sets[i].partial);
        assert_int_equal(reasons(h.sets[i]), 0);
    }
    // a repeated joint closes the set partial and opens the next
    h.feed(b.js_f(1, 0, 0, T0 + 30000));
    h.feed(b.js_f(2, 0, 0, T0 + 30100));
    h.feed(b.js_f(1, 0, 0, T0 + 30200));
    assert_int_equal(h.sets.size(), 8);
    assert_int_equal(h.sets[7].present_mask, 0x03);
    assert_true(h.sets[7].partial);
    // SYNC comes back: the open arrival set is closed, grouping by SYNC again
    h.feed(b.sync_f(T0 + 31000));
    assert_int_equal(h.sets.size(), 9);
    assert_int_equal(h.sets[8].present_mask, 0x01);
    assert_true(h.as.sync_present());
    for (int j = 1; j <= 6; ++j) h.feed(b.js_f(j, 0, 0, T0 + 31000 + 10 * j));
    assert_int_equal(h.sets.size(), 10);
    assert_int_equal(h.sets[9].sync_counter, 1);
    assert_false(h.sets[9].partial);
}

// q-double-dot: qd ramps at 1 rad/s^2 (20 counts of 1e-4 rad/s per 2 ms period). The filter
// output after n samples is the first-order step response 1 - (1 - a)^(n-1), a = dt/(dt+tau).
void test_sample_sets_qdd_filter(void** state)
{
    (void)state;
    Harness h;
    Bus b;
    double dt = 0.002, tau = 1.0 / (2 * M_PI * 20.0), a = dt / (dt + tau);
    for (int k = 0; k < 200; ++k) {
        int64_t t = T0 + 2000 * k;
        h.feed(b.sync_f(t));
        for (int j = 1; j <= 6; ++j) h.feed(b.js_f(j, 0, int16_t(j == 1 ? 20 * k : 0), t + 100 + 7 * j * (k % 3)));
        int n = k; // samples of the difference so far
        double want = 1.0 - std::pow(1.0 - a, n);
        double got = h.sets.back().joints[0].qdd_rad_s2;
        if (std::fabs(got - want) > 1e-9) fail_msg("k=%d: qdd %.12f, want %.12f", k, got, want);
        assert_true(std::fabs(h.sets.back().joints[1].qdd_rad_s2) < 1e-15);
    }
    assert_true(std::fabs(h.sets.back().joints[0].qdd_rad_s2 - 1.0) < 1e-9);
    // a gap longer than 3 periods restarts the filter at 0 (the gap's five SYNCs are lost)
    int64_t t = T0 + 2000 * 200 + 10000;
    for (int lost = 0; lost < 5; ++lost) (void)b.sync_f(0);
    h.feed(b.sync_f(t));
    for (int j = 1; j <= 6; ++j) h.feed(b.js_f(j, 0, 5000, t + 100 * j));
    assert_true(h.sets.back().joints[0].qdd_rad_s2 == 0.0);
}

// q-double-dot between SYNC sets takes dt from the SYNC counter (doc/MODEL.md: the nodes sample on
// the master's clock), not from the rx times: the same ramp with the SYNCs received up to
// 0.9 ms early or late, joint 1 missing from every 7th set and the counter wrapping at 240,
// gives exactly the filter's response at dt = 2 ms (4 ms across a missing set). With the rx
// times' dt it fails at the second sample (0.1842 rad/s^2, want 0.2008: tried).
void test_sample_sets_qdd_sync_counter_dt(void** state)
{
    (void)state;
    Harness h;
    Bus b;
    const double tau = 1.0 / (2 * M_PI * 20.0);
    const int64_t jitter_us[] = {0, 900, -600, 300, -900, 500, 0, -300};
    double want = 0;
    int since = 0; // periods since joint 1's last sample
    for (int k = 0; k < 300; ++k) {
        const int64_t t = T0 + 2000 * k + jitter_us[k % 8];
        h.feed(b.sync_f(t));
        const bool absent = k % 7 == 3;
        for (int j = 1; j <= 6; ++j)
            if (!(j == 1 && absent)) h.feed(b.js_f(j, 0, int16_t(j == 1 ? 20 * k : 0), t + 100 + 50 * j));
        if (absent) {
            ++since;
            continue;
        }
        if (k > 0) {
            const double dt = 0.002 * (since + 1);
            want += dt / (dt + tau) * (1.0 - want);
        }
        since = 0;
        h.advance(t + 1999);
        const double got = h.sets.back().joints[0].qdd_rad_s2;
        if (std::fabs(got - want) > 1e-12) fail_msg("k=%d: qdd %.15f, want %.15f", k, got, want);
    }
    assert_true(std::fabs(want - 1.0) < 1e-9);
}

} // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sample_sets_sync_grouping),
        cmocka_unit_test(test_sample_sets_partial_and_stale),
        cmocka_unit_test(test_sample_sets_timeouts),
        cmocka_unit_test(test_sample_sets_arrival_grouping),
        cmocka_unit_test(test_sample_sets_qdd_filter),
        cmocka_unit_test(test_sample_sets_qdd_sync_counter_dt),
        cmocka_unit_test(test_sample_sets_stale_flags_in_a_closed_set),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
