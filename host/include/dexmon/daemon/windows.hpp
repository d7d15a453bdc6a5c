// The core's two sliding windows: E2E errors over the last second of alarm ticks, and the
// model's evaluation times of a status period with their median. Fixed size, no heap.
#pragma once
#include <algorithm>
#include <array>
#include <cstdint>

namespace dexmon::daemon {

// Rate of a cumulative count over the last 100 ticks (1 s at the 10 ms tick); during the
// first second, since the start. Example: counts 0, 3, 3, ... -> 3 until the tick that is
// 100 ticks after the one that saw them, then 0.
class E2ERate {
public:
    void reset() noexcept
    {
        ring_.fill(0);
        ticks_ = 0;
    }
    // Once per tick with the cumulative count; returns the count of the last 100 ticks.
    double tick(int64_t cumulative) noexcept
    {
        const int64_t n = int64_t(ring_.size());
        const int64_t old = ticks_ >= n - 1 ? ring_[size_t((ticks_ + 1) % n)] : 0;
        ring_[size_t(ticks_ % n)] = cumulative;
        ++ticks_;
        return double(cumulative - old);
    }

private:
    std::array<int64_t, 101> ring_{};
    int64_t ticks_ = 0;
};

// The kernel's drops of the last 10 to 11 s of data time: the cumulative count sampled at
// the first tick of each second.
class DropWindow {
public:
    void tick(int64_t t_us, int64_t cumulative) noexcept
    {
        const int64_t sec = t_us / 1000000;
        if (n_ > 0 && sec == sec_) return;
        sec_ = sec;
        ring_[size_t(n_ % int64_t(ring_.size()))] = cumulative;
        ++n_;
    }
    int64_t recent(int64_t cumulative) const noexcept
    {
        if (n_ == 0) return cumulative;
        const int64_t n = int64_t(ring_.size());
        return cumulative - ring_[size_t(n_ >= n ? n_ % n : 0)];
    }

private:
    std::array<int64_t, 10> ring_{};
    int64_t n_ = 0, sec_ = 0;
};

// The last 128 evaluation times of the period; median() ends the period and keeps the last
// median when the period had none.
class EvalTimes {
public:
    void add(double us) noexcept { v_[size_t(n_++ % int64_t(v_.size()))] = us; }
    double median() noexcept
    {
        const size_t n = size_t(std::min<int64_t>(n_, int64_t(v_.size())));
        if (n) {
            std::copy(v_.begin(), v_.begin() + long(n), scratch_.begin());
            std::nth_element(scratch_.begin(), scratch_.begin() + long((n - 1) / 2), scratch_.begin() + long(n));
            median_ = scratch_[(n - 1) / 2];
        }
        n_ = 0;
        return median_;
    }

private:
    std::array<double, 128> v_{}, scratch_{};
    int64_t n_ = 0;
    double median_ = 0;
};

// A boolean that takes a new value only once it has been offered without a break for hold_us.
// Example (hold 5 s): true at 0 s .. 4.9 s -> false; true on to 5.0 s -> true; one false at
// 6 s and true again at 6.1 s -> still true.
struct Debounce {
    int64_t hold_us = 0;
    bool value = false, pending = false;
    int64_t since_us = 0;
    bool step(bool raw, int64_t t_us) noexcept
    {
        if (raw == value) {
            pending = false;
            return value;
        }
        if (!pending) {
            pending = true;
            since_us = t_us;
        }
        if (t_us - since_us >= hold_us) {
            value = raw;
            pending = false;
        }
        return value;
    }
};

} // namespace dexmon::daemon
