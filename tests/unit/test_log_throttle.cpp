/* Unit test of util::LogThrottle: tables of line times (data time, us) with which lines are
 * written, how many each says were held back, and what a timer's flush() reports. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cstdint>
extern "C" {
#include <cmocka.h>
}

#include <vector>

#include "dexmon/util/log_throttle.hpp"

using dexmon::util::LogThrottle;

namespace {

// One step: a line at t_us (flush false) or a timer's flush at t_us (flush true).
struct Step {
    int64_t t_us;
    bool flush;
    int64_t want; // line: 1 written + held back before it (0 = not written); flush: its count
};

struct Case {
    const char* name;
    int burst;
    int64_t window_us;
    std::vector<Step> steps;
    int64_t total;
};

const Case kCases[] = {
    {"burst then hold", 2, 1000, {{0, false, 1}, {10, false, 1}, {20, false, 0}, {30, false, 0}}, 4},
    // the first line of the next window says what was held back
    {"next window reports", 2, 1000, {{0, false, 1}, {1, false, 1}, {2, false, 0}, {3, false, 0}, {1000, false, 3}}, 5},
    // a timer's flush before the window's end says nothing, after it the count once
    {"flush on a timer",
     1,
     1000,
     {{0, false, 1}, {5, false, 0}, {6, false, 0}, {999, true, 0}, {1000, true, 2}, {1001, true, 0}},
     3},
    // the summary line opens a window: a line right after it is held
    {"flush opens a window",
     1,
     1000,
     {{0, false, 1}, {5, false, 0}, {1000, true, 1}, {1500, false, 0}, {2000, false, 2}},
     4},
    // a clock that steps back starts a new window (a replay of another log, a wall-clock step)
    {"clock back", 1, 1000, {{5000, false, 1}, {5001, false, 0}, {100, false, 2}}, 3},
    {"nothing held", 3, 1000, {{0, false, 1}, {2000, true, 0}, {2000, false, 1}}, 2},
};

void test_log_throttle_table(void**)
{
    for (const Case& c : kCases) {
        LogThrottle t(c.burst, c.window_us);
        for (size_t i = 0; i < c.steps.size(); ++i) {
            const Step& s = c.steps[i];
            const int64_t got = s.flush ? t.flush(s.t_us) : (t.admit(s.t_us) ? 1 + t.suppressed() : 0);
            if (got != s.want)
                fail_msg("%s: step %zu at %lld us: %lld, want %lld", c.name, i, (long long)s.t_us, (long long)got,
                         (long long)s.want);
        }
        assert_int_equal(t.total(), c.total);
    }
}

} // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_log_throttle_table)};
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
