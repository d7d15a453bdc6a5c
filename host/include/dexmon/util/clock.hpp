// The system's clocks read in one place: CLOCK_REALTIME (us since the Unix epoch, the time
// base of frames, messages and commands) and CLOCK_MONOTONIC (pacing, timeouts, durations).
#pragma once
#include <cstdint>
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

} // namespace dexmon::util
