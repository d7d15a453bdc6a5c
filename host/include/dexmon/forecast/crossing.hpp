// Forecast of the model over pressure: at a state (posture, oil temperature, viscosity factor),
// the pressure and depth in [p_now, p_max] where I_mean first falls to each threshold.
//
// How it searches: a scan of I_mean(p) from p_now upwards in steps of scan_step_pa (p_max the
// last point) stops at the first scan point where I_mean <= threshold; bisection of the bracket
// [previous scan point, that point] then halves it until it is at most tol_pa wide. One scan
// serves every threshold (up to kMaxThresholds). No monotonicity of I_mean(p) is assumed:
// every scan point before the bracket is above the threshold, I_mean(pressure_pa) <= threshold
// and I_mean(pressure_pa - tol_pa or less) > threshold, so the result is the first crossing
// to the scan's resolution; an excursion below a threshold and back above it that starts and
// ends between two scan points is not seen. I_mean is continuous in p (nu(p) is piecewise
// log-linear, Eq. 13, 17, 18 are continuous in mu) except where two semi-axes are equal.
// Only the stages that depend on the oil run per pressure (Evaluator::evaluate_viscosity).
//
// Example: q = (0, 30, -30, 0, 45, 0) deg at rest, hydraulic_22, from 0 MPa, threshold 0.30 m
// -> 63.375 MPa (6337.5 m), I_mean 0.4816 m at 0 MPa; threshold 0.15 m -> 101.488 MPa.
#pragma once

#include "dexmon/dexterity/evaluator.hpp"

namespace dexmon::forecast {

constexpr int kMaxThresholds = 4;

struct CrossingParams {
    double p_max_pa = 110e6;   // the search's end (default: hydraulic_22's last table point)
    double scan_step_pa = 1e6; // the scan's resolution: 1 MPa = 100 m of depth at 0.01 MPa/m
    double tol_pa = 1e3;       // bisection's end: 1 kPa = 0.1 m of depth
};

struct Crossing {
    double threshold_m = 0;
    bool found = false;          // I_mean reaches the threshold in [p_now, p_max]
    bool below_at_start = false; // already at or below it at p_now (pressure_pa = p_now)
    double pressure_pa = 0;      // the first pressure with I_mean <= threshold (found only)
    double depth_m = 0;          // its depth (EvalParams::mpa_per_m)
    double i_mean_m = 0;         // I_mean at pressure_pa
};

struct CrossingSearch {
    int n = 0;                         // thresholds searched
    Crossing crossing[kMaxThresholds]; // in the order given
    double i_mean_now_m = 0;           // I_mean at p_now
    bool numeric_fault = false;        // an evaluation was unsound: nothing found from there on
    int evaluations = 0;               // evaluate() calls (1) + evaluate_viscosity() calls
};

// The crossings of I_mean with thresholds_m[0..n) (n <= kMaxThresholds) above at.pressure_pa,
// at at's posture, velocities, oil temperature and viscosity factor. No heap allocation.
CrossingSearch find_crossings(Evaluator& ev, const EvalInput& at, const double* thresholds_m, int n,
                              const CrossingParams& p) noexcept;

} // namespace dexmon::forecast
