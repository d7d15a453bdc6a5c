// Dynamics against independent sources: M from link kinetic energies (velocities by finite
// differences of a Table-1 DH chain with doc/MODEL.md §2 inertias), N qd from the Lagrangian
// identity, g and O from potential energies, O from a negative-mass copy, payload as a point
// mass, W_R and W_M from dense quadrature of Morison forces along the links.
#include "test_model_common.hpp"

using namespace dexmon;
using namespace dexmon_test;

namespace {

constexpr double kRhoW = 1025, kG = 9.81, kCR = 1.1, kCM = 1.0; // doc/MODEL.md §3

struct Fixture {
    Config cfg = load_config(default_yaml());
    ArmModel model = load_arm_model(cfg.urdf_path, cfg);
    EvalParams params = make_params(cfg);
};
Fixture& fx()
{
    static Fixture f;
    return f;
}

// The evaluator's stages up to Morison at one state.
EvalResult run(const ArmModel& m, const Vec6& q, const Vec6& qd, const Vec6& qdd)
{
    Workspace ws;
    EvalResult r;
    stage_kinematics(m, q, ws, r);
    stage_velocities(m, qd, qdd, ws, r);
    stage_crba(m, ws, r);
    stage_rnea_bias(m, ws, r);
    stage_gravity_buoyancy(m, fx().params, ws, r);
    stage_morison(m, fx().params, ws, r);
    return r;
}
Mat6 M_of(const Vec6& q) { return run(fx().model, q, Vec6::Zero(), Vec6::Zero()).M; }

Vec3 vee_skew(const Mat3& A) { return Vec3(A(2, 1) - A(1, 2), A(0, 2) - A(2, 0), A(1, 0) - A(0, 1)) / 2; }

// Kinetic energy summed over links, from finite-difference link velocities of the DH chain.
double kinetic_energy(const Vec6& q, const Vec6& qd)
{
    const double h = 1e-5;
    const DhFrames fp = dh_fk(q + h * qd), fm = dh_fk(q - h * qd);
    double T = 0;
    for (int k = 0; k < 6; ++k) {
        const Vec3 c_loc = segment_end(k) / 2;
        const Vec3 vc = ((fp.o[k] + fp.R[k] * c_loc) - (fm.o[k] + fm.R[k] * c_loc)) / (2 * h);
        const Vec3 w = vee_skew(fp.R[k] * fm.R[k].transpose()) / (2 * h);
        const Mat3 R = dh_fk(q).R[k];
        T += 0.5 * kMass[k] * vc.squaredNorm() + 0.5 * w.dot(R * cylinder_inertia(k) * R.transpose() * w);
    }
    return T;
}

double potential(const Vec6& q, bool buoyancy)
{
    const DhFrames f = dh_fk(q);
    double V = 0;
    for (int k = 0; k < 6; ++k) {
        const double z = (f.o[k] + f.R[k] * segment_end(k) / 2).z();
        V += (buoyancy ? -kRhoW * kVolume[k] : kMass[k]) * kG * z;
    }
    return V;
}

struct Row {
    Vec6 q, qd, qdd;
};
std::vector<Row> g_rows;
Row& row(void** state) { return *static_cast<Row*>(*state); }

void test_model_dynamics_M_vs_kinetic_energy(void** state)
{
    const Vec6 q = row(state).q;
    const Mat6 M = M_of(q);
    for (int i = 0; i < 6; ++i)
        for (int j = 0; j <= i; ++j) {
            const Vec6 ei = Vec6::Unit(i), ej = Vec6::Unit(j);
            const double want = i == j ? 2 * kinetic_energy(q, ei)
                                       : kinetic_energy(q, ei + ej) - kinetic_energy(q, ei) - kinetic_energy(q, ej);
            ASSERT_NEAR_MSG(M(i, j), want, 1e-7, "M(%d,%d)", i, j);
        }
    // and the energy identity at the row's velocity
    const Row& r = row(state);
    ASSERT_NEAR_MSG(0.5 * r.qd.dot(M * r.qd), kinetic_energy(q, r.qd), 1e-7, "1/2 qd' M qd");
    assert_true((M - M.transpose()).cwiseAbs().maxCoeff() == 0);
    assert_true(M.llt().info() == Eigen::Success);
}

// N(q,qd) qd = Mdot qd - dT/dq (Lagrange with qdd = 0, gravity apart).
void test_model_dynamics_nqd_vs_lagrangian(void** state)
{
    const Row& rw = row(state);
    const EvalResult r = run(fx().model, rw.q, rw.qd, Vec6::Zero());
    const double h = 1e-6;
    const Mat6 Mdot = (M_of(rw.q + h * rw.qd) - M_of(rw.q - h * rw.qd)) / (2 * h);
    Vec6 dT;
    for (int j = 0; j < 6; ++j) {
        const Vec6 dq = h * Vec6::Unit(j);
        dT[j] = 0.5 * rw.qd.dot((M_of(rw.q + dq) - M_of(rw.q - dq)) / (2 * h) * rw.qd);
    }
    const Vec6 want = Mdot * rw.qd - dT;
    for (int j = 0; j < 6; ++j) ASSERT_NEAR_MSG(r.nqd_nm[j], want[j], 1e-6, "N qd joint %d", j + 1);
    // zero velocity: no Coriolis
    const EvalResult r0 = run(fx().model, rw.q, Vec6::Zero(), rw.qdd);
    assert_true(r0.nqd_nm.cwiseAbs().maxCoeff() < 1e-12);
}

void test_model_dynamics_g_and_O_vs_potential(void** state)
{
    const Vec6 q = row(state).q;
    const EvalResult r = run(fx().model, q, Vec6::Zero(), Vec6::Zero());
    const double h = 1e-6;
    for (int j = 0; j < 6; ++j) {
        const Vec6 dq = h * Vec6::Unit(j);
        const double g = (potential(q + dq, false) - potential(q - dq, false)) / (2 * h);
        const double O = (potential(q + dq, true) - potential(q - dq, true)) / (2 * h);
        ASSERT_NEAR_MSG(r.g_nm[j], g, 1e-6, "g joint %d", j + 1);
        ASSERT_NEAR_MSG(r.O_nm[j], O, 1e-6, "O joint %d", j + 1);
    }
}

// O is the gravity load of a copy of the arm whose link masses are -rho_w V_i at the COB.
void test_model_dynamics_O_is_negative_mass_gravity(void** state)
{
    const Vec6 q = row(state).q;
    ArmModel neg = fx().model;
    for (int k = 0; k < 6; ++k) {
        neg.mass_kg[k] = -kRhoW * fx().model.volume_m3[k];
        neg.com_m[k] = fx().model.cob_m[k];
    }
    const EvalResult r = run(fx().model, q, Vec6::Zero(), Vec6::Zero());
    const EvalResult rn = run(neg, q, Vec6::Zero(), Vec6::Zero());
    for (int j = 0; j < 6; ++j) ASSERT_NEAR_MSG(r.O_nm[j], rn.g_nm[j], 1e-12, "O joint %d", j + 1);
}

// A payload is a point mass (and volume) at the tool: dM = m J^T J, dg = J^T (0,0,m g).
void test_model_dynamics_payload_point_mass(void** state)
{
    const Vec6 q = row(state).q;
    Config cfg = fx().cfg;
    cfg.payload.mass_kg = 35; // the paper's maximum load
    cfg.payload.volume_m3 = 0.004;
    const ArmModel mp = load_arm_model(cfg.urdf_path, cfg);
    const EvalResult r0 = run(fx().model, q, Vec6::Zero(), Vec6::Zero());
    const EvalResult r1 = run(mp, q, Vec6::Zero(), Vec6::Zero());
    const Mat6 dM = 35 * r0.J_v.transpose() * r0.J_v;
    const Vec6 dg = r0.J_v.transpose() * Vec3(0, 0, 35 * kG);
    const Vec6 dO = r0.J_v.transpose() * Vec3(0, 0, -kRhoW * 0.004 * kG);
    assert_true(max_abs_diff(r1.M - r0.M, dM) < 1e-10);
    assert_true(max_abs_diff(r1.g_nm - r0.g_nm, dg) < 1e-10);
    assert_true(max_abs_diff(r1.O_nm - r0.O_nm, dO) < 1e-10);
}

// Morison loads by a dense midpoint rule over each DH link segment: joint j's load is the
// integral of (dx/dq_j) . F(s) ds, with dx/dq_j, v and a by finite differences of the DH chain.
void morison_reference(const Row& rw, Vec6& WR, Vec6& WM, double& drag_power)
{
    const int N = 400;
    const double h = 1e-5, ht = 1e-4;
    WR.setZero();
    WM.setZero();
    drag_power = 0;
    auto qt = [&](double t) { return Vec6(rw.q + t * rw.qd + 0.5 * t * t * rw.qdd); };
    for (int k = 0; k < 6; ++k) {
        const double l = segment_end(k).norm();
        for (int i = 0; i < N; ++i) {
            const Vec3 loc = (i + 0.5) / N * segment_end(k);
            const double ds = l / N;
            const Vec3 v = (dh_point(qt(h), k, loc) - dh_point(qt(-h), k, loc)) / (2 * h);
            const Vec3 a =
                (dh_point(qt(ht), k, loc) - 2 * dh_point(qt(0), k, loc) + dh_point(qt(-ht), k, loc)) / (ht * ht);
            const Vec3 Fr = kRhoW * kCR * kRadius[k] * v.norm() * v * ds;
            const Vec3 Fm = kRhoW * kCM * M_PI * kRadius[k] * kRadius[k] * a * ds;
            drag_power += kRhoW * kCR * kRadius[k] * std::pow(v.norm(), 3) * ds;
            for (int j = 0; j <= k; ++j) {
                const Vec6 dq = h * Vec6::Unit(j);
                const Vec3 dx = (dh_point(rw.q + dq, k, loc) - dh_point(rw.q - dq, k, loc)) / (2 * h);
                WR[j] += dx.dot(Fr);
                WM[j] += dx.dot(Fm);
            }
        }
    }
}

void test_model_dynamics_morison_vs_dense_quadrature(void** state)
{
    const Row& rw = row(state);
    const EvalResult r = run(fx().model, rw.q, rw.qd, rw.qdd);
    Vec6 WR, WM;
    double P = 0;
    morison_reference(rw, WR, WM, P);
    const double sR = std::fmax(1e-3, WR.cwiseAbs().maxCoeff()), sM = std::fmax(1e-3, WM.cwiseAbs().maxCoeff());
    for (int j = 0; j < 6; ++j) {
        ASSERT_NEAR_MSG(r.W_R_nm[j], WR[j], 2e-5 * sR, "W_R joint %d", j + 1);
        ASSERT_NEAR_MSG(r.W_M_nm[j], WM[j], 2e-5 * sM, "W_M joint %d", j + 1);
        ASSERT_NEAR_MSG(r.W_nm[j], r.W_R_nm[j] + r.W_M_nm[j], 1e-15, "W joint %d", j + 1);
    }
    // Power: qd . W_R = sum over links of the integral of rho C_R r |v|^3 ds.
    ASSERT_NEAR_MSG(rw.qd.dot(r.W_R_nm), P, 2e-5 * std::fmax(P, 1e-3), "drag power");
    assert_true(P > 0 || rw.qd.isZero());
}

// doc/MODEL.md §3: 8 Gauss-Legendre points a link are converged to 1e-6 relative (vs 16).
void test_model_dynamics_morison_quadrature_converged(void** state)
{
    const Row& rw = row(state);
    Config cfg = fx().cfg;
    cfg.hydrodynamics.quadrature_points = 16;
    const ArmModel m16 = load_arm_model(cfg.urdf_path, cfg);
    const EvalResult r8 = run(fx().model, rw.q, rw.qd, rw.qdd);
    const EvalResult r16 = run(m16, rw.q, rw.qd, rw.qdd);
    const double s = r16.W_R_nm.cwiseAbs().maxCoeff();
    for (int j = 0; j < 6; ++j) ASSERT_NEAR_MSG(r8.W_R_nm[j], r16.W_R_nm[j], 1e-6 * s, "W_R joint %d", j + 1);
    assert_true(max_abs_diff(r8.W_M_nm, r16.W_M_nm) < 1e-12 * std::fmax(1.0, r16.W_M_nm.cwiseAbs().maxCoeff()));
}

} // namespace

