// The forecast (host/include/dexmon/forecast): crossings against a fine scan of full
// evaluations, the descent rate against hand-computed least squares, the gradient against
// Richardson extrapolation, the guidance's postures against the evaluator and the limits.
#include <algorithm>
#include <limits>

#include "dexmon/forecast/crossing.hpp"
#include "dexmon/forecast/descent_rate.hpp"
#include "dexmon/forecast/guidance.hpp"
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

Vec6 deg6(double a, double b, double c, double d, double e, double f)
{
    Vec6 q;
    q << rad(a), rad(b), rad(c), rad(d), rad(e), rad(f);
    return q;
}

EvalInput state(const Vec6& q, double p_mpa, double factor = 1.0)
{
    EvalInput in;
    in.q_rad = q;
    in.pressure_pa = p_mpa * 1e6;
    in.viscosity_factor = factor;
    return in;
}

// I_mean by a full evaluation (no stage reused) at in with pressure p_pa.
double i_mean_full(const EvalInput& in, double p_pa)
{
    Evaluator ev(fx().model, fx().cfg);
    EvalInput x = in;
    x.pressure_pa = p_pa;
    EvalResult r;
    ev.evaluate(x, r);
    return r.i_mean_m;
}

// ---- crossings ----

struct CrossingCase {
    const char* name;
    Vec6 q;
    double p_now_mpa, factor, threshold_m;
    bool found, below_at_start;
};
CrossingCase g_crossing[] = {
    {"typical_warning", deg6(0, 30, -30, 0, 45, 0), 0, 1, 0.30, true, false},
    {"typical_critical", deg6(0, 30, -30, 0, 45, 0), 0, 1, 0.15, true, false},
    {"typical_from_40mpa", deg6(0, 30, -30, 0, 45, 0), 40, 1, 0.30, true, false},
    {"typical_below_at_start", deg6(0, 30, -30, 0, 45, 0), 80, 1, 0.30, true, true},
    {"typical_never", deg6(0, 30, -30, 0, 45, 0), 0, 1, 0.05, false, false},
    {"measured_oil_thicker", deg6(0, 30, -30, 0, 45, 0), 0, 1.5, 0.30, true, false},
    {"stretched", deg6(20, 10, -60, 30, 70, -90), 0, 1, 0.25, true, false},
    {"folded", deg6(-10, 60, 0, -45, 20, 120), 0, 1, 0.20, true, false},
};

// The search's answer: I_mean(p) <= threshold, I_mean(p - tol) > threshold (full evaluations),
// and a 0.05-MPa scan of full evaluations finds nothing at or below it before p.
void test_forecast_crossing(void** state)
{
    const CrossingCase& c = *static_cast<const CrossingCase*>(*state);
    Evaluator ev(fx().model, fx().cfg);
    const EvalInput in = ::state(c.q, c.p_now_mpa, c.factor);
    forecast::CrossingParams p;
    const forecast::CrossingSearch s = forecast::find_crossings(ev, in, &c.threshold_m, 1, p);
    const forecast::Crossing& x = s.crossing[0];
    print_message("# %s: I_mean %.6f m at %.6g MPa; <= %.6g m at %.9g MPa (%d evaluations)\n", c.name, s.i_mean_now_m,
                  c.p_now_mpa, c.threshold_m, x.pressure_pa * 1e-6, s.evaluations);
    assert_int_equal(s.n, 1);
    assert_false(s.numeric_fault);
    assert_int_equal(x.found, c.found);
    assert_int_equal(x.below_at_start, c.below_at_start);
    const double end_pa = x.found ? x.pressure_pa : p.p_max_pa;
    for (double q_pa = in.pressure_pa; q_pa < end_pa - p.tol_pa; q_pa += 0.05e6)
        assert_true(i_mean_full(in, q_pa) > c.threshold_m);
    if (!x.found) return assert_true(i_mean_full(in, p.p_max_pa) > c.threshold_m);
    assert_true(i_mean_full(in, x.pressure_pa) <= c.threshold_m);
    assert_true(std::fabs(i_mean_full(in, x.pressure_pa) - x.i_mean_m) <= 1e-12);
    assert_true(std::fabs(x.depth_m - x.pressure_pa * 1e-6 / 0.01) <= 1e-9);
    if (c.below_at_start) return assert_true(x.pressure_pa == in.pressure_pa);
    assert_true(i_mean_full(in, x.pressure_pa - p.tol_pa) > c.threshold_m);
}

