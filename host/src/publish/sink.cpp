// LatencyWindow: ring of the latest samples, nearest-rank percentiles.
#include "dexmon/publish/sink.hpp"

#include <algorithm>
#include <cmath>

namespace dexmon::publish {

void LatencyWindow::add(double us) noexcept
{
    std::lock_guard<std::mutex> lock(mu_);
    v_[n_ % kCapacity] = us;
    if (n_ == 0 || us > max_) max_ = us;
    ++n_;
}

LatencyWindow::Figures LatencyWindow::take() noexcept
{
    std::lock_guard<std::mutex> lock(mu_);
    Figures f;
    const size_t n = n_ < kCapacity ? n_ : kCapacity;
    if (n) {
        f.p50_us = percentile(50, n);
        f.p99_us = percentile(99, n);
        f.max_us = max_;
    }
    n_ = 0;
    max_ = 0;
    return f;
}

double LatencyWindow::percentile(double p, size_t n) noexcept
{
    std::copy(v_.begin(), v_.begin() + long(n), scratch_.begin());
    double r = std::ceil(p / 100.0 * double(n)); // nearest rank, 1-based
    size_t k = r < 1 ? 0 : size_t(r) - 1;
    if (k >= n) k = n - 1;
    std::nth_element(scratch_.begin(), scratch_.begin() + long(k), scratch_.begin() + long(n));
    return scratch_[k];
}

} // namespace dexmon::publish
