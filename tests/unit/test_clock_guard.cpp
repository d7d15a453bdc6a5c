// The clock guard (can/clock_guard.hpp) on made-up stamp sequences: lone outliers forward and
// back, runs of them, clock steps both ways (SYNC-aligned and not, at the SYNC counter's wrap
// from 240 to 1), real gaps, a step cut short by the end, small steps back, observe(); and
// RealtimeSteps on clock readings. Every expected output stamp is written out by hand from the
// header's rules.
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "dexmon/can/clock_guard.hpp"

// CMocka last: its fail() macro would clash with the C++ headers.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
extern "C" {
#include <cmocka.h>
}

using dexmon::can::ClockGuard;
using dexmon::can::Frame;

namespace {

constexpr int64_t T0 = 1765000000000000; // 2025-12-06, as the recordings
constexpr int64_t S = 3600000000;        // a step of 1 h
constexpr int kObserve = -1;             // an input row that is an observe(), not a frame

struct In {
    int counter; // 1..240: a SYNC with that counter; 0: another frame; kObserve
    int64_t t_us;
};
struct Case {
    const char* name;
    std::vector<In> in;
    std::vector<int64_t> out; // the stamps delivered, in order
    int64_t faults, steps, gaps;
    ClockGuard::Kind first_kind; // of the first event, if any
    int first_where;             // its frame number (1-based, frames only)
    int64_t first_jump_us;
    bool live = false; // a live socket's guard: no step bridging
};

// A bus at 500 Hz: SYNC k at (k - 1) * 2000 us, two frames after each at +100 and +200.
std::vector<In> bus(int first_sync, int periods, int64_t shift = 0, int counter_jump = 0)
{
    std::vector<In> v;
    for (int p = 0; p < periods; ++p) {
        const int k = first_sync + p;
        const int64_t t = int64_t(k - 1) * 2000 + shift;
        v.push_back({(k - 1 + counter_jump) % 240 + 1, t});
        v.push_back({0, t + 100});
        v.push_back({0, t + 200});
    }
    return v;
}
std::vector<int64_t> stamps(const std::vector<In>& v)
{
    std::vector<int64_t> t;
    for (const In& x : v)
        if (x.counter != kObserve) t.push_back(x.t_us);
    return t;
}
template <class T> std::vector<T> cat(std::vector<T> a, const std::vector<T>& b)
{
    a.insert(a.end(), b.begin(), b.end());
    return a;
}
std::vector<In> every_100us(int64_t from, int n, int64_t shift = 0)
{
    std::vector<In> v;
    for (int i = 0; i < n; ++i) v.push_back({0, from + i * 100 + shift});
    return v;
}

std::vector<Case> cases()
{
    using K = ClockGuard::Kind;
    const auto before = bus(1, 3), after = bus(4, 4); // 9 frames, then 12 (SYNC 4 at 6000 us)
    return {
        {"lone_forward_outlier",
         {{0, 0}, {0, 100}, {0, 200}, {0, 10000300}, {0, 400}, {0, 500}},
         {0, 100, 200, 200, 400, 500},
         1,
         0,
         0,
         K::FAULT,
         4,
         10000100},
        {"lone_backward_outlier",
         {{0, 0}, {0, 100}, {0, 200}, {0, -9999700}, {0, 400}},
         {0, 100, 200, 200, 400},
         1,
         0,
         0,
         K::FAULT,
         4,
         -9999900},
        {"two_outliers_in_a_row",
         {{0, 0}, {0, 100}, {0, 5000200}, {0, 5000300}, {0, 400}},
         {0, 100, 100, 100, 400},
         2,
         0,
         0,
         K::FAULT,
         3,
         5000100},
        {"outlier_then_one_the_other_way",
         {{0, 0}, {0, 100}, {0, 5000200}, {0, -5000300}, {0, 400}},
         {0, 100, 100, 100, 400},
         2,
         0,
         0,
         K::FAULT,
         3,
         5000100},
        // the SYNC counter runs on: a step of the logging clock, bridged exactly (median period
        // 2000 us: SYNC 4, the first frame after the step, lands at 6000 us)
        {"forward_step_sync_runs_on", cat(before, bus(4, 4, S)), stamps(cat(before, after)), 0, 1, 0, K::STEP, 10, S},
        {"backward_step_sync_runs_on", cat(before, bus(4, 4, -S)), stamps(cat(before, after)), 0, 1, 0, K::STEP, 10,
         -S},
        // a step exactly where the SYNC counter wraps (238 239 240 | 1 2 3 4): 240 -> 1 runs
        // on (a forward step, not a gap) and is one period (SYNC 1 lands at 480000 us)
        {"forward_step_at_the_counter_wrap", cat(bus(238, 3), bus(241, 4, S)), stamps(bus(238, 7)), 0, 1, 0, K::STEP,
         10, S},
        {"backward_step_at_the_counter_wrap", cat(bus(238, 3), bus(241, 4, -S)), stamps(bus(238, 7)), 0, 1, 0, K::STEP,
         10, -S},
        // periods counted across the wrap: SYNC 240 lost in the step (its two frames held first),
        // 239 -> 1 is two periods: SYNC 1 lands at 480000 us, the first held frame at 478100 us
        {"backward_step_lost_sync_across_the_wrap", cat(bus(237, 3), cat(every_100us(478100, 2, -S), bus(241, 3, -S))),
         cat(stamps(bus(237, 3)), cat(stamps(every_100us(478100, 2)), stamps(bus(241, 3)))), 0, 1, 0, K::STEP, 10, -S},
        // the same counter after the step (3 | 3, a whole turn of 240 periods: 480000 us later)
        {"backward_step_a_whole_turn", cat(bus(1, 3), bus(243, 4, -S)), stamps(cat(bus(1, 3), bus(243, 4))), 0, 1, 0,
         K::STEP, 10, -S},
        // the counter jumped (SYNCs 4..103 missing): the bus was silent, the stamps are kept
        {"forward_gap_sync_jumps", cat(before, bus(4, 4, S, 100)), stamps(cat(before, bus(4, 4, S))), 0, 0, 1, K::GAP,
         10, S + 6000 - 4200},
        // no SYNC on the bus: no evidence, a forward jump is a gap; a backward one is a step,
        // its first frame 100 us (the last gap) after the reference
        {"forward_jump_without_sync", cat(every_100us(0, 5), every_100us(500, 10, S)),
         cat(stamps(every_100us(0, 5)), stamps(every_100us(500, 10, S))), 0, 0, 1, K::GAP, 6, S + 100},
        {"backward_step_without_sync", cat(every_100us(0, 5), every_100us(500, 10, -S)), stamps(every_100us(0, 15)), 0,
         1, 0, K::STEP, 6, -S},
        // the log ends 3 frames after a jump: too few to call it a step, all 4 are faults
        {"jump_cut_short_by_the_end", cat(every_100us(0, 5), every_100us(500, 4, S)),
         cat(stamps(every_100us(0, 5)), {400, 400, 400, 400}), 4, 0, 0, K::FAULT, 6, S + 100},
        // up to kMaxJumpUs back or ahead passes as it is (the core counts a late frame)
        {"small_steps_pass",
         {{0, 0}, {0, 100}, {0, -1900000}, {0, 200}, {0, 2000200}, {0, 2000300}},
         {0, 100, -1900000, 200, 2000200, 2000300},
         0,
         0,
         0,
         K::FAULT,
         0,
         0},
        // a live source saw its socket empty up to 10 s: the frame at 10 s is no jump
        {"observe_moves_the_reference",
         {{0, 0}, {0, 100}, {kObserve, 10000000}, {0, 10000100}, {0, 10000200}},
         {0, 100, 10000100, 10000200},
         0,
         0,
         0,
         K::FAULT,
         0,
         0},
        // live (no bridging): a run 4 s behind the socket's time is frames the kernel queued
        // late, kept as they are; a run ahead with the SYNC counter running on is kept too; a
        // lone stamp far off is still a fault
        {"live_late_run_kept", cat(cat(before, {{kObserve, 4004200}}), bus(4, 4)), stamps(cat(before, after)), 0, 0, 1,
         K::GAP, 10, 6000 - 4004200, true},
        {"live_forward_run_kept", cat(before, bus(4, 4, S)), stamps(cat(before, bus(4, 4, S))), 0, 0, 1, K::GAP, 10,
         S + 1800, true},
        {"live_lone_outlier_fault",
         {{0, 0}, {0, 100}, {0, 10000200}, {0, 300}},
         {0, 100, 100, 300},
         1,
         0,
         0,
         K::FAULT,
         3,
         10000100,
         true},
    };
}

void test_clock_guard_case(void** state)
{
    const Case& c = *static_cast<const Case*>(*state);
    ClockGuard g(!c.live);
    std::vector<Frame> got;
    int n = 0;
    auto drain = [&] {
        Frame f;
        while (g.pop(f)) got.push_back(f);
    };
    for (const In& x : c.in) {
        if (x.counter == kObserve) {
            g.observe(T0 + x.t_us);
            continue;
        }
        Frame f;
        f.id = x.counter ? ClockGuard::kSyncId : 0x181;
        f.dlc = 3;
        f.data[0] = uint8_t(x.counter ? x.counter : 0x55);
        ++n;
        std::memcpy(f.data + 1, &n, 2); // the frame's number, to check the order
        f.rx_us = T0 + x.t_us;
        g.push(f, n);
        drain();
    }
    g.finish();
    drain();
    assert_int_equal(got.size(), c.out.size());
    for (size_t i = 0; i < got.size(); ++i) {
        int k = 0;
        std::memcpy(&k, got[i].data + 1, 2);
        assert_int_equal(k, int(i) + 1); // each frame once, in order
        if (got[i].rx_us != T0 + c.out[i])
            fail_msg("frame %zu: stamp %lld us, want %lld", i + 1, (long long)(got[i].rx_us - T0), (long long)c.out[i]);
    }
    assert_int_equal(g.faults(), c.faults);
    assert_int_equal(g.steps(), c.steps);
    assert_int_equal(g.gaps(), c.gaps);
    ClockGuard::Event e;
    const bool any = g.pop_event(e);
    assert_int_equal(any, c.faults + c.steps + c.gaps > 0);
    if (!any) return;
    assert_int_equal(int(e.kind), int(c.first_kind));
    assert_int_equal(e.where, c.first_where);
    assert_int_equal(e.jump_us, c.first_jump_us);
}

// RealtimeSteps: the realtime clock set forward 1 h, then back 10 s; slewing followed.
void test_clock_guard_realtime_steps(void**)
{
    dexmon::can::RealtimeSteps r;
    const int64_t rt0 = T0, m0 = 5000000;
    struct Reading {
        int64_t rt_us, mono_us;
        bool step;
        int64_t corrected_us;
    } rows[] = {
        {rt0, m0, false, rt0},
        {rt0 + 1000000, m0 + 1000000, false, rt0 + 1000000},
        {rt0 + 2000050, m0 + 2000000, false, rt0 + 2000050},               // slewed 50 us: followed
        {rt0 + 3000050 + S, m0 + 3000000, true, rt0 + 3000050},            // set 1 h ahead: bridged
        {rt0 + 4000050 + S, m0 + 4000000, false, rt0 + 4000050},           // and stays bridged
        {rt0 + 5000050 + S - 10000000, m0 + 5000000, true, rt0 + 5000050}, // set back 10 s
    };
    for (const Reading& x : rows) {
        assert_int_equal(r.correct(x.rt_us, x.mono_us), x.corrected_us); // before update: what it would do
        assert_int_equal(r.update(x.rt_us, x.mono_us), x.step);
        assert_int_equal(x.rt_us - r.bridged_us(), x.corrected_us);
    }
    assert_int_equal(r.steps(), 2);
    assert_int_equal(r.last_step_us(), -10000000);
}

} // namespace

int main()
{
    static std::vector<Case> all = cases();
    static std::vector<std::string> names;
    names.reserve(all.size());
    std::vector<CMUnitTest> tests;
    for (Case& c : all) {
        names.push_back(std::string("test_clock_guard_") + c.name);
        tests.push_back({names.back().c_str(), test_clock_guard_case, nullptr, nullptr, &c});
    }
    tests.push_back(cmocka_unit_test(test_clock_guard_realtime_steps));
    return _cmocka_run_group_tests("clock_guard", tests.data(), tests.size(), nullptr, nullptr);
}
