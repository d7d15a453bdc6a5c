// Dexterity (doc/MODEL.md §5-7): the Table 2 reference column, the oil claims of §7, the bounds
// by hand from doc/MODEL.md's numbers, the ellipsoid against an SVD of K, v_max against the box
// vertices, Dis against a simulated 1-s bang-coast motion, a_0 against forward dynamics.
// GCC 12 warns maybe-uninitialized inside Eigen's JacobiSVD QR preconditioner (false positive).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <Eigen/SVD>

#include "test_model_common.hpp"

using namespace dexmon;
using namespace dexmon_test;

namespace {

struct Fixture {
    Config cfg = load_config(default_yaml());
    ArmModel model = load_arm_model(cfg.urdf_path, cfg);
};
Fixture& fx()
{
    static Fixture f;
    return f;
}

Vec6 q_typ()
{
    Vec6 q;
    q << 0, rad(30), rad(-30), 0, rad(45), 0;
    return q;
}

EvalResult eval_with(const Config& c, const Vec6& q, double p_mpa, const Vec6& qd = Vec6::Zero(),
                     const Vec6& qdd = Vec6::Zero())
{
    Evaluator ev(fx().model, c);
    EvalInput in;
    in.q_rad = q;
    in.qd_rad_s = qd;
    in.qdd_rad_s2 = qdd;
    in.pressure_pa = p_mpa * 1e6;
    EvalResult r;
    ev.evaluate(in, r);
    return r;
}
EvalResult eval_oil(const std::string& oil, double p_mpa, const Vec6& q = q_typ())
{
    Config c = fx().cfg;
    c.oil = oil;
    return eval_with(c, q, p_mpa);
}

// doc/MODEL.md §7 (paper Table 2): this model's column, +-0.001 m.
struct Table2Row {
    const char* oil;
    double p_mpa;
    double paper_m, model_m;
};
Table2Row g_table2[] = {
    {"none", 0.01, 0.52, 0.520},       {"hydraulic_22", 0.01, 0.48, 0.482}, {"hydraulic_22", 45, 0.40, 0.384},
    {"hydraulic_22", 70, 0.27, 0.276}, {"hydraulic_22", 110, 0.11, 0.122},
};

void test_dexterity_table2(void** state)
{
    const Table2Row& row = *static_cast<Table2Row*>(*state);
    const EvalResult r = eval_oil(row.oil, row.p_mpa);
    print_message("# %s at %g MPa: I_mean = %.6f m (doc/MODEL.md %.3f, paper %.2f)\n", row.oil, row.p_mpa, r.i_mean_m,
                  row.model_m, row.paper_m);
    ASSERT_NEAR_MSG(r.i_mean_m, row.model_m, 0.001, "%s at %g MPa", row.oil, row.p_mpa);
    ASSERT_NEAR_MSG(r.depth_m, row.p_mpa * 100, 1e-9, "depth");
}

void test_dexterity_synthetic_flat(void**)
{
    for (int p = 0; p <= 115; p += 5) {
        const double im = eval_oil("synthetic", p).i_mean_m;
        if (!(im >= 0.52 && im <= 0.53)) fail_msg("synthetic at %d MPa: I_mean %.6f outside 0.52..0.53", p, im);
    }
}

void test_dexterity_hydraulic_10_at_110(void**)
{
    const double im = eval_oil("hydraulic_10", 110).i_mean_m;
    ASSERT_NEAR_MSG(im, 0.44, 0.01, "hydraulic_10 at 110 MPa (doc/MODEL.md: ~0.44 m)");
}

// doc/MODEL.md §5 by hand: 22# at 110 MPa, at rest.
void test_dexterity_bounds_by_hand(void**)
{
    const EvalResult r = eval_oil("hydraulic_22", 110);
    const double mu = 870 * 2250e-6; // Pa s
    ASSERT_NEAR_MSG(r.nu_cst, 2250, 1e-9, "nu");
    ASSERT_NEAR_MSG(r.mu_pa_s, mu, 1e-15, "mu");
    const double I[6] = {160, 160, 160, 100, 100, 100}, tmax[6] = {3, 6, 4, 1.5, 1.5, 0.8};
    const double qr[6] = {0.37, 0.37, 0.37, 0.55, 0.55, 0.70};
    for (int j = 0; j < 6; ++j) {
        const double b = 0.12 * mu, w0 = 1.15 * I[j] * qr[j];
        const double qlim = std::fmin(qr[j], tmax[j] / (tmax[j] / w0 + b) / I[j]);
        const double tvref = b * I[j] * qlim;
        const double tmod = std::fmax(0.0, (tmax[j] - tvref) * I[j] * 0.75 - std::fabs(r.O_nm[j]));
        ASSERT_NEAR_MSG(r.qd_lim_rad_s[j], qlim, 1e-15, "qd_lim joint %d", j + 1);
        ASSERT_NEAR_MSG(r.qd_ref_rad_s[j], qlim, 1e-15, "qd_ref joint %d", j + 1);
        ASSERT_NEAR_MSG(r.tau_vref_nm[j], tvref, 1e-13, "tau_Vref joint %d", j + 1);
        ASSERT_NEAR_MSG(r.tau_v_nm[j], 0, 0, "tau_V at rest joint %d", j + 1);
        ASSERT_NEAR_MSG(r.tau_mod_nm[j], tmod, 1e-12, "tau_mod joint %d", j + 1);
        ASSERT_NEAR_MSG(r.tau_mod_dry_nm[j], tmax[j] * I[j] * 0.75 - std::fabs(r.O_nm[j]), 1e-12, "dry");
        assert_true(r.W_nm[j] == 0 && r.f_nm[j] == 0);
    }
    // dry: the rated speed is the boundary
    const EvalResult d = eval_oil("none", 50);
    for (int j = 0; j < 6; ++j) ASSERT_NEAR_MSG(d.qd_lim_rad_s[j], qr[j], 0, "dry qd_lim joint %d", j + 1);
}

// Moving: tau_V signed, qd_ref = max(|qd|, qd_lim) (limit) or |qd| (measured), f = f_c sign(qd),
// and the Morison loads enter tau_mod.
void test_dexterity_speed_modes(void**)
{
    Vec6 qd;
    qd << 0.2, -0.01, 0.0, -0.3, 0.05, 0.5;
    Config c = fx().cfg;
    const EvalResult lim = eval_with(c, q_typ(), 70, qd, Vec6::Constant(0.2));
    c.speed_mode = SpeedMode::measured;
    const EvalResult mea = eval_with(c, q_typ(), 70, qd, Vec6::Constant(0.2));
    const double fc[6] = {5, 5, 5, 2, 2, 1};
    const double b = 0.12 * lim.mu_pa_s;
    for (int j = 0; j < 6; ++j) {
        const double I = fx().cfg.actuators.ratio[j];
        ASSERT_NEAR_MSG(lim.qd_ref_rad_s[j], std::fmax(std::fabs(qd[j]), lim.qd_lim_rad_s[j]), 0, "limit");
        ASSERT_NEAR_MSG(mea.qd_ref_rad_s[j], std::fabs(qd[j]), 0, "measured");
        ASSERT_NEAR_MSG(lim.tau_v_nm[j], b * I * qd[j], 1e-13, "tau_V joint %d", j + 1);
        ASSERT_NEAR_MSG(lim.f_nm[j], qd[j] > 0 ? fc[j] : (qd[j] < 0 ? -fc[j] : 0), 0, "friction");
        const double tm =
            std::fmax(0.0, (fx().cfg.actuators.motor_peak_torque_nm[j] - b * I * mea.qd_ref_rad_s[j]) * I * 0.75 -
                               std::fabs(mea.W_nm[j]) - std::fabs(mea.O_nm[j]));
        ASSERT_NEAR_MSG(mea.tau_mod_nm[j], tm, 1e-12, "tau_mod measured joint %d", j + 1);
    }
    assert_true(lim.W_nm.cwiseAbs().maxCoeff() > 0);
}

struct PostureRow {
    Vec6 q;
    Vec6 qd;
    const char* oil;
    double p_mpa;
};
std::vector<PostureRow> g_postures;

// Ellipsoid, v_max, Dis, a_0 against independent computations.
void test_dexterity_ellipsoid_independent(void** state)
{
    const PostureRow& row = *static_cast<PostureRow*>(*state);
    Config c = fx().cfg;
    c.oil = row.oil;
    const EvalResult r = eval_with(c, row.q, row.p_mpa, row.qd);
    // K by explicit inverse, its SVD: singular values = semi-axes, left vectors = +-e_i.
    const Eigen::Matrix<double, 3, 6> K = r.J_v * r.M.inverse() * r.tau_mod_nm.asDiagonal();
    Eigen::JacobiSVD<Eigen::Matrix<double, 3, 6>> svd(K, Eigen::ComputeFullU);
    for (int i = 0; i < 3; ++i) {
        const double sv = svd.singularValues()[2 - i]; // descending -> ascending
        ASSERT_NEAR_MSG(r.axes_m_s2[i], sv, 1e-9 * svd.singularValues()[0], "axis %d", i);
        ASSERT_NEAR_MSG(std::fabs(r.axis_dirs.col(i).dot(svd.matrixU().col(2 - i))), 1.0, 1e-7, "e_%d", i + 1);
        ASSERT_NEAR_MSG(r.axis_dirs.col(i).norm(), 1.0, 1e-12, "|e_%d|", i + 1);
    }
    assert_true(r.axes_m_s2[0] <= r.axes_m_s2[1] && r.axes_m_s2[1] <= r.axes_m_s2[2]);
    // v_max: the largest e_i . J qd over the 64 vertices of the box |qd_j| <= qd_lim_j.
    for (int i = 0; i < 3; ++i) {
        double best = -1e300;
        for (int s = 0; s < 64; ++s) {
            Vec6 v;
            for (int j = 0; j < 6; ++j) v[j] = ((s >> j) & 1 ? 1 : -1) * r.qd_lim_rad_s[j];
            best = std::fmax(best, r.axis_dirs.col(i).dot(r.J_v * v));
        }
        ASSERT_NEAR_MSG(r.v_max_m_s[i], best, 1e-14, "v_max %d", i);
    }
    // Dis: accelerate at a_max until v_max, then coast, for 1 s (time-stepped).
    for (int i = 0; i < 3; ++i) {
        const double a = r.axes_m_s2[i], vmax = r.v_max_m_s[i];
        const int n = 200000;
        const double dt = 1.0 / n;
        double x = 0, v = 0;
        for (int k = 0; k < n; ++k) {
            const double v1 = std::fmin(vmax, v + a * dt);
            x += 0.5 * (v + v1) * dt; // exact for a piecewise-linear v except the one switching step
            v = v1;
        }
        ASSERT_NEAR_MSG(r.dis_m[i], x, 1e-6, "Dis %d (a %g, v %g)", i, a, vmax);
    }
    ASSERT_NEAR_MSG(r.i_mean_m, (r.dis_m[0] + r.dis_m[1] + r.dis_m[2]) / 3, 1e-15, "I_mean");
    // a_0: tool acceleration under zero motor torque, qdd = -M^-1 (N qd + f + g), by FD of FK.
    const Vec6 qdd0 = -r.M.inverse() * (r.nqd_nm + r.f_nm + r.g_nm);
    const double h = 1e-4;
    auto tool = [&](double t) { return dh_fk(row.q + t * row.qd + 0.5 * t * t * qdd0).tool; };
    const Vec3 a0 = (tool(h) - 2 * tool(0) + tool(-h)) / (h * h);
    for (int i = 0; i < 3; ++i) ASSERT_NEAR_MSG(r.centre_m_s2[i], a0[i], 2e-5 * std::fmax(1.0, a0.norm()), "a_0 %d", i);
    // Yoshikawa manipulability and condition number from an SVD of J_v.
    Eigen::JacobiSVD<Mat36> sj(r.J_v);
    const Vec3 s = sj.singularValues();
    ASSERT_NEAR_MSG(r.manipulability_m3, s[0] * s[1] * s[2], 1e-12, "manipulability");
    ASSERT_NEAR_MSG(r.manipulability_m3, std::sqrt((r.J_v * r.J_v.transpose()).determinant()), 1e-12, "sqrt det");
    ASSERT_NEAR_MSG(r.condition_number, s[0] / s[2], 1e-8 * s[0] / s[2], "condition number");
}

// Viscosity so high that the bounds collapse (up to 9e6 cSt, near the 1e7 the YAML allows):
// everything stays finite, I_mean -> 0.
void test_dexterity_exhausted_bounds_finite(void**)
{
    Config c = fx().cfg;
    OilConfig tar = c.oils.at("hydraulic_22");
    for (double& v : tar.nu_cst) v *= 4000;
    c.oils["tar"] = tar;
    c.oil = "tar";
    validate(c);
    const EvalResult r = eval_with(c, q_typ(), 110);
    assert_true(std::isfinite(r.i_mean_m) && r.i_mean_m >= 0 && r.i_mean_m < 0.01);
    for (int j = 0; j < 6; ++j) assert_true(std::isfinite(r.tau_mod_nm[j]) && r.tau_mod_nm[j] >= 0);
    for (int i = 0; i < 3; ++i) assert_true(std::isfinite(r.dis_m[i]) && std::isfinite(r.axes_m_s2[i]));
}

// Outside the joint limits: evaluated as given (not clamped) and flagged per joint.
void test_dexterity_out_of_limits_flagged(void**)
{
    Vec6 q = q_typ();
    q[0] = rad(100); // joint 1 limit 90
    q[4] = rad(-10); // joint 5 limit 0
    const EvalResult r = eval_oil("hydraulic_22", 10, q);
    assert_int_equal(r.out_of_limits, (1u << 0) | (1u << 4));
    assert_true(max_abs_diff(r.tool_pos_m, dh_fk(q).tool) < 1e-12); // not clamped
    assert_true(std::isfinite(r.i_mean_m));
    assert_int_equal(eval_oil("hydraulic_22", 10).out_of_limits, 0);
    Vec6 edge;
    for (int j = 0; j < 6; ++j) edge[j] = rad(kQmaxDeg[j]);
    assert_int_equal(eval_oil("hydraulic_22", 10, edge).out_of_limits, 0); // on the limit is inside
}

void test_dexterity_temperature_correction(void**)
{
    Config c = fx().cfg;
    c.oil_temperature.correction = true;
    Evaluator ev(fx().model, c);
    EvalInput in;
    in.q_rad = q_typ();
    in.pressure_pa = 70e6;
    in.oil_temp_c = 12;
    EvalResult r;
    ev.evaluate(in, r);
    ASSERT_NEAR_MSG(r.nu_cst, 857 * std::exp(-0.035 * 10), 1e-9, "nu at 12 C");
    assert_true(r.i_mean_m > eval_oil("hydraulic_22", 70).i_mean_m); // warmer oil, thinner
}

} // namespace

