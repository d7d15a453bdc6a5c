// The per-sample model (doc/MODEL.md §1-6): spatial-vector kinematics and dynamics in world
// coordinates at the world origin (angular; linear), Morison quadrature, bounds, ellipsoid.
#include "dexmon/dexterity/evaluator.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace dexmon {
namespace {

// One cyclic-Jacobi rotation in the plane (p, q) of a symmetric 3x3 (r the third index): zeroes
// A(p, q) and returns (c, s) for the eigenvectors, or false when |A(p, q)| <= tol already.
// t = tan phi = sgn(d) 2 a_pq / (|d| + h) with d = a_qq - a_pp, h = sqrt(d^2 + 4 a_pq^2); then
// c = 1 / sqrt(1 + t^2) = w k, s = t c, t a_pq = sgn(d) 4 a_pq^2 h k^2, with w = |d| + h and
// k = 1 / sqrt(2 h w) (1 + t^2 = 2 h / w): two square roots and one division where the textbook
// form has two and three. Near convergence (|a_pq| < 1e-5 |d|): t = u (1 - u^2), u = a_pq / d,
// exact to 2 u^4 relative, and c = 1 - t^2 / 2 (to t^4 / 8): one division.
inline bool jacobi_rotate(Mat3& A, int p, int q, int r, double tol, double& c, double& sn)
{
    const double apq = A(p, q);
    if (std::fabs(apq) <= tol) return false;
    const double d = A(q, q) - A(p, p);
    double tapq;
    if (std::fabs(apq) < 1e-5 * std::fabs(d)) {
        const double u = apq / d, t = u * (1 - u * u);
        c = 1 - 0.5 * t * t;
        sn = t * c;
        tapq = t * apq;
    } else {
        const double h = std::sqrt(d * d + 4 * apq * apq), w = std::fabs(d) + h;
        const double k = 1 / std::sqrt(2 * h * w), sg = d >= 0 ? 2.0 : -2.0;
        c = w * k;
        sn = sg * apq * k;
        tapq = sg * 2 * apq * apq * h * k * k;
    }
    A(p, p) -= tapq;
    A(q, q) += tapq;
    A(p, q) = A(q, p) = 0;
    const double arp = A(r, p), arq = A(r, q);
    A(r, p) = A(p, r) = c * arp - sn * arq;
    A(r, q) = A(q, r) = sn * arp + c * arq;
    return true;
}

inline bool diagonal_within(const Mat3& A, double tol)
{
    return std::fabs(A(0, 1)) <= tol && std::fabs(A(0, 2)) <= tol && std::fabs(A(1, 2)) <= tol;
}

inline void sort_ascending(Vec3& lambda, Mat3* V)
{
    for (int i = 0; i < 2; ++i) // selection sort
        for (int j = i + 1; j < 3; ++j)
            if (lambda[j] < lambda[i]) {
                std::swap(lambda[i], lambda[j]);
                if (V) V->col(i).swap(V->col(j));
            }
}

// Eigenvalues (ascending) and orthonormal eigenvectors (columns) of a symmetric 3x3 A, and the
// eigenvalues of a second one B, by cyclic Jacobi rotations until every off-diagonal element is
// below eps max|A| (eps max|B|): as accurate as Eigen's iterative SelfAdjointEigenSolver
// (eigenvalues to ~eps |A|, which the often rank-deficient ellipsoid needs: the closed form
// computeDirect loses half the digits of a double eigenvalue, e.g. a zero axis came out as
// 1.6e-3 m/s^2 next to 32 m/s^2) in well under half its instructions. The two are done in one
// loop: their rotations do not depend on each other, so the CPU overlaps the two chains of
// square roots and divisions.
void sym3_eigen2(Mat3 A, Vec3& lambda, Mat3& V, Mat3 B, Vec3& mu)
{
    V.setIdentity();
    const double tol_a = std::numeric_limits<double>::epsilon() * A.cwiseAbs().maxCoeff();
    const double tol_b = std::numeric_limits<double>::epsilon() * B.cwiseAbs().maxCoeff();
    constexpr int kPairs[3][3] = {{0, 1, 2}, {0, 2, 1}, {1, 2, 0}}; // p, q, the third index r
    for (int sweep = 0; sweep < 32; ++sweep) {
        if (diagonal_within(A, tol_a) && diagonal_within(B, tol_b)) break;
        for (const auto& pq : kPairs) {
            const int p = pq[0], q = pq[1], r = pq[2];
            double c, sn, cb, sb;
            if (jacobi_rotate(A, p, q, r, tol_a, c, sn)) {
                const Vec3 vp = V.col(p);
                V.col(p) = c * vp - sn * V.col(q);
                V.col(q) = sn * vp + c * V.col(q);
            }
            jacobi_rotate(B, p, q, r, tol_b, cb, sb);
        }
    }
    lambda = A.diagonal();
    mu = B.diagonal();
    sort_ascending(lambda, &V);
    sort_ascending(mu, nullptr);
}

// std::fmax / std::fmin (a NaN argument loses; glibc's choice on +-0) without the libm call
// that g++ makes for them.
inline double max_num(double a, double b) { return (a >= b || b != b) ? a : b; }
inline double min_num(double a, double b) { return (a <= b || b != b) ? a : b; }

// Motion cross product v x_m u and force cross product v x_f f (Featherstone).
inline Vec6 crm(const Vec6& v, const Vec6& u)
{
    Vec6 r;
    r.head<3>() = v.head<3>().cross(u.head<3>());
    r.tail<3>() = v.head<3>().cross(u.tail<3>()) + v.tail<3>().cross(u.head<3>());
    return r;
}
inline Vec6 crf(const Vec6& v, const Vec6& f)
{
    Vec6 r;
    r.head<3>() = v.head<3>().cross(f.head<3>()) + v.tail<3>().cross(f.tail<3>());
    r.tail<3>() = v.head<3>().cross(f.tail<3>());
    return r;
}

// Joint loads tau_j = S_j . sum_{i >= j} w_i (the J^T F of every force on bodies j..5).
inline void project_back(const Workspace& ws, const std::array<Vec6, kJoints>& w, Vec6& tau)
{
    Vec6 acc = Vec6::Zero();
    for (int j = kJoints - 1; j >= 0; --j) {
        acc += w[j];
        tau[j] = ws.S[j].dot(acc);
    }
}

// The same for vertical forces F_k e_z at points x_k, whose wrenches are (x_y F, -x_x F, 0; 0, 0, F).
inline void project_back_vertical(const Workspace& ws, const std::array<Vec3, kJoints>& x,
                                  const std::array<double, kJoints>& F, Vec6& tau)
{
    double mx = 0, my = 0, fz = 0;
    for (int j = kJoints - 1; j >= 0; --j) {
        mx += x[j].y() * F[j];
        my -= x[j].x() * F[j];
        fz += F[j];
        tau[j] = ws.S[j][0] * mx + ws.S[j][1] * my + ws.S[j][5] * fz;
    }
}

// Classical acceleration of the body point at x, from spatial velocity v and acceleration a.
inline Vec3 point_acc(const Vec6& v, const Vec6& a, const Vec3& x)
{
    const Vec3 w = v.head<3>();
    const Vec3 vx = v.tail<3>() + w.cross(x);
    return a.tail<3>() + a.head<3>().cross(x) + w.cross(vx);
}

} // namespace

