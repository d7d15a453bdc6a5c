// Guidance: the gradient of I_mean with respect to q, and the best nearby posture within the
// URDF limits and a per-joint step bound, free or keeping the tool point fixed.
//
// Gradient: central differences dI/dq_j = (I(q + h e_j) - I(q - h e_j)) / (2h), 12 full
// evaluations. h = 1e-5 rad: the truncation error h^2 I'''/6 and the rounding error
// eps I / h are both about 1e-10 of the gradient for I ~ 0.3 m and I''' ~ 10 m/rad^3, and h
// is far below the distance to the model's kinks (Eq. 18's two branches, |W|, |O|, the signs
// in Eq. 17), so a kink rarely falls inside [q - h, q + h].
//
// Free (suggest_free): projected gradient ascent in the box B = [q0 - step_bound, q0 + step_bound]
// intersected with the limits: each iteration takes the gradient, drops the components that
// push a joint at a face of B outwards, and moves along it (the fastest joint by the whole
// step bound first), clamped to B, halving the step until I_mean rises.
// Tool fixed (suggest_tool_fixed): the same ascent along the gradient projected on the null
// space of J_v, d = (1 - J_v+ J_v) g, over the joints not held at a face of B; after each step
// Gauss-Newton corrections q -= J_v+ (x(q) - x(q0)) bring the tool point back to within
// tool_tol_m, and a step whose correction leaves B or does not converge is halved.
// Both accept a step only where I_mean (a full evaluation) rises: the result is never below
// the current I_mean, and q0 itself when nothing nearby is better or q0 is outside its limits.
//
// Example: q = (0, 30, -30, 0, 45, 0) deg at rest, hydraulic_22 at 70 MPa: I_mean 0.2763 m;
// free 0.2896 m (the tool 23 mm away), tool fixed 0.2878 m (the tool within 1e-6 m).
#pragma once

#include "dexmon/dexterity/evaluator.hpp"

namespace dexmon::forecast {

struct GuidanceParams {
    double gradient_step_rad = 1e-5;
    double step_bound_rad = 15 * 3.14159265358979323846 / 180; // per joint, from the current q
    int max_iterations = 20;                                   // gradient evaluations (12 evaluate() calls each)
    int max_halvings = 8;                                      // of one iteration's step before it gives up
    double min_gain_m = 1e-7;                                  // an iteration that gains less ends the ascent
    double tool_tol_m = 1e-6; // tool-fixed: the tool point's distance from where it was
    int max_corrections = 8;  // tool-fixed: Gauss-Newton corrections after a step
};

struct Suggestion {
    Vec6 q_rad = Vec6::Zero();  // the suggested posture
    Vec6 dq_rad = Vec6::Zero(); // q_rad - the current posture
    double i_mean_now_m = 0;    // at the current posture
    double i_mean_m = 0;        // at the suggested one (a full evaluation there)
    double tool_moved_m = 0;    // |x(q_rad) - x(q_now)|
    int iterations = 0;         // accepted steps
    int evaluations = 0;        // evaluate() calls (kinematics-only corrections not counted)
    bool improved = false;      // i_mean_m > i_mean_now_m
};

// Central-difference gradient of I_mean at `at` (velocities, pressure, oil as given), m/rad.
Vec6 i_mean_gradient(Evaluator& ev, const EvalInput& at, double step_rad) noexcept;

// No heap allocation in either.
Suggestion suggest_free(Evaluator& ev, const EvalInput& at, const GuidanceParams& p) noexcept;
Suggestion suggest_tool_fixed(Evaluator& ev, const EvalInput& at, const GuidanceParams& p) noexcept;

} // namespace dexmon::forecast
