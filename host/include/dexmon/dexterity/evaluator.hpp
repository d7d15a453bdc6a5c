// Dynamic dexterity of the deep-sea arm (doc/MODEL.md, paper Eq. 2-19) at one state: kinematics,
// dynamics, buoyancy, Morison loads, oil viscosity, torque bounds, ellipsoid, Dis, I_mean.
//
// Example: default model, q = (0, 30, -30, 0, 45, 0) deg at rest, hydraulic_22 at 110 MPa
// -> i_mean_m = 0.1217. Evaluator::evaluate allocates nothing; the free functions below are
// its stages, in order, each over (model, params, workspace) so they can be timed apart.
#pragma once

#include <Eigen/Geometry>
#include <Eigen/Core>
#include <cstdint>
#include <limits>

#include "dexmon/model/model_config.hpp"
#include "dexmon/model/arm_model.hpp"
#include "dexmon/oil/oil.hpp"

namespace dexmon {

struct EvalInput {
    Vec6 q_rad = Vec6::Zero();
    Vec6 qd_rad_s = Vec6::Zero();
    Vec6 qdd_rad_s2 = Vec6::Zero();
    double pressure_pa = 0;        // ambient (gauge) pressure of the compensating oil
    double oil_temp_c = 2;         // used only when the temperature correction is on
    double viscosity_factor = 1.0; // the oil's viscosity against the table's (measured: estimate/viscous.hpp)
};

struct EvalResult {
    Vec3 tool_pos_m;
    Mat6 M;                         // joint-space inertia (CRBA)
    Mat36 J_v;                      // linear Jacobian of the tool point, base axes
    Vec3 Jdot_qd_m_s2;              // J_v-dot * qd
    Vec6 nqd_nm;                    // N(q, qd) qd (Coriolis, centrifugal)
    Vec6 g_nm;                      // gravity load
    Vec6 O_nm;                      // buoyancy load
    Vec6 W_R_nm, W_M_nm, W_nm;      // Morison drag, added mass, their sum
    Vec6 f_nm;                      // seal friction
    double nu_cst = 0, mu_pa_s = 0; // the viscosity used: viscosity_factor x the table's
    double mu_table_pa_s = 0;       // the table's mu(p, T)
    bool nu_extrapolated = false;   // pressure outside the oil table's range
    Vec6 tau_v_nm;                  // online viscous torque at the motor shaft, b I qd (signed)
    Vec6 tau_vref_nm;               // the same at qd_ref (motor shaft)
    Vec6 qd_lim_rad_s;              // viscosity-limited joint velocity boundary
    Vec6 qd_ref_rad_s;
    Vec6 tau_mod_nm;              // modified joint torque bound (Eq. 13), joint side
    Vec6 tau_mod_dry_nm;          // the same with no oil (mu = 0), for TORQUE_BOUND_EXHAUSTED
    Vec3 axes_m_s2;               // a_max,i = sqrt(lambda_i), ascending
    Mat3 axis_dirs;               // columns e_i (sign: largest-magnitude component positive)
    Vec3 centre_m_s2;             // a_0
    Vec3 v_max_m_s;               // Eq. 17, sign-robust
    Vec3 dis_m;                   // Eq. 18, delta t = 1 s
    double i_mean_m = 0;          // Eq. 19
    double manipulability_m3 = 0; // sqrt(det(J_v J_v^T))
    double condition_number = 0;  // sigma_max / sigma_min of J_v (inf when singular)
    double depth_m = 0;
    std::uint8_t out_of_limits = 0; // bit j set: joint j+1 outside its URDF limits (not clamped)
    bool numeric_fault = false;     // a quantity is not finite or not physical (unsound_quantity)
};

// What a quantity of a result may physically be: at least min (-inf: any finite value), and
// +inf only where inf_allowed (the condition number of an exact singularity).
struct QuantityBound {
    double min;
    bool inf_allowed;
};
constexpr QuantityBound kAnyFinite{-std::numeric_limits<double>::infinity(), false}, kNonNegative{0, false};

// Every quantity of a result, in `dexmon eval --json` order: f(name, value, bound), value a
// double or an Eigen expression (axis_dirs as rows e_i, as --json prints it). The soundness
// check, the JSON and every other reader of all quantities go through this one list.
template <class R, class F> void for_each_quantity(R& r, F&& f)
{
    f("tool_pos_m", r.tool_pos_m, kAnyFinite);
    f("M", r.M, kAnyFinite);
    f("J_v", r.J_v, kAnyFinite);
    f("Jdot_qd_m_s2", r.Jdot_qd_m_s2, kAnyFinite);
    f("nqd_nm", r.nqd_nm, kAnyFinite);
    f("g_nm", r.g_nm, kAnyFinite);
    f("O_nm", r.O_nm, kAnyFinite);
    f("W_R_nm", r.W_R_nm, kAnyFinite);
    f("W_M_nm", r.W_M_nm, kAnyFinite);
    f("W_nm", r.W_nm, kAnyFinite);
    f("f_nm", r.f_nm, kAnyFinite);
    f("nu_cst", r.nu_cst, kNonNegative);
    f("mu_pa_s", r.mu_pa_s, kNonNegative);
    f("mu_table_pa_s", r.mu_table_pa_s, kNonNegative);
    f("tau_v_nm", r.tau_v_nm, kAnyFinite);
    f("tau_vref_nm", r.tau_vref_nm, kNonNegative);
    f("qd_lim_rad_s", r.qd_lim_rad_s, kNonNegative);
    f("qd_ref_rad_s", r.qd_ref_rad_s, kNonNegative);
    f("tau_mod_nm", r.tau_mod_nm, kNonNegative);
    f("tau_mod_dry_nm", r.tau_mod_dry_nm, kNonNegative);
    f("axes_m_s2", r.axes_m_s2, kNonNegative);
    f("axis_dirs", r.axis_dirs.transpose(), kAnyFinite);
    f("centre_m_s2", r.centre_m_s2, kAnyFinite);
    f("v_max_m_s", r.v_max_m_s, kNonNegative);
    f("dis_m", r.dis_m, kNonNegative);
    f("i_mean_m", r.i_mean_m, kNonNegative);
    f("manipulability_m3", r.manipulability_m3, kNonNegative);
    f("depth_m", r.depth_m, kAnyFinite);
    f("condition_number", r.condition_number, QuantityBound{1, true});
}

// The first quantity of r, by its `dexmon eval --json` name, that is not finite or not
// physical: NaN, +-inf or a magnitude above 1e12 (in the unit of its name: no arm's torque,
// acceleration or length comes near) anywhere (the condition number excepted: +inf at an
// exact singularity), a magnitude below 0 (nu, mu, tau_Vref, qd_lim, qd_ref, tau_mod, axes,
// v_max, Dis, I_mean, manipulability), a diagonal element of M not above 0 or a condition
// number below 1. nullptr when r is sound. Evaluator::evaluate sets r.numeric_fault from it (a few
// hundred comparisons, no allocation); the daemon then marks the set INVALID_NUMERIC.
// Example: q_rad[0] = NaN -> "tool_pos_m"; qdd_rad_s2[1] = 1e300 -> "W_M_nm" (finite, 1e298 N m).
const char* unsound_quantity(const EvalResult& r) noexcept;

// Everything evaluate() needs besides the model, in fixed-size form (built once from Config).
struct EvalParams {
    Vec6 ratio, efficiency, motor_peak_torque_nm, rated_speed_rad_s, c_v_m3, coulomb_nm;
    double no_load_factor = 1.15;
    double rho_w_kg_m3 = 1025, g_m_s2 = 9.81, c_r = 1.1, c_m = 1.0;
    OilTable oil;
    bool temp_correction = false;
    double t_ref_c = 2;
    double mpa_per_m = 0.01;
    SpeedMode speed_mode = SpeedMode::limit;
    double dt_s = 1.0; // Eq. 18 delta t
};

EvalParams make_params(const ModelConfig& cfg); // cfg must be valid (validate()); uses cfg.oil

// The joints' load of doc/MODEL.md §9, M q̈ + N q̇ + W + g + O (joint side, N m), of a result.
inline Vec6 joint_load_nm(const EvalResult& r, const Vec6& qdd_rad_s2)
{
    return r.M * qdd_rad_s2 + r.nqd_nm + r.W_nm + r.g_nm + r.O_nm;
}

// Rigid-body spatial inertia about the world origin: mass, first moment h = m c, rotational
// inertia I about the origin; operator* maps a spatial velocity (angular; linear) to momentum.
struct SpatialInertia {
    double m = 0;
    Vec3 h = Vec3::Zero();
    Mat3 I = Mat3::Zero();
    Vec6 operator*(const Vec6& v) const
    {
        Vec6 r;
        r.head<3>() = I * v.head<3>() + h.cross(v.tail<3>());
        r.tail<3>() = m * v.tail<3>() - h.cross(v.head<3>());
        return r;
    }
    SpatialInertia& operator+=(const SpatialInertia& o)
    {
        m += o.m;
        h += o.h;
        I += o.I;
        return *this;
    }
};

using Mat63r = Eigen::Matrix<double, 6, 3, Eigen::RowMajor>; // row-major: solved a row at a time

// Per-evaluation scratch, preallocated (all fixed size). World = root link frame.
struct Workspace {
    std::array<Mat3, kJoints> R;     // body frames in world
    std::array<Vec3, kJoints> o_m;   // body origins (= joint points)
    std::array<Vec3, kJoints> z;     // joint axes in world
    std::array<Vec3, kJoints> com_m; // body centres of mass in world
    Vec3 tool_m;
    std::array<Vec6, kJoints> S;            // joint motion subspaces (angular; linear) at the world origin
    std::array<SpatialInertia, kJoints> I0; // body spatial inertias at the world origin
    std::array<Vec6, kJoints> v;            // body spatial velocities (angular; linear at origin)
    std::array<Vec6, kJoints> a;            // spatial accelerations with qdd
    std::array<Vec6, kJoints> a_b;          // spatial accelerations with qdd = 0 (bias)
    Mat6 L;                                 // Cholesky factor of M (lower), M = L L^T
    Vec6 L_inv_diag;                        // 1 / L(i, i)
    Mat63r X;                               // M^-1 J_v^T
};

// Stages (each reads what the earlier ones wrote into ws / r).
void stage_kinematics(const ArmModel& m, const Vec6& q_rad, Workspace& ws, EvalResult& r) noexcept;
void stage_velocities(const ArmModel& m, const Vec6& qd, const Vec6& qdd, Workspace& ws,
                      EvalResult& r) noexcept;                                  // spatial v, a; J_v-dot qd
void stage_crba(const ArmModel& m, Workspace& ws, EvalResult& r) noexcept;      // M, its Cholesky factor
void stage_rnea_bias(const ArmModel& m, Workspace& ws, EvalResult& r) noexcept; // N qd
void stage_gravity_buoyancy(const ArmModel& m, const EvalParams& p, Workspace& ws,
                            EvalResult& r) noexcept; // g, O
void stage_morison(const ArmModel& m, const EvalParams& p, Workspace& ws,
                   EvalResult& r) noexcept;                                       // W_R, W_M, W
void stage_oil(const EvalParams& p, const EvalInput& in, EvalResult& r) noexcept; // nu, mu, depth
void stage_bounds(const EvalParams& p, const Vec6& qd, EvalResult& r) noexcept;   // f, tau_v.., tau_mod
void stage_ellipsoid(const EvalParams& p, Workspace& ws, EvalResult& r) noexcept; // axes..I_mean, manipulability

class Evaluator {
public:
    Evaluator(const ArmModel& model, const ModelConfig& cfg);
    Evaluator(const ArmModel& model, const EvalParams& params);
    // No heap allocation; sets out.numeric_fault (unsound_quantity) on every call.
    void evaluate(const EvalInput& in, EvalResult& out) noexcept;
    // After evaluate(in0, out) with in differing from in0 at most in viscosity_factor,
    // pressure_pa or oil_temp_c: the oil, the bounds and the ellipsoid again for in (the stages
    // that depend on the viscosity), and out.numeric_fault again (the forecast's scan over p).
    void evaluate_viscosity(const EvalInput& in, EvalResult& out) noexcept;
    const ArmModel& model() const { return model_; }
    const EvalParams& params() const { return params_; }

private:
    ArmModel model_;
    EvalParams params_;
    Workspace ws_;
};

} // namespace dexmon