EvalParams make_params(const ModelConfig& cfg)
{
    EvalParams p;
    for (int j = 0; j < kJoints; ++j) {
        p.ratio[j] = cfg.actuators.ratio[j];
        p.efficiency[j] = cfg.actuators.efficiency[j];
        p.motor_peak_torque_nm[j] = cfg.actuators.motor_peak_torque_nm[j];
        p.rated_speed_rad_s[j] = cfg.actuators.rated_speed_rad_s[j];
        p.c_v_m3[j] = cfg.actuators.c_v_m3[j];
        p.coulomb_nm[j] = cfg.friction.coulomb_nm[j];
    }
    p.no_load_factor = cfg.actuators.no_load_factor;
    p.rho_w_kg_m3 = cfg.hydrodynamics.rho_w_kg_m3;
    p.g_m_s2 = cfg.hydrodynamics.g_m_s2;
    p.c_r = cfg.hydrodynamics.c_r;
    p.c_m = cfg.hydrodynamics.c_m;
    p.oil = make_oil_table(selected_oil(cfg));
    p.temp_correction = cfg.oil_temperature.correction;
    p.t_ref_c = cfg.oil_temperature.t_ref_c;
    p.mpa_per_m = cfg.depth.mpa_per_m;
    p.speed_mode = cfg.speed_mode;
    return p;
}

