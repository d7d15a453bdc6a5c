// Descent rate from the pressure's recent history: the least-squares slope of pressure against
// time over a window, with its standard error, and the time to a forecast crossing at it.
//
// The slope b of p = a + b t over the n samples of the window, its standard error
// se = sqrt(sum(r^2) / (n - 2) / sum((t - t_mean)^2)) (r the residuals). The arm descends when
// b > z_descending * se and b > 0: while holding or ascending (b not significantly above 0)
// there is no time to a crossing. Example: t = 0, 1, 2, 3 s, p = 0, 1, 1, 3 Pa -> b = 0.9 Pa/s,
// se = sqrt(0.07) = 0.264575 Pa/s, descending at z = 3 (0.9 > 0.794).
#pragma once

#include <array>
#include <cstdint>

namespace dexmon::forecast {

struct RateParams {
    double window_s = 60;    // samples older than this before the newest are not fitted
    double z_descending = 3; // how many standard errors above 0 the slope must be
    int min_samples = 5;     // fewer in the window: no rate
};

struct DescentRate {
    bool valid = false;      // min_samples or more samples spanning a positive time
    int n = 0;               // samples fitted
    double rate_pa_s = 0;    // slope: > 0 descending (pressure rising)
    double stderr_pa_s = 0;  // its standard error
    double pressure_pa = 0;  // the fit at the newest sample's time
    bool descending = false; // rate_pa_s > z_descending * stderr_pa_s and > 0
};

// A fixed-capacity history of (time, pressure) samples; the oldest is overwritten when full.
class PressureHistory {
public:
    static constexpr int kCapacity = 512;
    void push(std::int64_t t_us, double pressure_pa) noexcept;
    void clear() noexcept { n_ = 0; }
    int size() const noexcept { return n_; }
    // The fit over the samples within p.window_s of the newest. No heap allocation.
    DescentRate rate(const RateParams& p) const noexcept;

private:
    std::array<std::int64_t, kCapacity> t_us_{};
    std::array<double, kCapacity> p_pa_{};
    int head_ = 0; // index of the next push
    int n_ = 0;
};

struct TimeToCrossing {
    bool valid = false;  // descending, and the crossing lies ahead (p_cross > p_now)
    double time_s = 0;   // (p_cross - p_now) / rate
    double stderr_s = 0; // first order: time_s * stderr / rate
};

TimeToCrossing time_to_crossing(const DescentRate& rate, double p_now_pa, double p_cross_pa) noexcept;

} // namespace dexmon::forecast