int main()
{
    Vec6 qtyp;
    qtyp << 0, rad(30), rad(-30), 0, rad(45), 0;
    Vec6 qd, qdd;
    qd << 0.3, -0.25, 0.35, 0.5, -0.4, 0.6;
    qdd << 0.5, 0.4, -0.6, 1.0, 0.8, -1.2;
    g_rows.push_back({qtyp, qd, qdd});
    for (int i = 0; i < 6; ++i) {
        Vec6 v, a;
        for (int j = 0; j < 6; ++j) v[j] = 0.4 * std::cos(2.1 * i + j), a[j] = 0.9 * std::sin(1.7 * i - j);
        g_rows.push_back({posture(i), v, a});
    }
    g_rows.push_back({posture(7), Vec6::Zero(), qdd}); // at rest: drag 0, added mass only
    NamedTests t;
    for (size_t i = 0; i < g_rows.size(); ++i) {
        const std::string tag = i == 0 ? "q_typ" : (i + 1 == g_rows.size() ? "at_rest" : "random" + std::to_string(i));
        void* s = &g_rows[i];
        t.add("test_model_dynamics_M_vs_kinetic_energy_" + tag, test_model_dynamics_M_vs_kinetic_energy, s);
        t.add("test_model_dynamics_nqd_vs_lagrangian_" + tag, test_model_dynamics_nqd_vs_lagrangian, s);
        t.add("test_model_dynamics_g_and_O_vs_potential_" + tag, test_model_dynamics_g_and_O_vs_potential, s);
        t.add("test_model_dynamics_O_is_negative_mass_gravity_" + tag, test_model_dynamics_O_is_negative_mass_gravity,
              s);
        t.add("test_model_dynamics_payload_point_mass_" + tag, test_model_dynamics_payload_point_mass, s);
        t.add("test_model_dynamics_morison_vs_dense_quadrature_" + tag, test_model_dynamics_morison_vs_dense_quadrature,
              s);
        t.add("test_model_dynamics_morison_quadrature_converged_" + tag,
              test_model_dynamics_morison_quadrature_converged, s);
    }
    return t.run("model_dynamics");
}