void stage_kinematics(const ArmModel& m, const Vec6& q, Workspace& ws, EvalResult& r) noexcept
{
    Mat3 Rp = Mat3::Identity();
    Vec3 pp = Vec3::Zero();
    for (int k = 0; k < kJoints; ++k) {
        const Mat3 Rj = Rp * m.joint_R[k];
        ws.o_m[k] = pp + Rp * m.joint_p_m[k];
        const Vec3& ax = m.axis[k];
        if (ax.x() == 0 && ax.y() == 0) { // axis +-z (the usual case): turn two columns
            const double c = std::cos(q[k]), s = ax.z() > 0 ? std::sin(q[k]) : -std::sin(q[k]);
            ws.R[k].col(0) = c * Rj.col(0) + s * Rj.col(1);
            ws.R[k].col(1) = c * Rj.col(1) - s * Rj.col(0);
            ws.R[k].col(2) = Rj.col(2);
            ws.z[k] = ax.z() * Rj.col(2);
        } else {
            ws.R[k] = Rj * Eigen::AngleAxisd(q[k], ax).toRotationMatrix();
            ws.z[k] = Rj * ax;
        }
        ws.S[k].head<3>() = ws.z[k];
        ws.S[k].tail<3>() = ws.o_m[k].cross(ws.z[k]);
        // Spatial inertia at the world origin.
        const double mass = m.mass_kg[k];
        const Vec3& c = ws.com_m[k] = ws.o_m[k] + ws.R[k] * m.com_m[k];
        SpatialInertia& I = ws.I0[k];
        I.m = mass;
        I.h = mass * c;
        // I = R I_com R^T + m (|c|^2 1 - c c^T), symmetric: the upper triangle, mirrored.
        const Mat3 RI = ws.R[k] * m.inertia_com_kg_m2[k];
        const double cc = c.squaredNorm();
        for (int a = 0; a < 3; ++a)
            for (int b = a; b < 3; ++b)
                I.I(a, b) = I.I(b, a) = RI.row(a).dot(ws.R[k].row(b)) + mass * ((a == b ? cc : 0.0) - c[a] * c[b]);
        Rp = ws.R[k];
        pp = ws.o_m[k];
    }
    ws.tool_m = pp + Rp * m.tool_p_m;
    r.tool_pos_m = ws.tool_m;
    for (int j = 0; j < kJoints; ++j) r.J_v.col(j) = ws.z[j].cross(ws.tool_m - ws.o_m[j]);
}

