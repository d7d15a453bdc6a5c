// Gradient of I_mean and the two posture suggestions of forecast/guidance.hpp.
#include "dexmon/forecast/guidance.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>

namespace dexmon::forecast {
namespace {

// Evaluations at postures near `at`, counted.
struct Walker {
    Evaluator& ev;
    EvalInput in;
    EvalResult r;
    Workspace ws;
    EvalResult kin; // kinematics only (tool point, J_v) for the corrections
    int evaluations = 0;
    // I_mean at q (a full evaluation; r holds it); -inf when unsound.
    double i_mean(const Vec6& q) noexcept
    {
        in.q_rad = q;
        ev.evaluate(in, r);
        ++evaluations;
        return r.numeric_fault ? -std::numeric_limits<double>::infinity() : r.i_mean_m;
    }
    const EvalResult& kinematics(const Vec6& q) noexcept
    {
        stage_kinematics(ev.model(), q, ws, kin);
        return kin;
    }
};

struct Box {
    Vec6 lo, hi;
    bool contains(const Vec6& q) const { return (q.array() >= lo.array()).all() && (q.array() <= hi.array()).all(); }
    // Components of d that push a joint at a face outwards set to 0.
    bool held(const Vec6& q, const Vec6& d, int j) const
    {
        return (q[j] >= hi[j] && d[j] > 0) || (q[j] <= lo[j] && d[j] < 0);
    }
};

Box box_of(const ArmModel& m, const Vec6& q0, double bound_rad)
{
    Box b;
    for (int j = 0; j < kJoints; ++j) {
        b.lo[j] = std::max(q0[j] - bound_rad, m.q_min_rad[j]);
        b.hi[j] = std::min(q0[j] + bound_rad, m.q_max_rad[j]);
    }
    return b;
}

Vec6 gradient(Walker& w, const Vec6& q, double h) noexcept
{
    Vec6 g;
    for (int j = 0; j < kJoints; ++j) {
        Vec6 a = q, b = q;
        a[j] += h;
        b[j] -= h;
        g[j] = (w.i_mean(a) - w.i_mean(b)) / (2 * h);
    }
    return g;
}

Suggestion start(Walker& w, const EvalInput& at)
{
    Suggestion s;
    s.q_rad = at.q_rad;
    s.i_mean_now_m = s.i_mean_m = w.i_mean(at.q_rad);
    return s;
}

void finish(Walker& w, const EvalInput& at, Suggestion& s)
{
    s.dq_rad = s.q_rad - at.q_rad;
    const Vec3 x_now = w.kinematics(at.q_rad).tool_pos_m;
    s.tool_moved_m = (w.kinematics(s.q_rad).tool_pos_m - x_now).norm();
    s.improved = s.i_mean_m > s.i_mean_now_m;
    s.evaluations = w.evaluations;
}

// J_v with the held joints' columns zeroed, and the damped pseudo-inverse's core (J J^T)^-1.
struct MaskedJacobian {
    Mat36 J;
    Eigen::LDLT<Mat3> core;
    MaskedJacobian(const Mat36& J_v, const Vec6& free) : J(J_v * free.asDiagonal())
    {
        core.compute(J * J.transpose() + 1e-12 * Mat3::Identity());
    }
    Vec6 pinv(const Vec3& e) const { return J.transpose() * core.solve(e); }
    Vec6 null_projection(const Vec6& g, const Vec6& free) const
    {
        const Vec6 gf = g.cwiseProduct(free);
        return gf - pinv(J * gf);
    }
};

// Brings q back to within tol of the tool point x0, moving only the free joints.
bool correct(Walker& w, Vec6& q, const Vec3& x0, const Vec6& free, const GuidanceParams& p) noexcept
{
    for (int c = 0; c <= p.max_corrections; ++c) {
        const EvalResult& k = w.kinematics(q);
        const Vec3 e = k.tool_pos_m - x0;
        if (e.norm() <= p.tool_tol_m) return true;
        if (c == p.max_corrections) break;
        q -= MaskedJacobian(k.J_v, free).pinv(e);
    }
    return false;
}

// The null-space ascent direction at q, with the joints held at B's faces left out.
Vec6 tool_fixed_direction(Walker& w, const Vec6& q, const Vec6& g, const Box& b, Vec6& free) noexcept
{
    const Mat36 J_v = w.kinematics(q).J_v;
    free.setOnes();
    Vec6 d = Vec6::Zero();
    for (int pass = 0; pass < kJoints; ++pass) {
        d = MaskedJacobian(J_v, free).null_projection(g, free);
        bool changed = false;
        for (int j = 0; j < kJoints; ++j)
            if (free[j] != 0 && b.held(q, d, j)) free[j] = 0, changed = true;
        if (!changed) break;
    }
    return d;
}

} // namespace

Vec6 i_mean_gradient(Evaluator& ev, const EvalInput& at, double step_rad) noexcept
{
    Walker w{ev, at, {}, {}, {}};
    return gradient(w, at.q_rad, step_rad);
}

Suggestion suggest_free(Evaluator& ev, const EvalInput& at, const GuidanceParams& p) noexcept
{
    Walker w{ev, at, {}, {}, {}};
    Suggestion s = start(w, at);
    const Box b = box_of(ev.model(), at.q_rad, p.step_bound_rad);
    if (!b.contains(at.q_rad) || !std::isfinite(s.i_mean_m)) return finish(w, at, s), s;
    for (int it = 0; it < p.max_iterations; ++it) {
        Vec6 d = gradient(w, s.q_rad, p.gradient_step_rad);
        for (int j = 0; j < kJoints; ++j)
            if (b.held(s.q_rad, d, j)) d[j] = 0;
        const double d_max = d.cwiseAbs().maxCoeff();
        if (!(d_max > 0)) break;
        double alpha = p.step_bound_rad / d_max, gain = 0;
        for (int h = 0; h <= p.max_halvings; ++h, alpha *= 0.5) {
            const Vec6 qn = (s.q_rad + alpha * d).cwiseMax(b.lo).cwiseMin(b.hi);
            const double i = w.i_mean(qn);
            if (i > s.i_mean_m) {
                gain = i - s.i_mean_m;
                s.q_rad = qn, s.i_mean_m = i, ++s.iterations;
                break;
            }
        }
        if (gain < p.min_gain_m) break;
    }
    finish(w, at, s);
    return s;
}

Suggestion suggest_tool_fixed(Evaluator& ev, const EvalInput& at, const GuidanceParams& p) noexcept
{
    Walker w{ev, at, {}, {}, {}};
    Suggestion s = start(w, at);
    const Box b = box_of(ev.model(), at.q_rad, p.step_bound_rad);
    if (!b.contains(at.q_rad) || !std::isfinite(s.i_mean_m)) return finish(w, at, s), s;
    const Vec3 x0 = w.kinematics(at.q_rad).tool_pos_m;
    for (int it = 0; it < p.max_iterations; ++it) {
        const Vec6 g = gradient(w, s.q_rad, p.gradient_step_rad);
        Vec6 free;
        const Vec6 d = tool_fixed_direction(w, s.q_rad, g, b, free);
        const double d_max = d.cwiseAbs().maxCoeff();
        if (!(d_max > 0)) break;
        double alpha = p.step_bound_rad / d_max, gain = 0;
        for (int h = 0; h <= p.max_halvings; ++h, alpha *= 0.5) {
            Vec6 qn = s.q_rad + alpha * d;
            if (!correct(w, qn, x0, free, p) || !b.contains(qn)) continue;
            const double i = w.i_mean(qn);
            if (i > s.i_mean_m) {
                gain = i - s.i_mean_m;
                s.q_rad = qn, s.i_mean_m = i, ++s.iterations;
                break;
            }
        }
        if (gain < p.min_gain_m) break;
    }
    finish(w, at, s);
    return s;
}

} // namespace dexmon::forecast