int main()
{
    NamedTests t;
    const char* t2names[] = {"1m_no_oil", "1m_hydraulic_22", "4500m_hydraulic_22", "7000m_hydraulic_22",
                             "11000m_hydraulic_22"};
    for (int i = 0; i < 5; ++i)
        t.add(std::string("test_dexterity_table2_") + t2names[i], test_dexterity_table2, &g_table2[i]);
    t.add("test_dexterity_synthetic_flat", test_dexterity_synthetic_flat);
    t.add("test_dexterity_hydraulic_10_at_110", test_dexterity_hydraulic_10_at_110);
    t.add("test_dexterity_bounds_by_hand", test_dexterity_bounds_by_hand);
    t.add("test_dexterity_speed_modes", test_dexterity_speed_modes);
    t.add("test_dexterity_exhausted_bounds_finite", test_dexterity_exhausted_bounds_finite);
    t.add("test_dexterity_out_of_limits_flagged", test_dexterity_out_of_limits_flagged);
    t.add("test_dexterity_temperature_correction", test_dexterity_temperature_correction);
    g_postures.push_back({q_typ(), Vec6::Zero(), "hydraulic_22", 110});
    g_postures.push_back({q_typ(), Vec6::Zero(), "none", 0.01});
    const char* oils[] = {"hydraulic_22", "hydraulic_10", "synthetic"};
    for (int i = 0; i < 9; ++i) {
        Vec6 qd;
        for (int j = 0; j < 6; ++j) qd[j] = 0.2 * std::sin(3.1 * i + 1.3 * j);
        g_postures.push_back({posture(i), qd, oils[i % 3], 12.5 * i});
    }
    for (size_t i = 0; i < g_postures.size(); ++i)
        t.add("test_dexterity_ellipsoid_independent_" + std::to_string(i), test_dexterity_ellipsoid_independent,
              &g_postures[i]);
    return t.run("dexterity");
}