void stage_velocities(const ArmModel&, const Vec6& qd, const Vec6& qdd, Workspace& ws, EvalResult& r) noexcept
{
    Vec6 v = Vec6::Zero(), a = Vec6::Zero(), ab = Vec6::Zero();
    for (int k = 0; k < kJoints; ++k) {
        v += ws.S[k] * qd[k];
        const Vec6 sd = crm(v, ws.S[k]) * qd[k]; // S-dot qd
        a += ws.S[k] * qdd[k] + sd;
        ab += sd;
        ws.v[k] = v;
        ws.a[k] = a;
        ws.a_b[k] = ab;
    }
    r.Jdot_qd_m_s2 = point_acc(ws.v[kJoints - 1], ws.a_b[kJoints - 1], ws.tool_m);
}

void stage_crba(const ArmModel&, Workspace& ws, EvalResult& r) noexcept
{
    SpatialInertia Ic;
    for (int k = kJoints - 1; k >= 0; --k) {
        Ic += ws.I0[k];
        const Vec6 F = Ic * ws.S[k];
        for (int j = 0; j <= k; ++j) r.M(j, k) = r.M(k, j) = ws.S[j].dot(F);
    }
    // Cholesky M = L L^T, unrolled for 6x6 (M is symmetric positive definite: every body has
    // mass, checked at load). g++ -O3 leaves these nested loops rolled unless told.
    Mat6& L = ws.L;
#pragma GCC unroll 6
    for (int j = 0; j < kJoints; ++j) {
        double d = r.M(j, j);
        for (int k = 0; k < j; ++k) d -= L(j, k) * L(j, k);
        const double ljj = std::sqrt(d);
        L(j, j) = ljj;
        ws.L_inv_diag[j] = 1.0 / ljj;
        for (int i = j + 1; i < kJoints; ++i) {
            double v = r.M(i, j);
            for (int k = 0; k < j; ++k) v -= L(i, k) * L(j, k);
            L(i, j) = v * ws.L_inv_diag[j];
        }
    }
}

void stage_rnea_bias(const ArmModel&, Workspace& ws, EvalResult& r) noexcept
{
    std::array<Vec6, kJoints> f;
    for (int k = 0; k < kJoints; ++k) f[k] = ws.I0[k] * ws.a_b[k] + crf(ws.v[k], ws.I0[k] * ws.v[k]);
    project_back(ws, f, r.nqd_nm);
}

void stage_gravity_buoyancy(const ArmModel& m, const EvalParams& p, Workspace& ws, EvalResult& r) noexcept
{
    std::array<Vec3, kJoints> b;
    std::array<double, kJoints> weight_n, buoyancy_n;
    for (int k = 0; k < kJoints; ++k) {
        b[k] = ws.o_m[k] + ws.R[k] * m.cob_m[k];
        weight_n[k] = m.mass_kg[k] * p.g_m_s2;                      // load of weight (down)
        buoyancy_n[k] = -p.rho_w_kg_m3 * m.volume_m3[k] * p.g_m_s2; // of buoyancy (up)
    }
    project_back_vertical(ws, ws.com_m, weight_n, r.g_nm);
    project_back_vertical(ws, b, buoyancy_n, r.O_nm);
}

