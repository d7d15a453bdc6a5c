// The measured viscous drag (doc/MODEL.md §9): per joint, recursive least squares with forgetting
// on the motor-shaft residual; pooled, the oil's viscosity against the table's. Pure, no heap.
//
// Per joint j, from motor current i, the state (q̇, q̈) and the model's load L = M q̈ + N q̇ +
// W + g + O (joint side) at the same instant:
//   r_j = K_t,j i_j - L_j / (I_j eta_j) = k_j (c_v,j mu_table I_j q̇_j) + f_c,j sign(q̇_j) / (I_j eta_j)
// The unknowns are k_j, the viscosity against the table (b_j = k_j c_v,j mu_table(p, T); 1 for
// the configured oil), and the seal friction f_c,j. Fitting k rather than b keeps the estimate
// steady while the pressure moves mu_table. A sample is used for joint j only while
// |q̇_j| >= min_speed (below it stiction makes sign(q̇) meaningless and the drag carries no
// information) and |q̈_j| <= max_accel (the filtered q̈ lags the arm's during speed changes).
// Each used sample weighs the older ones by lambda = exp(-dt / time_constant), dt = the sample
// period, so the memory is time_constant seconds of motion, and rest keeps the estimate.
// Standard errors: sigma^2 P / (1 + lambda), sigma^2 the weighted variance of the a-priori
// residuals (white-noise approximation of exponentially weighted least squares).
// A change of the oil (a step: contamination, a refill) shows as innovations of one sign: a
// two-sided CUSUM of e sign(q̇) / sigma (drift 1, limit 8) on an identified joint resets k's
// variance (not f_c's) and the joint's identification, so the step goes into k within a few
// samples instead of the friction absorbing it while old samples are forgotten, and the
// estimate is not confident again before it has settled.
// A joint is identified once it has min_samples used samples and rel_se(k) <= max_rel_se; its
// friction once also se(f_c) <= max_rel_se_friction x the configured f_c (the friction's
// regressor is ~100x smaller than the drag's at speed, so its error is relatively larger).
// Pooled: k = inverse-variance mean over the identified joints; confident when at least
// min_joints are identified and its relative standard error is <= max_rel_se; steady when it
// has been confident for a time constant and moved by at most max_rel_se / 3 x k over it (a
// confident estimate still following a change of the oil is not steady yet).
//
// Example: a joint at I q̇ = 48 rad/s, c_v mu_table = 0.0164 N m s/rad, seal 5 N m through
// I eta = 120: with the oil 1.4x the table r = 1.4 * 0.787 + 0.0417 = 1.144 N m; after enough
// samples at several speeds k_j -> 1.4, f_c,j -> 5 N m.
#pragma once
#include <array>
#include <cstdint>

#include "dexmon/config/config.hpp"

namespace dexmon::estimate {

struct Params {
    double time_constant_s = 3.0;
    double sample_period_s = 0.02; // JOINT_MOTOR period: 10 SYNC periods
    double min_speed_rad_s = 0.02;
    double max_accel_rad_s2 = 0.5;
    int min_samples = 100;
    int min_joints = 2;
    double max_rel_se = 0.03;
    double max_rel_se_friction = 0.15;
    Arr6 ratio{}, efficiency{}, c_v_m3{}, k_t_nm_a{};
    Arr6 coulomb_nm{}; // the configured seal friction: the scale of the friction's identification
};
Params params_of(const Config& cfg);

// One joint's sample: the motor current and the state at its instant.
struct Sample {
    double current_a = 0;
    double qd_rad_s = 0, qdd_rad_s2 = 0;
    double load_nm = 0;       // (M q̈ + N q̇ + W + g + O)_j, joint side
    double mu_table_pa_s = 0; // the configured oil at the sample's pressure and temperature
    double pressure_pa = 0;   // that pressure (not used by the fit; for observers)
};

struct JointEstimate {
    double k = 1, f_c_nm = 0;       // viscosity against the table; seal friction (joint side)
    double k_se = 0, f_c_se_nm = 0; // standard errors (0 until a sample is used)
    double b_nm_s_rad = 0;          // k c_v mu_table of the last sample (motor side)
    double tau_v_nm = 0;            // measured viscous torque r - f_c sign / (I eta) at the last sample (motor side)
    double residual_rms_nm = 0;     // a-priori residual, weighted RMS (motor side)
    int64_t samples = 0;            // used samples since the start or the last change, count
    int64_t changes = 0;            // changes detected (k's variance reset), count
    bool identified = false, friction_identified = false;
};

struct Estimate {
    std::array<JointEstimate, kJoints> joint{};
    double k = 1, k_se = 0; // pooled over the identified joints
    int joints_identified = 0;
    bool confident = false, steady = false;
};

class ViscousEstimator {
public:
    explicit ViscousEstimator(const Params& p = {}) { reset(p); }
    void reset(const Params& p) noexcept;
    // One sample of joint j (0..5); returns whether it was used.
    bool update(int j, const Sample& s) noexcept;
    // Recomputes the pooled figures after a round of updates.
    void pool() noexcept;
    const Estimate& estimate() const noexcept { return e_; }
    const Params& params() const noexcept { return p_; }

private:
    struct Rls {
        double th[2], P[2][2], sigma2 = 0, wsum = 0;
        double g_up = 0, g_down = 0; // CUSUM of the innovations (a change of the oil)
    };
    static bool cusum(Rls& r, double e_aligned) noexcept;

    Params p_;
    double lambda_ = 1;
    std::array<Rls, kJoints> rls_{};
    Estimate e_;
    static constexpr int kHistory = 1024; // pooled k of the last rounds (steadiness)
    std::array<double, kHistory> k_hist_{};
    int64_t rounds_ = 0, confident_rounds_ = 0;
    int steady_rounds_ = 1; // rounds in one time constant
};

} // namespace dexmon::estimate
