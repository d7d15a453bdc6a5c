// The crossing search of forecast/crossing.hpp: one scan over pressure, bisection per bracket.
#include "dexmon/forecast/crossing.hpp"

#include <algorithm>

namespace dexmon::forecast {
namespace {

struct Probe {
    Evaluator& ev;
    EvalInput in;
    EvalResult r;
    int evaluations = 0;
    bool fault = false;
    // I_mean at pressure p_pa (the posture's stages from the first full evaluation).
    double at(double p_pa) noexcept
    {
        in.pressure_pa = p_pa;
        ev.evaluate_viscosity(in, r);
        ++evaluations;
        fault = fault || r.numeric_fault;
        return r.i_mean_m;
    }
};

double depth_of(const Evaluator& ev, double p_pa) { return p_pa * 1e-6 / ev.params().mpa_per_m; }

void set_found(Crossing& c, const Evaluator& ev, double p_pa, double i_mean_m)
{
    c.found = true;
    c.pressure_pa = p_pa;
    c.depth_m = depth_of(ev, p_pa);
    c.i_mean_m = i_mean_m;
}

// Halves [lo, hi] (I_mean(lo) > threshold >= I_mean(hi) = i_hi) to at most tol_pa wide.
void bisect(Probe& pr, Crossing& c, double lo, double hi, double i_hi, double tol_pa) noexcept
{
    while (hi - lo > tol_pa && !pr.fault) {
        const double mid = 0.5 * (lo + hi);
        const double i = pr.at(mid);
        if (i <= c.threshold_m)
            hi = mid, i_hi = i;
        else
            lo = mid;
    }
    if (!pr.fault) set_found(c, pr.ev, hi, i_hi);
}

} // namespace

CrossingSearch find_crossings(Evaluator& ev, const EvalInput& at, const double* thresholds_m, int n,
                              const CrossingParams& p) noexcept
{
    CrossingSearch s;
    s.n = std::clamp(n, 0, kMaxThresholds);
    Probe pr{ev, at, EvalResult{}};
    ev.evaluate(pr.in, pr.r);
    pr.evaluations = 1;
    s.i_mean_now_m = pr.r.i_mean_m;
    int pending = 0;
    for (int k = 0; k < s.n; ++k) {
        Crossing& c = s.crossing[k];
        c.threshold_m = thresholds_m[k];
        if (!pr.r.numeric_fault && pr.r.i_mean_m <= c.threshold_m) {
            set_found(c, ev, at.pressure_pa, pr.r.i_mean_m);
            c.below_at_start = true;
        } else
            ++pending;
    }
    pr.fault = pr.r.numeric_fault;
    const double step = std::max(p.scan_step_pa, p.tol_pa);
    for (double prev = at.pressure_pa; pending > 0 && !pr.fault && prev < p.p_max_pa;) {
        const double next = std::min(prev + step, p.p_max_pa);
        const double i = pr.at(next);
        for (int k = 0; k < s.n && !pr.fault; ++k) {
            Crossing& c = s.crossing[k];
            if (c.found || i > c.threshold_m) continue;
            bisect(pr, c, prev, next, i, p.tol_pa);
            --pending;
        }
        prev = next;
    }
    s.numeric_fault = pr.fault;
    s.evaluations = pr.evaluations;
    return s;
}

} // namespace dexmon::forecast