// Along body k's segment x(s) = o + s seg (s in [0, 1]) the velocity v(s) = v0 + s dv and the
// acceleration a(s) = a0 + s da are linear in s. Drag |v| v is integrated by the Gauss-Legendre
// rule: with n(s) = |v(s)| (a square root of a quadratic in s), sum w n v = n0 v0 + n1 dv and
// sum w n s v = n1 v0 + n2 dv, where n_p = sum w s^p n(s): three scalar sums per link, taken
// for the six links at once. The added-mass integrand is linear (its moment quadratic), which
// any Gauss-Legendre rule with >= 2 points integrates exactly, so it is evaluated in that
// closed form. Moments about the origin: integral of x(s) x F(s) = o x (sum F) + seg x (sum s F).
void stage_morison(const ArmModel& m, const EvalParams& p, Workspace& ws, EvalResult& r) noexcept
{
    using Links = Eigen::Array<double, kJoints, 1>;
    std::array<Vec6, kJoints> wr, wm;
    std::array<Vec3, kJoints> seg, v0, dv;
    Links kr, vv, vd2, dd; // |v(s)|^2 = vv + s (vd2 + s dd)
    for (int k = 0; k < kJoints; ++k) {
        seg[k] = ws.R[k] * m.seg_end_m[k];
        const Vec3& o = ws.o_m[k];
        const double l = seg[k].norm();
        kr[k] = p.rho_w_kg_m3 * p.c_r * m.radius_m[k] * l;
        const double km = p.rho_w_kg_m3 * p.c_m * M_PI * m.radius_m[k] * m.radius_m[k] * l;
        const Vec3 w = ws.v[k].head<3>(), al = ws.a[k].head<3>();
        v0[k] = ws.v[k].tail<3>() + w.cross(o);
        dv[k] = w.cross(seg[k]);
        vv[k] = v0[k].squaredNorm();
        vd2[k] = 2 * v0[k].dot(dv[k]);
        dd[k] = dv[k].squaredNorm();
        const Vec3 a0 = ws.a[k].tail<3>() + al.cross(o) + w.cross(v0[k]);
        const Vec3 da = al.cross(seg[k]) + w.cross(dv[k]);
        const Vec3 Fm = km * (a0 + 0.5 * da), Gm = km * (0.5 * a0 + (1.0 / 3.0) * da);
        wm[k] << o.cross(Fm) + seg[k].cross(Gm), Fm;
    }
    Links n0 = Links::Zero(), n1 = Links::Zero(), n2 = Links::Zero();
    for (int i = 0; i < m.quad_points; ++i) {
        const double s = m.quad_s[i];
        const Links wn = m.quad_w[i] * (vv + s * (vd2 + s * dd)).max(0.0).sqrt();
        n0 += wn;
        n1 += s * wn;
        n2 += (s * s) * wn;
    }
    for (int k = 0; k < kJoints; ++k) {
        const Vec3 F = kr[k] * (n0[k] * v0[k] + n1[k] * dv[k]);
        const Vec3 G = kr[k] * (n1[k] * v0[k] + n2[k] * dv[k]);
        wr[k] << ws.o_m[k].cross(F) + seg[k].cross(G), F;
    }
    project_back(ws, wr, r.W_R_nm);
    project_back(ws, wm, r.W_M_nm);
    r.W_nm = r.W_R_nm + r.W_M_nm;
}

void stage_oil(const EvalParams& p, const EvalInput& in, EvalResult& r) noexcept
{
    const double p_mpa = in.pressure_pa * 1e-6;
    bool extrapolated = false;
    r.nu_cst = p.temp_correction ? oil_nu_cst(p.oil, p_mpa, in.oil_temp_c, p.t_ref_c, &extrapolated)
                                 : oil_nu_cst(p.oil, p_mpa, &extrapolated);
    r.nu_extrapolated = extrapolated;
    r.mu_table_pa_s = oil_mu_pa_s(p.oil, r.nu_cst);
    r.nu_cst *= in.viscosity_factor;
    r.mu_pa_s = r.mu_table_pa_s * in.viscosity_factor;
    r.depth_m = p_mpa / p.mpa_per_m;
}

void stage_bounds(const EvalParams& p, const Vec6& qd, EvalResult& r) noexcept
{
    for (int j = 0; j < kJoints; ++j) {
        const double I = p.ratio[j], tmax = p.motor_peak_torque_nm[j];
        const double b = p.c_v_m3[j] * r.mu_pa_s;
        const double w0 = p.no_load_factor * I * p.rated_speed_rad_s[j];
        const double wss = tmax / (tmax / w0 + b);
        r.qd_lim_rad_s[j] = min_num(p.rated_speed_rad_s[j], wss / I);
        r.qd_ref_rad_s[j] =
            p.speed_mode == SpeedMode::limit ? max_num(std::fabs(qd[j]), r.qd_lim_rad_s[j]) : std::fabs(qd[j]);
        r.tau_v_nm[j] = b * I * qd[j];
        r.tau_vref_nm[j] = b * I * r.qd_ref_rad_s[j];
        const double loads = std::fabs(r.W_nm[j]) + std::fabs(r.O_nm[j]);
        r.tau_mod_nm[j] = max_num(0.0, (tmax - r.tau_vref_nm[j]) * I * p.efficiency[j] - loads);
        r.tau_mod_dry_nm[j] = max_num(0.0, tmax * I * p.efficiency[j] - loads);
        r.f_nm[j] = qd[j] > 0 ? p.coulomb_nm[j] : (qd[j] < 0 ? -p.coulomb_nm[j] : 0.0);
    }
}