// Two thresholds in one scan give what each gives alone.
void test_forecast_crossing_two_thresholds(void**)
{
    Evaluator ev(fx().model, fx().cfg);
    const EvalInput in = state(deg6(0, 30, -30, 0, 45, 0), 0);
    const double thr[2] = {0.30, 0.15};
    forecast::CrossingParams p;
    const forecast::CrossingSearch both = forecast::find_crossings(ev, in, thr, 2, p);
    for (int k = 0; k < 2; ++k) {
        const forecast::CrossingSearch one = forecast::find_crossings(ev, in, &thr[k], 1, p);
        assert_true(both.crossing[k].found && one.crossing[0].found);
        assert_true(both.crossing[k].pressure_pa == one.crossing[0].pressure_pa);
    }
    assert_true(both.crossing[0].pressure_pa < both.crossing[1].pressure_pa);
}

// The oil stages alone at another pressure give the full evaluation's result there.
void test_forecast_oil_stages_cover_pressure(void**)
{
    Evaluator ev(fx().model, fx().cfg);
    EvalInput in = state(deg6(10, 40, -20, 15, 30, 5), 0);
    EvalResult r;
    ev.evaluate(in, r);
    for (double p_mpa : {5.0, 45.0, 57.5, 110.0}) {
        in.pressure_pa = p_mpa * 1e6;
        ev.evaluate_viscosity(in, r);
        assert_true(std::fabs(r.i_mean_m - i_mean_full(in, in.pressure_pa)) <= 1e-15 * r.i_mean_m);
    }
}

// ---- descent rate ----

// The header's worked example, by hand: b = 0.9 Pa/s, se = sqrt(0.07), fit at t = 3 s 2.6 Pa.
void test_forecast_rate_by_hand(void**)
{
    forecast::PressureHistory h;
    const double p[4] = {0, 1, 1, 3};
    for (int i = 0; i < 4; ++i) h.push(1000000 * i, p[i]);
    forecast::RateParams rp;
    rp.min_samples = 3;
    const forecast::DescentRate d = h.rate(rp);
    assert_true(d.valid && d.descending);
    assert_int_equal(d.n, 4);
    assert_true(std::fabs(d.rate_pa_s - 0.9) <= 1e-14);
    assert_true(std::fabs(d.stderr_pa_s - std::sqrt(0.07)) <= 1e-14);
    assert_true(std::fabs(d.pressure_pa - 2.6) <= 1e-14);
}

struct RateCase {
    const char* name;
    int n;                          // samples, 1 s apart from t = 0
    double p0_pa, b_pa_s, noise_pa; // p = p0 + b t + noise (-1)^i
    double window_s;
    bool valid, descending;
    int n_fitted;
};
RateCase g_rate[] = {
    // a constant descent of 1 m/s (0.01 MPa/s) for two minutes: the last minute fitted
    {"steady_descent", 120, 20e6, 1e4, 0, 60, true, true, 61},
    {"steady_descent_noisy", 120, 20e6, 1e4, 2e4, 60, true, true, 61},
    {"ascent", 120, 60e6, -1e4, 0, 60, true, false, 61},
    // holding at 4000 m with +-100 Pa of alternating noise: a slope not significantly above 0
    {"holding_noisy", 120, 40e6, 0, 100, 60, true, false, 61},
    {"holding_exact", 120, 40e6, 0, 0, 60, true, false, 61},
    {"too_few", 4, 40e6, 1e4, 0, 60, false, false, 4},
    // more samples than the ring holds: the newest 512 fitted
    {"ring_wraps", 1000, 0, 2e3, 0, 2000, true, true, 512},
};

