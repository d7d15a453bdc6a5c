// Kinematics of the loaded URDF against independent sources: the doc/MODEL.md q = 0 tool point,
// a DH product straight from paper Table 1, finite differences of FK and of the Jacobian.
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

Vec3 fk_tool(const Vec6& q)
{
    Workspace ws;
    EvalResult r;
    stage_kinematics(fx().model, q, ws, r);
    return r.tool_pos_m;
}

Mat36 jacobian(const Vec6& q)
{
    Workspace ws;
    EvalResult r;
    stage_kinematics(fx().model, q, ws, r);
    return r.J_v;
}

void test_model_kinematics_tool_at_zero(void**)
{
    const Vec3 p = fk_tool(Vec6::Zero());
    const Vec3 want(0.9658, -0.1382, -0.6822); // doc/MODEL.md §1
    for (int i = 0; i < 3; ++i) ASSERT_NEAR_MSG(p[i], want[i], 1e-12, "tool axis %d", i);
}

// Rows: postures, including q_typ and the joint-limit corners.
struct PostureRow {
    Vec6 q;
};
std::vector<PostureRow> g_postures;

void test_model_kinematics_fk_vs_dh(void** state)
{
    const Vec6 q = static_cast<PostureRow*>(*state)->q;
    Workspace ws;
    EvalResult r;
    stage_kinematics(fx().model, q, ws, r);
    const DhFrames dh = dh_fk(q);
    for (int i = 0; i < 3; ++i) ASSERT_NEAR_MSG(r.tool_pos_m[i], dh.tool[i], 1e-12, "tool %d", i);
    for (int k = 0; k < 6; ++k) {
        assert_true(max_abs_diff(ws.R[k], dh.R[k]) < 1e-12);
        assert_true(max_abs_diff(ws.o_m[k], dh.o[k]) < 1e-12);
    }
}

void test_model_kinematics_jacobian_vs_fd(void** state)
{
    const Vec6 q = static_cast<PostureRow*>(*state)->q;
    const Mat36 J = jacobian(q);
    const double h = 1e-6;
    for (int j = 0; j < 6; ++j) {
        Vec6 dq = Vec6::Zero();
        dq[j] = h;
        const Vec3 col = (dh_fk(q + dq).tool - dh_fk(q - dq).tool) / (2 * h);
        for (int i = 0; i < 3; ++i) ASSERT_NEAR_MSG(J(i, j), col[i], 1e-8, "J(%d,%d)", i, j);
    }
}

void test_model_kinematics_jdot_qd_vs_fd(void** state)
{
    const Vec6 q = static_cast<PostureRow*>(*state)->q;
    Vec6 qd;
    qd << 0.3, -0.2, 0.25, 0.4, -0.35, 0.5;
    Workspace ws;
    EvalResult r;
    stage_kinematics(fx().model, q, ws, r);
    stage_velocities(fx().model, qd, Vec6::Zero(), ws, r);
    const double h = 1e-5;
    const Vec3 want = (jacobian(q + h * qd) - jacobian(q - h * qd)) / (2 * h) * qd;
    // and the same as the second time derivative of the tool position along q(t) = q + t qd
    const Vec3 acc = (dh_fk(q + h * qd).tool - 2 * dh_fk(q).tool + dh_fk(q - h * qd).tool) / (h * h);
    for (int i = 0; i < 3; ++i) {
        ASSERT_NEAR_MSG(r.Jdot_qd_m_s2[i], want[i], 1e-8, "Jdot qd %d", i);
        ASSERT_NEAR_MSG(r.Jdot_qd_m_s2[i], acc[i], 1e-4, "d2/dt2 tool %d", i);
    }
}

void test_model_kinematics_limits_from_table1(void**)
{
    for (int j = 0; j < 6; ++j) {
        ASSERT_NEAR_MSG(fx().model.q_min_rad[j], rad(kQminDeg[j]), 1e-15, "q_min joint %d", j + 1);
        ASSERT_NEAR_MSG(fx().model.q_max_rad[j], rad(kQmaxDeg[j]), 1e-15, "q_max joint %d", j + 1);
        assert_string_equal(fx().model.joint_names[j].c_str(), ("joint" + std::to_string(j + 1)).c_str());
    }
}