void stage_ellipsoid(const EvalParams& p, Workspace& ws, EvalResult& r) noexcept
{
    // X = M^-1 J_v^T by forward (L) and back (L^T) substitution, a row (all three columns) at a
    // time, unrolled; K = X^T diag(tau_mod).
    const Mat6& L = ws.L;
    Mat63r& X = ws.X;
#pragma GCC unroll 6
    for (int i = 0; i < kJoints; ++i) {
        Eigen::RowVector3d v = r.J_v.col(i).transpose();
        for (int k = 0; k < i; ++k) v -= L(i, k) * X.row(k);
        X.row(i) = v * ws.L_inv_diag[i];
    }
#pragma GCC unroll 6
    for (int i = kJoints - 1; i >= 0; --i) {
        Eigen::RowVector3d v = X.row(i);
        for (int k = i + 1; k < kJoints; ++k) v -= L(k, i) * X.row(k);
        X.row(i) = v * ws.L_inv_diag[i];
    }
    const Eigen::Matrix<double, 6, 3> DX = r.tau_mod_nm.asDiagonal() * ws.X;
    const Mat3 S = DX.transpose() * DX; // K K^T
    // Singular values of J_v from the eigenvalues of J_v J_v^T (relative error of sigma_min
    // ~ eps cond^2, i.e. 1e-8 at cond = 1e4; beyond that the arm is singular).
    Vec3 lambda, mu;
    sym3_eigen2(S, lambda, r.axis_dirs, r.J_v * r.J_v.transpose(), mu);
    for (int i = 0; i < 3; ++i) {
        r.axes_m_s2[i] = std::sqrt(max_num(0.0, lambda[i]));
        Eigen::Index big;
        r.axis_dirs.col(i).cwiseAbs().maxCoeff(&big);
        if (r.axis_dirs(big, i) < 0) r.axis_dirs.col(i) = -r.axis_dirs.col(i);
    }
    r.centre_m_s2 = r.Jdot_qd_m_s2 - ws.X.transpose() * (r.nqd_nm + r.f_nm + r.g_nm);
    const Mat36 EJ = r.axis_dirs.transpose() * r.J_v;
    r.v_max_m_s = EJ.cwiseAbs() * r.qd_lim_rad_s;
    const double dt = p.dt_s;
    for (int i = 0; i < 3; ++i) {
        const double a = r.axes_m_s2[i], v = r.v_max_m_s[i];
        r.dis_m[i] = (a * dt > v) ? v * v / (2 * a) + (dt - v / a) * v : a * dt * dt / 2;
    }
    r.i_mean_m = r.dis_m.sum() / 3;

    const Vec3 sv = mu.cwiseMax(0.0).cwiseSqrt();
    r.manipulability_m3 = sv[0] * sv[1] * sv[2];
    r.condition_number = sv[0] > 0 ? sv[2] / sv[0] : std::numeric_limits<double>::infinity();
}