// Each case against its generating slope: exact without noise; with it within 4 standard
// errors, and the standard error that of alternating noise e over n samples 1 s apart,
// e sqrt(n / (n - 2) / sum((t - t_mean)^2)) to 2 % (the fitted line absorbs a little of it).
void test_forecast_rate(void** state)
{
    const RateCase& c = *static_cast<const RateCase*>(*state);
    forecast::PressureHistory h;
    for (int i = 0; i < c.n; ++i) h.push(int64_t(1000000) * i, c.p0_pa + c.b_pa_s * i + c.noise_pa * (i % 2 ? -1 : 1));
    forecast::RateParams rp;
    rp.window_s = c.window_s;
    const forecast::DescentRate d = h.rate(rp);
    assert_int_equal(d.valid, c.valid);
    assert_int_equal(d.descending, c.descending);
    assert_int_equal(d.n, c.n_fitted);
    if (!c.valid) return;
    const double n = d.n, stt = n * (n * n - 1) / 12;
    const double se_noise = c.noise_pa * std::sqrt(n / (n - 2) / stt);
    if (c.noise_pa == 0) {
        assert_true(std::fabs(d.rate_pa_s - c.b_pa_s) <= 1e-9 * std::max(1.0, std::fabs(c.b_pa_s)));
        assert_true(d.stderr_pa_s <= 1e-9 * std::max(1.0, std::fabs(c.b_pa_s)));
        return;
    }
    assert_true(std::fabs(d.rate_pa_s - c.b_pa_s) <= 4 * d.stderr_pa_s);
    assert_true(std::fabs(d.stderr_pa_s - se_noise) <= 0.02 * se_noise);
}

// Time to a crossing: ahead at the rate; none while ascending or holding, or behind.
void test_forecast_time_to_crossing(void**)
{
    forecast::DescentRate d;
    d.valid = d.descending = true;
    d.rate_pa_s = 1e4;
    d.stderr_pa_s = 100;
    const forecast::TimeToCrossing t = forecast::time_to_crossing(d, 10e6, 30e6);
    assert_true(t.valid && std::fabs(t.time_s - 2000) <= 1e-9 && std::fabs(t.stderr_s - 20) <= 1e-9);
    assert_false(forecast::time_to_crossing(d, 30e6, 10e6).valid);
    d.descending = false;
    assert_false(forecast::time_to_crossing(d, 10e6, 30e6).valid);
}

// ---- gradient and guidance ----

// A posture inside the URDF limits, 10 % clear of each, from a seed.
Vec6 in_limits(unsigned seed)
{
    Vec6 q;
    for (int j = 0; j < 6; ++j) {
        seed = seed * 1103515245u + 12345u;
        const double u = ((seed >> 8) & 0xffff) / 65535.0;
        q[j] = rad(kQminDeg[j] + (kQmaxDeg[j] - kQminDeg[j]) * (0.1 + 0.8 * u));
    }
    return q;
}

struct GradCase {
    const char* name;
    Vec6 q;
    double p_mpa;
};
GradCase g_grad[] = {
    {"typical_70mpa", deg6(0, 30, -30, 0, 45, 0), 70},
    {"typical_0mpa", deg6(0, 30, -30, 0, 45, 0), 0},
    {"seed1_30mpa", in_limits(1), 30},
    {"seed2_90mpa", in_limits(2), 90},
    {"seed3_110mpa", in_limits(3), 110},
    {"seed4_50mpa", in_limits(4), 50},
};

// Central difference (h = 1e-5 rad) against Richardson extrapolation of central differences
// at h = 2e-4 and 1e-4 rad, (4 D(h/2) - D(h)) / 3: within 1e-6 of the gradient's largest component (a kink of the model
// within 2e-4 rad costs the extrapolation its h^4 order).
void test_forecast_gradient(void** state)
{
    const GradCase& c = *static_cast<const GradCase*>(*state);
    Evaluator ev(fx().model, fx().cfg);
    const EvalInput in = ::state(c.q, c.p_mpa);
    const Vec6 g = forecast::i_mean_gradient(ev, in, 1e-5);
    const Vec6 d1 = forecast::i_mean_gradient(ev, in, 2e-4), d2 = forecast::i_mean_gradient(ev, in, 1e-4);
    const Vec6 rich = (4 * d2 - d1) / 3;
    const double err = (g - rich).cwiseAbs().maxCoeff() / rich.cwiseAbs().maxCoeff();
    print_message("# %s: |grad| %.6g m/rad, Richardson vs h = 1e-5: %.3g relative\n", c.name,
                  rich.cwiseAbs().maxCoeff(), err);
    assert_true(rich.cwiseAbs().maxCoeff() > 1e-3);
    assert_true(err <= 1e-6);
}

