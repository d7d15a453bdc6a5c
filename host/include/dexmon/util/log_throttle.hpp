// One rule for a log line that can repeat without bound: at most `burst` lines per window of
// the caller's clock (data time in the core and replays, the wall clock live), the rest counted.
//
// Example: LogThrottle t(20, 1000000); 25 malformed lines at one log time -> admit() is true
// for the first 20; once the log time is 1 s on, the next admit() is true and suppressed() is 5
// (the line says "5 more since"), or flush() returns 5 for a summary line of its own.
#pragma once
#include <cstdint>

namespace dexmon::util {

class LogThrottle {
public:
    constexpr LogThrottle(int burst, int64_t window_us) noexcept : burst_(burst), window_us_(window_us) {}

    // One more line of this kind at now_us: true when it may be written (then suppressed() says
    // how many were held back before it), false when it is only counted.
    bool admit(int64_t now_us) noexcept
    {
        ++total_;
        if (used_ == 0 || now_us - window_start_us_ >= window_us_ || now_us < window_start_us_) {
            window_start_us_ = now_us;
            used_ = 0;
        }
        if (used_ < burst_) {
            ++used_;
            reported_ = held_;
            held_ = 0;
            return true;
        }
        ++held_;
        return false;
    }
    // Lines held back before the line admit() just let through.
    int64_t suppressed() const noexcept { return reported_; }
    // Lines held back and not yet reported, once their window is over at now_us (0 before, or
    // when there are none), for a summary line of their own: that line opens a new window at
    // now_us like any written line, and they count as reported. For a timer or the end.
    int64_t flush(int64_t now_us) noexcept
    {
        if (held_ == 0 || now_us - window_start_us_ < window_us_) return 0;
        const int64_t n = held_;
        held_ = 0;
        window_start_us_ = now_us;
        used_ = 1;
        return n;
    }
    // Every line of this kind so far, written or not.
    int64_t total() const noexcept { return total_; }

private:
    int burst_;
    int64_t window_us_;
    int64_t window_start_us_ = 0;
    int used_ = 0;
    int64_t held_ = 0, reported_ = 0, total_ = 0;
};

} // namespace dexmon::util
