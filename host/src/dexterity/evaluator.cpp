// The per-sample model (MODEL.md §1-6): spatial-vector kinematics and dynamics in world
// coordinates at the world origin (angular; linear), Morison quadrature, bounds, ellipsoid.
#include "dexmon/dexterity/evaluator.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <limits>

namespace dexmon {
namespace {

inline Mat3 skew(const Vec3& v) {
  Mat3 s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}

// Motion cross product v x_m u and force cross product v x_f f (Featherstone).
inline Vec6 crm(const Vec6& v, const Vec6& u) {
  Vec6 r;
  r.head<3>() = v.head<3>().cross(u.head<3>());
  r.tail<3>() = v.head<3>().cross(u.tail<3>()) + v.tail<3>().cross(u.head<3>());
  return r;
}
inline Vec6 crf(const Vec6& v, const Vec6& f) {
  Vec6 r;
  r.head<3>() = v.head<3>().cross(f.head<3>()) + v.tail<3>().cross(f.tail<3>());
  r.tail<3>() = v.head<3>().cross(f.tail<3>());
  return r;
}

// Wrench (moment about the origin; force) of a force F applied at point x.
inline Vec6 wrench(const Vec3& x, const Vec3& F) {
  Vec6 w;
  w.head<3>() = x.cross(F);
  w.tail<3>() = F;
  return w;
}

// Joint loads tau_j = S_j . sum_{i >= j} w_i (the J^T F of every force on bodies j..5).
inline void project_back(const Workspace& ws, const std::array<Vec6, kJoints>& w, Vec6& tau) {
  Vec6 acc = Vec6::Zero();
  for (int j = kJoints - 1; j >= 0; --j) {
    acc += w[j];
    tau[j] = ws.S[j].dot(acc);
  }
}

// Classical acceleration of the body point at x, from spatial velocity v and acceleration a.
inline Vec3 point_acc(const Vec6& v, const Vec6& a, const Vec3& x) {
  const Vec3 w = v.head<3>();
  const Vec3 vx = v.tail<3>() + w.cross(x);
  return a.tail<3>() + a.head<3>().cross(x) + w.cross(vx);
}

}  // namespace

EvalParams make_params(const Config& cfg) {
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

void stage_kinematics(const ArmModel& m, const Vec6& q, Workspace& ws, EvalResult& r) noexcept {
  Mat3 Rp = Mat3::Identity();
  Vec3 pp = Vec3::Zero();
  for (int k = 0; k < kJoints; ++k) {
    const Mat3 Rj = Rp * m.joint_R[k];
    ws.o_m[k] = pp + Rp * m.joint_p_m[k];
    const Vec3& ax = m.axis[k];
    if (ax.x() == 0 && ax.y() == 0) {  // axis +-z (the usual case): turn two columns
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
    const Vec3 c = ws.o_m[k] + ws.R[k] * m.com_m[k];
    SpatialInertia& I = ws.I0[k];
    I.m = mass;
    I.h = mass * c;
    I.I = ws.R[k] * m.inertia_com_kg_m2[k] * ws.R[k].transpose();
    I.I.diagonal().array() += mass * c.squaredNorm();
    I.I.noalias() -= mass * c * c.transpose();
    Rp = ws.R[k];
    pp = ws.o_m[k];
  }
  ws.tool_m = pp + Rp * m.tool_p_m;
  r.tool_pos_m = ws.tool_m;
  for (int j = 0; j < kJoints; ++j) r.J_v.col(j) = ws.z[j].cross(ws.tool_m - ws.o_m[j]);
}

void stage_velocities(const ArmModel&, const Vec6& qd, const Vec6& qdd, Workspace& ws,
                      EvalResult& r) noexcept {
  Vec6 v = Vec6::Zero(), a = Vec6::Zero(), ab = Vec6::Zero();
  for (int k = 0; k < kJoints; ++k) {
    v += ws.S[k] * qd[k];
    const Vec6 sd = crm(v, ws.S[k]) * qd[k];  // S-dot qd
    a += ws.S[k] * qdd[k] + sd;
    ab += sd;
    ws.v[k] = v;
    ws.a[k] = a;
    ws.a_b[k] = ab;
  }
  r.Jdot_qd_m_s2 = point_acc(ws.v[kJoints - 1], ws.a_b[kJoints - 1], ws.tool_m);
}

void stage_crba(const ArmModel&, Workspace& ws, EvalResult& r) noexcept {
  SpatialInertia Ic;
  for (int k = kJoints - 1; k >= 0; --k) {
    Ic += ws.I0[k];
    const Vec6 F = Ic * ws.S[k];
    for (int j = 0; j <= k; ++j) r.M(j, k) = r.M(k, j) = ws.S[j].dot(F);
  }
  // Cholesky M = L L^T, unrolled for 6x6 (M is symmetric positive definite: every body has
  // mass, checked at load).
  Mat6& L = ws.L;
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

void stage_rnea_bias(const ArmModel&, Workspace& ws, EvalResult& r) noexcept {
  std::array<Vec6, kJoints> f;
  for (int k = 0; k < kJoints; ++k)
    f[k] = ws.I0[k] * ws.a_b[k] + crf(ws.v[k], ws.I0[k] * ws.v[k]);
  project_back(ws, f, r.nqd_nm);
}

void stage_gravity_buoyancy(const ArmModel& m, const EvalParams& p, Workspace& ws,
                            EvalResult& r) noexcept {
  std::array<Vec6, kJoints> wg, wo;
  for (int k = 0; k < kJoints; ++k) {
    const Vec3 c = ws.o_m[k] + ws.R[k] * m.com_m[k];
    const Vec3 b = ws.o_m[k] + ws.R[k] * m.cob_m[k];
    wg[k] = wrench(c, Vec3(0, 0, m.mass_kg[k] * p.g_m_s2));               // load of weight
    wo[k] = wrench(b, Vec3(0, 0, -p.rho_w_kg_m3 * m.volume_m3[k] * p.g_m_s2));  // of buoyancy
  }
  project_back(ws, wg, r.g_nm);
  project_back(ws, wo, r.O_nm);
}

// Along body k's segment x(s) = o + s seg (s in [0, 1]) the velocity v(s) = v0 + s dv and the
// acceleration a(s) = a0 + s da are linear in s. Drag |v| v is integrated by the Gauss-Legendre
// rule; the added-mass integrand is linear (its moment quadratic), which any Gauss-Legendre
// rule with >= 2 points integrates exactly, so it is evaluated in that closed form.
// Moments about the origin: integral of x(s) x F(s) = o x (sum F) + seg x (sum s F).
void stage_morison(const ArmModel& m, const EvalParams& p, Workspace& ws, EvalResult& r) noexcept {
  std::array<Vec6, kJoints> wr, wm;
  for (int k = 0; k < kJoints; ++k) {
    const Vec3 seg = ws.R[k] * m.seg_end_m[k];
    const Vec3& o = ws.o_m[k];
    const double l = seg.norm();
    const double kr = p.rho_w_kg_m3 * p.c_r * m.radius_m[k] * l;
    const double km = p.rho_w_kg_m3 * p.c_m * M_PI * m.radius_m[k] * m.radius_m[k] * l;
    const Vec3 w = ws.v[k].head<3>(), al = ws.a[k].head<3>();
    const Vec3 v0 = ws.v[k].tail<3>() + w.cross(o);
    const Vec3 dv = w.cross(seg);
    const Vec3 a0 = ws.a[k].tail<3>() + al.cross(o) + w.cross(v0);
    const Vec3 da = al.cross(seg) + w.cross(dv);
    Vec3 F = Vec3::Zero(), G = Vec3::Zero();
    for (int i = 0; i < m.quad_points; ++i) {
      const double s = m.quad_s[i];
      const Vec3 vx = v0 + s * dv;
      const Vec3 f = (m.quad_w[i] * vx.norm()) * vx;
      F += f;
      G += s * f;
    }
    F *= kr;
    G *= kr;
    wr[k] << o.cross(F) + seg.cross(G), F;
    const Vec3 Fm = km * (a0 + 0.5 * da), Gm = km * (0.5 * a0 + (1.0 / 3.0) * da);
    wm[k] << o.cross(Fm) + seg.cross(Gm), Fm;
  }
  project_back(ws, wr, r.W_R_nm);
  project_back(ws, wm, r.W_M_nm);
  r.W_nm = r.W_R_nm + r.W_M_nm;
}

void stage_oil(const EvalParams& p, const EvalInput& in, EvalResult& r) noexcept {
  const double p_mpa = in.pressure_pa * 1e-6;
  bool extrapolated = false;
  r.nu_cst = p.temp_correction ? oil_nu_cst(p.oil, p_mpa, in.oil_temp_c, p.t_ref_c, &extrapolated)
                               : oil_nu_cst(p.oil, p_mpa, &extrapolated);
  r.nu_extrapolated = extrapolated;
  r.mu_pa_s = oil_mu_pa_s(p.oil, r.nu_cst);
  r.depth_m = p_mpa / p.mpa_per_m;
}

void stage_bounds(const EvalParams& p, const Vec6& qd, EvalResult& r) noexcept {
  for (int j = 0; j < kJoints; ++j) {
    const double I = p.ratio[j], tmax = p.motor_peak_torque_nm[j];
    const double b = p.c_v_m3[j] * r.mu_pa_s;
    const double w0 = p.no_load_factor * I * p.rated_speed_rad_s[j];
    const double wss = tmax / (tmax / w0 + b);
    r.qd_lim_rad_s[j] = std::fmin(p.rated_speed_rad_s[j], wss / I);
    r.qd_ref_rad_s[j] = p.speed_mode == SpeedMode::limit ? std::fmax(std::fabs(qd[j]), r.qd_lim_rad_s[j])
                                                         : std::fabs(qd[j]);
    r.tau_v_nm[j] = b * I * qd[j];
    r.tau_vref_nm[j] = b * I * r.qd_ref_rad_s[j];
    const double loads = std::fabs(r.W_nm[j]) + std::fabs(r.O_nm[j]);
    r.tau_mod_nm[j] = std::fmax(0.0, (tmax - r.tau_vref_nm[j]) * I * p.efficiency[j] - loads);
    r.tau_mod_dry_nm[j] = std::fmax(0.0, tmax * I * p.efficiency[j] - loads);
    r.f_nm[j] = qd[j] > 0 ? p.coulomb_nm[j] : (qd[j] < 0 ? -p.coulomb_nm[j] : 0.0);
  }
}

void stage_ellipsoid(const EvalParams& p, Workspace& ws, EvalResult& r) noexcept {
  // X = M^-1 J_v^T by forward (L) and back (L^T) substitution; K = X^T diag(tau_mod).
  const Mat6& L = ws.L;
  Eigen::Matrix<double, 6, 3>& X = ws.X;
  for (int c = 0; c < 3; ++c) {
    for (int i = 0; i < kJoints; ++i) {
      double v = r.J_v(c, i);
      for (int k = 0; k < i; ++k) v -= L(i, k) * X(k, c);
      X(i, c) = v * ws.L_inv_diag[i];
    }
    for (int i = kJoints - 1; i >= 0; --i) {
      double v = X(i, c);
      for (int k = i + 1; k < kJoints; ++k) v -= L(k, i) * X(k, c);
      X(i, c) = v * ws.L_inv_diag[i];
    }
  }
  const Eigen::Matrix<double, 6, 3> DX = r.tau_mod_nm.asDiagonal() * ws.X;
  const Mat3 S = DX.transpose() * DX;    // K K^T
  Eigen::SelfAdjointEigenSolver<Mat3> es(S);
  r.axis_dirs = es.eigenvectors();
  for (int i = 0; i < 3; ++i) {
    r.axes_m_s2[i] = std::sqrt(std::fmax(0.0, es.eigenvalues()[i]));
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

  // Singular values of J_v from the eigenvalues of J_v J_v^T (closed form: the relative error
  // of sigma_min is ~ eps * cond^2, i.e. 1e-8 at cond = 1e4; beyond that the arm is singular).
  Eigen::SelfAdjointEigenSolver<Mat3> ej;
  ej.computeDirect(r.J_v * r.J_v.transpose(), Eigen::EigenvaluesOnly);
  const Vec3 sv = ej.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  r.manipulability_m3 = sv[0] * sv[1] * sv[2];
  r.condition_number = sv[0] > 0 ? sv[2] / sv[0] : std::numeric_limits<double>::infinity();
}

Evaluator::Evaluator(const ArmModel& model, const Config& cfg)
    : model_(model), params_(make_params(cfg)) {}

Evaluator::Evaluator(const ArmModel& model, const EvalParams& params) : model_(model), params_(params) {}

void Evaluator::evaluate(const EvalInput& in, EvalResult& r) noexcept {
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
}

}  // namespace dexmon
