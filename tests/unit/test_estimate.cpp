/* The viscous-drag estimator (estimate/viscous.hpp) on made-up samples drawn from doc/MODEL.md
 * §9's balance with known k and f_c: it equals exponentially weighted least squares solved
 * directly, recovers the truth, ignores slow and accelerating samples, follows a step at once
 * (change detection) and a drift with its time constant, reports standard errors that match the scatter over many noise draws,
 * and pools joints by inverse variance. */
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "dexmon/estimate/viscous.hpp"

// CMocka last: its fail() macro would clash with the C++ headers.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cstdint>
extern "C" {
#include <cmocka.h>
}

using namespace dexmon;
using estimate::Params;
using estimate::Sample;
using estimate::ViscousEstimator;

namespace {

// The shipped actuators (doc/MODEL.md §5, §9).
Params shipped()
{
    Params p;
    p.ratio = {160, 160, 160, 100, 100, 100};
    p.efficiency = {0.75, 0.75, 0.75, 0.75, 0.75, 0.75};
    p.c_v_m3 = {0.12, 0.12, 0.12, 0.12, 0.12, 0.12};
    p.k_t_nm_a = {0.30, 0.60, 0.40, 0.15, 0.15, 0.08};
    return p;
}

constexpr double kMu = 0.137; // hydraulic_22 at the surface: 870 kg/m^3 x 157 cSt, Pa s

// A sample of joint j moving at qd with the given truth: the current the motor draws for
// load L plus drag and seal friction (doc/MODEL.md §9), with current noise noise_a (A).
struct Truth {
    double k = 1.0, f_c = 5.0, noise_a = 0.0;
};
Sample draw(const Params& p, int j, double qd, const Truth& t, std::mt19937_64& rng, double load = 30.0)
{
    const double I = p.ratio[j], ieta = I * p.efficiency[j];
    const double sign = qd > 0 ? 1 : -1;
    const double tau_m = load / ieta + t.f_c * sign / ieta + t.k * p.c_v_m3[j] * kMu * I * qd;
    std::normal_distribution<double> n(0.0, t.noise_a);
    Sample s;
    s.current_a = tau_m / p.k_t_nm_a[j] + (t.noise_a > 0 ? n(rng) : 0.0);
    s.qd_rad_s = qd;
    s.load_nm = load;
    s.mu_table_pa_s = kMu;
    return s;
}

double speed(std::mt19937_64& rng)
{
    std::uniform_real_distribution<double> u(0.05, 0.35);
    return (rng() & 1 ? 1 : -1) * u(rng);
}

// The estimate after n samples equals the exponentially weighted least-squares solution
// computed directly (normal equations, weights lambda^(n-1-i)), to 1e-6 relative.
void test_estimate_equals_weighted_least_squares(void**)
{
    const Params p = shipped();
    ViscousEstimator e(p);
    std::mt19937_64 rng(7);
    const Truth t{1.3, 4.0, 0.01};
    const int j = 1, n = 400;
    const double lambda = std::exp(-p.sample_period_s / p.time_constant_s);
    double A[2][2] = {}, b[2] = {};
    std::vector<Sample> all;
    for (int i = 0; i < n; ++i) all.push_back(draw(p, j, speed(rng), t, rng, 10.0 + i % 7));
    for (int i = 0; i < n; ++i) {
        const Sample& s = all[size_t(i)];
        assert_true(e.update(j, s));
        const double I = p.ratio[j], ieta = I * p.efficiency[j], w = std::pow(lambda, n - 1 - i);
        const double phi[2] = {p.c_v_m3[j] * kMu * I * s.qd_rad_s, (s.qd_rad_s > 0 ? 1.0 : -1.0) / ieta};
        const double y = p.k_t_nm_a[j] * s.current_a - s.load_nm / ieta;
        for (int a = 0; a < 2; ++a) {
            b[a] += w * phi[a] * y;
            for (int c = 0; c < 2; ++c) A[a][c] += w * phi[a] * phi[c];
        }
    }
    // the estimator's prior (k = 1, f_c = 0 with variances 1e4, 1e6), forgotten like a sample
    const double wp = std::pow(lambda, n);
    A[0][0] += wp / 1e4, A[1][1] += wp / 1e6, b[0] += wp / 1e4;
    const double det = A[0][0] * A[1][1] - A[0][1] * A[1][0];
    const double k = (A[1][1] * b[0] - A[0][1] * b[1]) / det, f = (A[0][0] * b[1] - A[1][0] * b[0]) / det;
    const estimate::JointEstimate& o = e.estimate().joint[j];
    if (std::fabs(o.k - k) > 1e-6 * k || std::fabs(o.f_c_nm - f) > 1e-6 * std::fabs(f))
        fail_msg("RLS k %.9g f_c %.9g, weighted LS k %.9g f_c %.9g", o.k, o.f_c_nm, k, f);
    assert_int_equal(o.samples, n);
}

struct RecoverRow {
    int joint;
    Truth truth;
    double k_tol, f_tol; // relative
};

// The truth comes back within the tolerances after 500 samples at random speeds.
void test_estimate_recovers_truth(void**)
{
    const RecoverRow rows[] = {
        {0, {1.0, 5.0, 0.005}, 0.01, 0.05},  {1, {1.4, 5.0, 0.005}, 0.01, 0.05}, {2, {1.8, 5.0, 0.005}, 0.01, 0.05},
        {1, {1.0, 10.0, 0.005}, 0.01, 0.05}, {3, {1.0, 2.0, 0.005}, 0.01, 0.05}, {5, {0.6, 1.0, 0.002}, 0.01, 0.05},
    };
    for (const RecoverRow& r : rows) {
        const Params p = shipped();
        ViscousEstimator e(p);
        std::mt19937_64 rng(uint64_t(r.joint * 100 + r.truth.k * 10));
        for (int i = 0; i < 500; ++i) e.update(r.joint, draw(p, r.joint, speed(rng), r.truth, rng));
        const estimate::JointEstimate& o = e.estimate().joint[size_t(r.joint)];
        if (std::fabs(o.k / r.truth.k - 1) > r.k_tol || std::fabs(o.f_c_nm / r.truth.f_c - 1) > r.f_tol)
            fail_msg("joint %d: k %.4f (true %.2f), f_c %.3f (true %.2f)", r.joint + 1, o.k, r.truth.k, o.f_c_nm,
                     r.truth.f_c);
        assert_true(o.identified);
        assert_true(o.k_se > 0 && o.k_se < 0.03 * o.k);
    }
}

// Slow (|qd| < 0.02 rad/s), accelerating (|qdd| > 0.5 rad/s^2) and dry-oil samples are not
// used; a joint below min_samples is not identified.
void test_estimate_ignores_uninformative_samples(void**)
{
    const Params p = shipped();
    ViscousEstimator e(p);
    std::mt19937_64 rng(3);
    Sample s = draw(p, 0, 0.01, {}, rng);
    assert_false(e.update(0, s));
    s = draw(p, 0, 0.2, {}, rng);
    s.qdd_rad_s2 = 0.8;
    assert_false(e.update(0, s));
    s.qdd_rad_s2 = -0.5;
    assert_true(e.update(0, s));
    s.mu_table_pa_s = 0;
    assert_false(e.update(0, s));
    assert_int_equal(e.estimate().joint[0].samples, 1);
    assert_false(e.estimate().joint[0].identified);
}

// A step of the truth k 1.0 -> 1.8 (contamination): the CUSUM sees it within a few samples,
// k's variance is reset and k is within 1 % of 1.8 after 10 samples, the friction as it was
// (5 %); the joint is identified again only after min_samples.
void test_estimate_follows_a_step(void**)
{
    const Params p = shipped();
    ViscousEstimator e(p);
    std::mt19937_64 rng(11);
    for (int i = 0; i < 1000; ++i) e.update(2, draw(p, 2, speed(rng), {1.0, 5.0, 0.002}, rng));
    const estimate::JointEstimate& o = e.estimate().joint[2];
    assert_true(o.identified);
    assert_int_equal(o.changes, 0);
    int seen = -1;
    for (int i = 0; i < 10; ++i) {
        e.update(2, draw(p, 2, speed(rng), {1.8, 5.0, 0.002}, rng));
        if (seen < 0 && o.changes) seen = i;
    }
    if (seen < 0 || seen > 3) fail_msg("change seen at sample %d of the step", seen);
    assert_int_equal(o.changes, 1);
    if (std::fabs(o.k / 1.8 - 1) > 0.01 || std::fabs(o.f_c_nm / 5 - 1) > 0.05)
        fail_msg("10 samples after the step: k %.4f (1.8), f_c %.3f (5)", o.k, o.f_c_nm);
    assert_false(o.identified);
    for (int i = 10; i < p.min_samples + 10; ++i) e.update(2, draw(p, 2, speed(rng), {1.8, 5.0, 0.002}, rng));
    assert_true(o.identified);
}

// A slow drift (k 1.0 -> 1.1 over ten time constants) is no change: the estimate follows with
// the lag of exponential forgetting, k(t) within 1 % of the truth one time constant before
// (current noise 20 mA: the lag's error stays below the CUSUM's drift).
void test_estimate_follows_a_drift(void**)
{
    const Params p = shipped();
    ViscousEstimator e(p);
    std::mt19937_64 rng(13);
    for (int i = 0; i < 1000; ++i) e.update(1, draw(p, 1, speed(rng), {1.0, 5.0, 0.02}, rng));
    const int tau = int(std::lround(p.time_constant_s / p.sample_period_s)), n = 10 * tau;
    auto truth = [&](int i) { return 1.0 + 0.1 * std::min(1.0, std::max(0.0, double(i) / n)); };
    for (int i = 0; i < n; ++i) {
        e.update(1, draw(p, 1, speed(rng), {truth(i), 5.0, 0.02}, rng));
        const double k = e.estimate().joint[1].k;
        if (i > 2 * tau && std::fabs(k / truth(i - tau) - 1) > 0.01)
            fail_msg("sample %d: k %.4f, the truth one time constant before %.4f", i, k, truth(i - tau));
    }
    assert_int_equal(e.estimate().joint[1].changes, 0);
}

// Over 300 noise draws the spread of k and f_c equals the standard errors reported (ratio in
// 0.8 .. 1.25): the errors the alarms and the confidence flag rest on mean what they say.
void test_estimate_standard_errors_match_scatter(void**)
{
    const Params p = shipped();
    const int runs = 300;
    double sk = 0, sk2 = 0, sf = 0, sf2 = 0, se_k = 0, se_f = 0;
    for (int r = 0; r < runs; ++r) {
        ViscousEstimator e(p);
        std::mt19937_64 rng(uint64_t(1000 + r));
        for (int i = 0; i < 1500; ++i) e.update(1, draw(p, 1, speed(rng), {1.2, 5.0, 0.02}, rng));
        const estimate::JointEstimate& o = e.estimate().joint[1];
        sk += o.k, sk2 += o.k * o.k, sf += o.f_c_nm, sf2 += o.f_c_nm * o.f_c_nm;
        se_k += o.k_se, se_f += o.f_c_se_nm;
    }
    const double sd_k = std::sqrt(sk2 / runs - (sk / runs) * (sk / runs));
    const double sd_f = std::sqrt(sf2 / runs - (sf / runs) * (sf / runs));
    const double rk = (se_k / runs) / sd_k, rf = (se_f / runs) / sd_f;
    print_message("k: reported SE %.3g, scatter %.3g; f_c: %.3g, %.3g N m\n", se_k / runs, sd_k, se_f / runs, sd_f);
    if (rk < 0.8 || rk > 1.25 || rf < 0.8 || rf > 1.25)
        fail_msg("reported/observed standard error: k %.3f, f_c %.3f", rk, rf);
}

// Pooled k = inverse-variance mean of the identified joints; confident from min_joints on.
void test_estimate_pools_by_inverse_variance(void**)
{
    Params p = shipped();
    p.min_joints = 2;
    ViscousEstimator e(p);
    std::mt19937_64 rng(5);
    for (int i = 0; i < 600; ++i) e.update(0, draw(p, 0, speed(rng), {1.4, 5.0, 0.005}, rng));
    e.pool();
    assert_int_equal(e.estimate().joints_identified, 1);
    assert_false(e.estimate().confident); // one joint only
    for (int i = 0; i < 600; ++i) e.update(1, draw(p, 1, speed(rng), {1.4, 5.0, 0.02}, rng));
    e.pool();
    const estimate::Estimate& est = e.estimate();
    const estimate::JointEstimate &a = est.joint[0], &b = est.joint[1];
    const double wa = 1 / (a.k_se * a.k_se), wb = 1 / (b.k_se * b.k_se);
    assert_true(std::fabs(est.k - (wa * a.k + wb * b.k) / (wa + wb)) < 1e-12);
    assert_true(std::fabs(est.k_se - 1 / std::sqrt(wa + wb)) < 1e-15);
    assert_true(est.confident);
    assert_true(std::fabs(est.k - 1.4) < 0.01);
}

} // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_estimate_equals_weighted_least_squares),
        cmocka_unit_test(test_estimate_recovers_truth),
        cmocka_unit_test(test_estimate_ignores_uninformative_samples),
        cmocka_unit_test(test_estimate_follows_a_step),
        cmocka_unit_test(test_estimate_follows_a_drift),
        cmocka_unit_test(test_estimate_standard_errors_match_scatter),
        cmocka_unit_test(test_estimate_pools_by_inverse_variance),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