namespace {

constexpr double kBeyondAnyArm = 1e12; // N m, m/s^2, kg m^2, cSt, ...: no manipulator gets near

double abs_sum(double v) noexcept { return std::fabs(v); }
template <class D> double abs_sum(const Eigen::MatrixBase<D>& m) noexcept { return m.cwiseAbs().sum(); }
double min_of(double v) noexcept { return v; }
template <class D> double min_of(const Eigen::MatrixBase<D>& m) noexcept { return m.minCoeff(); }

// Every element of v within its bound (NaN fails every comparison).
bool within(double v, const QuantityBound& b) noexcept
{
    if (b.inf_allowed) return v >= b.min;
    return std::fabs(v) <= kBeyondAnyArm && v >= b.min;
}
template <class D> bool within(const Eigen::MatrixBase<D>& m, const QuantityBound& b) noexcept
{
    for (Eigen::Index i = 0; i < m.rows(); ++i)
        for (Eigen::Index j = 0; j < m.cols(); ++j)
            if (!within(double(m(i, j)), b)) return false;
    return true;
}

// The common case in one sum per quantity: every finite magnitude together within
// kBeyondAnyArm (so each is finite and within it; NaN and inf fail the comparison), no
// non-negative quantity below 0, M's diagonal positive, the condition number >= 1. False
// sends unsound_quantity to the element-by-element search, which decides.
bool sound_fast(const EvalResult& r) noexcept
{
    double sum = 0, low = 0;
    bool ok = r.M.diagonal().minCoeff() > 0;
    for_each_quantity(r, [&](const char*, const auto& v, const QuantityBound& b) {
        if (b.inf_allowed) {
            ok &= within(v, b);
            return;
        }
        sum += abs_sum(v);
        if (b.min == 0) low = std::min(low, min_of(v));
    });
    return ok && sum <= kBeyondAnyArm && low >= 0;
}

} // namespace

const char* unsound_quantity(const EvalResult& r) noexcept
{
    if (sound_fast(r)) return nullptr;
    const char* bad = nullptr;
    for_each_quantity(r, [&](const char* name, const auto& v, const QuantityBound& b) {
        if (!bad && !b.inf_allowed && !within(v, b)) bad = name;
    });
    if (bad) return bad;
    for (int j = 0; j < kJoints; ++j)
        if (!(r.M(j, j) > 0)) return "M";
    if (!(r.condition_number >= 1)) return "condition_number"; // +inf passes: an exact singularity
    return nullptr;
}

Evaluator::Evaluator(const ArmModel& model, const ModelConfig& cfg) : model_(model), params_(make_params(cfg)) {}

Evaluator::Evaluator(const ArmModel& model, const EvalParams& params) : model_(model), params_(params) {}

void Evaluator::evaluate(const EvalInput& in, EvalResult& r) noexcept
{
    stage_kinematics(model_, in.q_rad, ws_, r);
    stage_velocities(model_, in.qd_rad_s, in.qdd_rad_s2, ws_, r);
    stage_crba(model_, ws_, r);
    stage_rnea_bias(model_, ws_, r);
    stage_gravity_buoyancy(model_, params_, ws_, r);
    stage_morison(model_, params_, ws_, r);
    stage_oil(params_, in, r);
    stage_bounds(params_, in.qd_rad_s, r);
    stage_ellipsoid(params_, ws_, r);
    r.out_of_limits = 0;
    constexpr double kTol = 1e-9;
    for (int j = 0; j < kJoints; ++j)
        if (!(in.q_rad[j] >= model_.q_min_rad[j] - kTol && in.q_rad[j] <= model_.q_max_rad[j] + kTol))
            r.out_of_limits |= static_cast<std::uint8_t>(1u << j);
    r.numeric_fault = unsound_quantity(r) != nullptr;
}

void Evaluator::evaluate_viscosity(const EvalInput& in, EvalResult& r) noexcept
{
    stage_oil(params_, in, r);
    stage_bounds(params_, in.qd_rad_s, r);
    stage_ellipsoid(params_, ws_, r);
    r.numeric_fault = unsound_quantity(r) != nullptr;
}

} // namespace dexmon
