// Least-squares descent rate over a window of the pressure history (forecast/descent_rate.hpp).
#include "dexmon/forecast/descent_rate.hpp"

#include <cmath>

namespace dexmon::forecast {

void PressureHistory::push(std::int64_t t_us, double pressure_pa) noexcept
{
    t_us_[head_] = t_us;
    p_pa_[head_] = pressure_pa;
    head_ = (head_ + 1) % kCapacity;
    if (n_ < kCapacity) ++n_;
}

DescentRate PressureHistory::rate(const RateParams& p) const noexcept
{
    DescentRate d;
    if (n_ == 0) return d;
    const int newest = (head_ + kCapacity - 1) % kCapacity;
    const std::int64_t t_end = t_us_[newest];
    const double window_us = p.window_s * 1e6;
    // Times relative to the newest (s) and pressures relative to it: sums without cancellation.
    double st = 0, sp = 0;
    int n = 0;
    for (int k = 0; k < n_; ++k) {
        const int i = (newest - k + kCapacity) % kCapacity;
        if (static_cast<double>(t_end - t_us_[i]) > window_us) break;
        st += static_cast<double>(t_us_[i] - t_end) * 1e-6;
        sp += p_pa_[i] - p_pa_[newest];
        ++n;
    }
    d.n = n;
    if (n < p.min_samples || n < 3) return d;
    const double t_mean = st / n, p_mean = sp / n;
    double stt = 0, stp = 0;
    for (int k = 0; k < n; ++k) {
        const int i = (newest - k + kCapacity) % kCapacity;
        const double t = static_cast<double>(t_us_[i] - t_end) * 1e-6 - t_mean;
        stt += t * t;
        stp += t * (p_pa_[i] - p_pa_[newest] - p_mean);
    }
    if (!(stt > 0)) return d;
    const double b = stp / stt, a = p_mean - b * t_mean;
    double ssr = 0;
    for (int k = 0; k < n; ++k) {
        const int i = (newest - k + kCapacity) % kCapacity;
        const double t = static_cast<double>(t_us_[i] - t_end) * 1e-6;
        const double r = p_pa_[i] - p_pa_[newest] - (a + b * t);
        ssr += r * r;
    }
    d.valid = true;
    d.rate_pa_s = b;
    d.stderr_pa_s = std::sqrt(ssr / (n - 2) / stt);
    d.pressure_pa = p_pa_[newest] + a;
    d.descending = b > 0 && b > p.z_descending * d.stderr_pa_s;
    return d;
}

TimeToCrossing time_to_crossing(const DescentRate& rate, double p_now_pa, double p_cross_pa) noexcept
{
    TimeToCrossing t;
    if (!rate.valid || !rate.descending || !(p_cross_pa > p_now_pa)) return t;
    t.valid = true;
    t.time_s = (p_cross_pa - p_now_pa) / rate.rate_pa_s;
    t.stderr_s = t.time_s * rate.stderr_pa_s / rate.rate_pa_s;
    return t;
}

} // namespace dexmon::forecast
