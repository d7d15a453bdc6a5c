/* Unit test of util::utc_iso8601 (dexmond's log times) against glibc's gmtime_r and strftime:
 * a table (the epoch, leap days, century years, the last microsecond of a day, before 1970,
 * the fraction truncated) and a sweep of times from 1900 to 2200. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cstdint>
extern "C" {
#include <cmocka.h>
}

#include <cstdio>
#include <cstring>
#include <initializer_list>
#include <ctime>

#include "dexmon/util/clock.hpp"

using dexmon::util::kUtcIsoSize;
using dexmon::util::utc_iso8601;

namespace {

// The same text from the C library: strftime of gmtime_r, the fraction by floor division.
void reference(int64_t t_us, int digits, char* out, size_t n)
{
    const int64_t us_s = 1000000;
    const int64_t s = t_us >= 0 ? t_us / us_s : -((-t_us + us_s - 1) / us_s), frac = t_us - s * us_s;
    const time_t tt = time_t(s);
    tm parts{};
    gmtime_r(&tt, &parts);
    char date[32];
    strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%S", &parts);
    std::snprintf(out, n, "%s.%0*lldZ", date, digits, (long long)(digits == 6 ? frac : frac / 1000));
}

struct Case {
    const char* name;
    int64_t t_us;
    int digits;
    const char* want; // written out by hand, and checked against reference() too
};

const Case kCases[] = {
    {"epoch", 0, 3, "1970-01-01T00:00:00.000Z"},
    {"epoch, microseconds", 0, 6, "1970-01-01T00:00:00.000000Z"},
    {"milliseconds truncated", 1798137601123999, 3, "2026-12-24T18:40:01.123Z"},
    {"the same in microseconds", 1798137601123999, 6, "2026-12-24T18:40:01.123999Z"},
    {"just under a second", 1798137601999999, 3, "2026-12-24T18:40:01.999Z"},
    {"leap day", 1709251199999999, 6, "2024-02-29T23:59:59.999999Z"},
    {"the day after the leap day", 1709251200000000, 3, "2024-03-01T00:00:00.000Z"},
    {"2000 is a leap year", 951782400000000, 3, "2000-02-29T00:00:00.000Z"},
    {"2100 is not", 4107542400000000, 3, "2100-03-01T00:00:00.000Z"},
    {"new year's eve of a leap year", 1735689599500000, 3, "2024-12-31T23:59:59.500Z"},
    {"one microsecond before the epoch", -1, 6, "1969-12-31T23:59:59.999999Z"},
    {"before the epoch, truncated to the past", -1500, 3, "1969-12-31T23:59:59.998Z"},
    {"1900, no leap day", -2203891200000000, 3, "1900-03-01T00:00:00.000Z"},
    {"the last microsecond of int64", INT64_MAX, 6, "294247-01-10T04:00:54.775807Z"},
};

void test_clock_iso8601_table(void** state)
{
    (void)state;
    for (const Case& c : kCases) {
        char got[kUtcIsoSize], ref[64];
        utc_iso8601(c.t_us, got, c.digits);
        reference(c.t_us, c.digits, ref, sizeof ref);
        if (std::strcmp(got, c.want) != 0 || std::strcmp(ref, c.want) != 0)
            fail_msg("%s: %lld us: got %s, gmtime_r %s, want %s", c.name, (long long)c.t_us, got, ref, c.want);
    }
}

// Every 997 h 13 min 7.654321 s from 1900 to 2200 (every day of the year, time and fraction
// drift through), in both precisions.
void test_clock_iso8601_sweep(void** state)
{
    (void)state;
    const int64_t step_us = ((997LL * 60 + 13) * 60 + 7) * 1000000 + 654321;
    int n = 0;
    for (int64_t t = -2208988800000000; t < 7258118400000000; t += step_us, ++n) {
        for (int digits : {3, 6}) {
            char got[kUtcIsoSize], ref[64];
            utc_iso8601(t, got, digits);
            reference(t, digits, ref, sizeof ref);
            if (std::strcmp(got, ref) != 0) fail_msg("%lld us: got %s, gmtime_r %s", (long long)t, got, ref);
        }
    }
    assert_true(n > 2500);
}

} // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_clock_iso8601_table),
        cmocka_unit_test(test_clock_iso8601_sweep),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