// Each suggestion: its I_mean that of a fresh full evaluation there and not below the current
// one, inside the limits and the step bound; the tool-fixed one's tool point (independent DH
// kinematics of paper Table 1) within tool_tol_m of where it was.
void test_forecast_suggest(void** state)
{
    const GradCase& c = *static_cast<const GradCase*>(*state);
    Evaluator ev(fx().model, fx().cfg);
    const EvalInput in = ::state(c.q, c.p_mpa);
    const forecast::GuidanceParams gp;
    const double now = i_mean_full(in, in.pressure_pa);
    for (int fixed = 0; fixed < 2; ++fixed) {
        const forecast::Suggestion s =
            fixed ? forecast::suggest_tool_fixed(ev, in, gp) : forecast::suggest_free(ev, in, gp);
        EvalInput at = in;
        at.q_rad = s.q_rad;
        assert_true(s.i_mean_now_m == now);
        assert_true(std::fabs(s.i_mean_m - i_mean_full(at, at.pressure_pa)) <= 1e-15 * s.i_mean_m);
        assert_true(s.i_mean_m >= now);
        assert_true(s.improved);
        for (int j = 0; j < 6; ++j) {
            assert_true(s.q_rad[j] >= rad(kQminDeg[j]) - 1e-12 && s.q_rad[j] <= rad(kQmaxDeg[j]) + 1e-12);
            assert_true(std::fabs(s.q_rad[j] - c.q[j]) <= gp.step_bound_rad + 1e-12);
        }
        const double moved = (dh_fk(s.q_rad).tool - dh_fk(c.q).tool).norm();
        print_message("# %s %s: I_mean %.6f -> %.6f m in %d steps, %d evaluations, tool moved %.3g m\n", c.name,
                      fixed ? "tool fixed" : "free", now, s.i_mean_m, s.iterations, s.evaluations, moved);
        assert_true(std::fabs(s.tool_moved_m - moved) <= 1e-12);
        if (fixed) assert_true(moved <= gp.tool_tol_m + 1e-12);
    }
}

// Outside its limits the current posture is returned as it is.
void test_forecast_suggest_out_of_limits(void**)
{
    Evaluator ev(fx().model, fx().cfg);
    const EvalInput in = state(deg6(0, 30, -30, 0, 120, 0), 70);
    const forecast::Suggestion s = forecast::suggest_free(ev, in, forecast::GuidanceParams{});
    assert_false(s.improved);
    assert_true(s.q_rad == in.q_rad && s.i_mean_m == s.i_mean_now_m);
}

} // namespace

int main()
{
    NamedTests t;
    for (auto& c : g_crossing) t.add(std::string("test_forecast_crossing_") + c.name, test_forecast_crossing, &c);
    t.add("test_forecast_crossing_two_thresholds", test_forecast_crossing_two_thresholds);
    t.add("test_forecast_oil_stages_cover_pressure", test_forecast_oil_stages_cover_pressure);
    t.add("test_forecast_rate_by_hand", test_forecast_rate_by_hand);
    for (auto& c : g_rate) t.add(std::string("test_forecast_rate_") + c.name, test_forecast_rate, &c);
    t.add("test_forecast_time_to_crossing", test_forecast_time_to_crossing);
    for (auto& c : g_grad) t.add(std::string("test_forecast_gradient_") + c.name, test_forecast_gradient, &c);
    for (auto& c : g_grad) t.add(std::string("test_forecast_suggest_") + c.name, test_forecast_suggest, &c);
    t.add("test_forecast_suggest_out_of_limits", test_forecast_suggest_out_of_limits);
    return t.run("forecast");
}