// URDF inertial data and YAML geometry against doc/MODEL.md §2 (cylinder formula, midpoint COM).
void test_model_kinematics_links_match_model_md(void**)
{
    const ArmModel& m = fx().model;
    for (int k = 0; k < 6; ++k) {
        ASSERT_NEAR_MSG(m.mass_kg[k], kMass[k], 1e-12, "mass link %d", k + 1);
        assert_true(max_abs_diff(m.com_m[k], segment_end(k) / 2) < 1e-12);
        assert_true(max_abs_diff(m.cob_m[k], segment_end(k) / 2) < 1e-12);
        assert_true(max_abs_diff(m.seg_end_m[k], segment_end(k)) < 1e-12);
        assert_true(max_abs_diff(m.inertia_com_kg_m2[k], cylinder_inertia(k)) < 1e-12);
        ASSERT_NEAR_MSG(m.radius_m[k], kRadius[k], 0, "radius link %d", k + 1);
        ASSERT_NEAR_MSG(m.volume_m3[k], kVolume[k], 0, "volume link %d", k + 1);
    }
    assert_int_equal(m.quad_points, 8);
}

// Gauss-Legendre rules: n points integrate s^(2n-1) exactly on [0, 1]; n = 2 is known in closed form.
struct QuadRow {
    int n;
};
std::vector<QuadRow> g_quad;

void test_model_kinematics_gauss_legendre_exact(void** state)
{
    const int n = static_cast<QuadRow*>(*state)->n;
    double s[kMaxQuadPoints], w[kMaxQuadPoints];
    gauss_legendre_01(n, s, w);
    for (int deg = 0; deg <= 2 * n - 1; ++deg) {
        double sum = 0;
        for (int i = 0; i < n; ++i) sum += w[i] * std::pow(s[i], deg);
        ASSERT_NEAR_MSG(sum, 1.0 / (deg + 1), 1e-14, "n = %d, degree %d", n, deg);
    }
    if (n == 2) {
        ASSERT_NEAR_MSG(s[0], 0.5 - 0.5 / std::sqrt(3.0), 1e-15, "node");
        ASSERT_NEAR_MSG(w[0], 0.5, 1e-15, "weight");
    }
}

} // namespace

int main()
{
    NamedTests t;
    t.add("test_model_kinematics_tool_at_zero", test_model_kinematics_tool_at_zero);
    t.add("test_model_kinematics_limits_from_table1", test_model_kinematics_limits_from_table1);
    t.add("test_model_kinematics_links_match_model_md", test_model_kinematics_links_match_model_md);
    Vec6 qtyp;
    qtyp << 0, rad(30), rad(-30), 0, rad(45), 0;
    g_postures.push_back({qtyp});
    Vec6 lo, hi;
    for (int j = 0; j < 6; ++j) lo[j] = rad(kQminDeg[j]), hi[j] = rad(kQmaxDeg[j]);
    g_postures.push_back({lo});
    g_postures.push_back({hi});
    for (int i = 0; i < 10; ++i) g_postures.push_back({posture(i)});
    const char* names[] = {"q_typ", "q_min", "q_max"};
    for (size_t i = 0; i < g_postures.size(); ++i) {
        const std::string tag = i < 3 ? names[i] : "random" + std::to_string(i - 3);
        t.add("test_model_kinematics_fk_vs_dh_" + tag, test_model_kinematics_fk_vs_dh, &g_postures[i]);
        t.add("test_model_kinematics_jacobian_vs_fd_" + tag, test_model_kinematics_jacobian_vs_fd, &g_postures[i]);
        t.add("test_model_kinematics_jdot_qd_vs_fd_" + tag, test_model_kinematics_jdot_qd_vs_fd, &g_postures[i]);
    }
    for (int n = 1; n <= kMaxQuadPoints; ++n) g_quad.push_back({n});
    for (auto& row : g_quad)
        t.add("test_model_kinematics_gauss_legendre_exact_n" + std::to_string(row.n),
              test_model_kinematics_gauss_legendre_exact, &row);
    return t.run("model_kinematics");
}
