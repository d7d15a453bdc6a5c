// The system's clocks read in one place: CLOCK_REALTIME (us since the Unix epoch, the time
// base of frames, messages and commands) and CLOCK_MONOTONIC (pacing, timeouts, durations).
#pragma once
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <ctime>

namespace dexmon::util {

inline int64_t clock_ns(clockid_t id) noexcept
{
    timespec ts;
    clock_gettime(id, &ts);
    return int64_t(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

// Microseconds since the Unix epoch (the wall clock; it can step).
inline int64_t realtime_us() noexcept { return clock_ns(CLOCK_REALTIME) / 1000; }
// Microseconds and nanoseconds of the monotonic clock (never steps; its origin is arbitrary).
inline int64_t mono_us() noexcept { return clock_ns(CLOCK_MONOTONIC) / 1000; }
inline int64_t mono_ns() noexcept { return clock_ns(CLOCK_MONOTONIC); }

// Sleeps about `us` microseconds; a signal cuts it short (the caller loops or checks its flag).
inline void sleep_us(int64_t us) noexcept
{
    timespec ts{time_t(us / 1000000), long(us % 1000000) * 1000};
    nanosleep(&ts, nullptr);
}

// "2026-12-24T18:40:01.123Z": t_us (us since the Unix epoch) as ISO 8601 UTC with frac_digits
// (3 or 6) digits of the second, truncated toward the past (a time never reads later than it
// was), into out. The calendar by integer arithmetic (days to civil date, proleptic
// Gregorian): no time zone file, no lock, no heap, so the core thread may log with it.
// "YYYY-MM-DDTHH:MM:SS.ffffffZ" and its NUL are 28; any int64 t_us fits in 32 (its years have
// at most six digits and a sign).
constexpr size_t kUtcIsoSize = 32;
inline const char* utc_iso8601(int64_t t_us, char (&out)[kUtcIsoSize], int frac_digits = 3) noexcept
{
    const int64_t us_day = int64_t(86400) * 1000000;
    const int64_t day = (t_us >= 0 ? t_us : t_us - us_day + 1) / us_day, us = t_us - day * us_day;
    const int64_t z = day + 719468, era = (z >= 0 ? z : z - 146096) / 146097, doe = z - era * 146097;
    const int64_t yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
    const int64_t doy = doe - (365 * yoe + yoe / 4 - yoe / 100), mp = (5 * doy + 2) / 153;
    const int64_t mday = doy - (153 * mp + 2) / 5 + 1, month = mp < 10 ? mp + 3 : mp - 9;
    const int64_t year = yoe + era * 400 + (month <= 2), sec = us / 1000000;
    const bool micro = frac_digits >= 6;
    // The length is checked (not left to the compiler's range analysis, which differs between
    // the builds' flags): a text that did not fit reads as unknown.
    const int n =
        std::snprintf(out, kUtcIsoSize, "%04lld-%02lld-%02lldT%02lld:%02lld:%02lld.%0*lldZ", (long long)year,
                      (long long)month, (long long)mday, (long long)(sec / 3600), (long long)(sec / 60 % 60),
                      (long long)(sec % 60), micro ? 6 : 3, (long long)(micro ? us % 1000000 : us % 1000000 / 1000));
    if (n < 0 || size_t(n) >= kUtcIsoSize) std::snprintf(out, kUtcIsoSize, "(time unknown)");
    return out;
}

} // namespace dexmon::util
