/* Unit test of the plant simulator: scenario parsing edge cases, the plant's q̇_lim and
 * viscosity against doc/MODEL.md numbers worked by hand, kinematics against doc/MODEL.md §1, the motor
 * torque of doc/MODEL.md §9 in hand-checkable states, the drive sample, the profile, the bus,
 * fault counts against an independent CRC check, and determinism. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "sim.h"
#include "sim_dyn.h"
#include "sim_kin.h"
#include "sim_oil.h"
#include "sim_scenario.h"

#define N(a) (sizeof(a) / sizeof((a)[0]))
#define DEG (3.14159265358979323846 / 180.0)

static sim_scenario_t sc;
static sim_t sim;
static char err[512];

/* ---- scenario parsing ---- */

static void test_sim_scenario_errors(void **state)
{
    (void)state;
    static const struct {
        const char *text;
        int rc;
        const char *msg; /* must occur in the message */
    } cases[] = {
        {"presure 0 1\n", SIM_ERR_SYNTAX, "s.txt:1: field 'presure': unknown key"},
        {"# c\n\nduration_s\n", SIM_ERR_SYNTAX, "s.txt:3: field 'duration_s': missing"},
        {"duration_s 1 2\n", SIM_ERR_SYNTAX, "field 'duration_s': too many"},
        {"duration_s abc\n", SIM_ERR_SYNTAX, "field 'duration_s': expected a number, got 'abc'"},
        {"duration_s 1.5x\n", SIM_ERR_SYNTAX, "field 'duration_s'"},
        {"duration_s 0\n", SIM_ERR_RANGE, "field 'duration_s': 0 is outside"},
        {"duration_s nan\n", SIM_ERR_SYNTAX, "field 'duration_s'"},
        {"seed -1\n", SIM_ERR_SYNTAX, "field 'seed'"},
        {"seed 18446744073709551616\n", SIM_ERR_SYNTAX, "field 'seed'"},
        {"oil water\n", SIM_ERR_RANGE, "field 'oil': unknown oil 'water'"},
        {"sync_period_us 99\n", SIM_ERR_RANGE, "field 'sync_period_us'"},
        {"viscosity_temperature_correction yes\n", SIM_ERR_SYNTAX, "expected 'on' or 'off'"},
        {"posture_deg 0 30 -30 0 95 0\n", SIM_ERR_RANGE, "field 'q5_deg': 95 is outside [0"},
        {"posture_deg 0 30 -30 0 45\n", SIM_ERR_SYNTAX, "field 'posture_deg': missing"},
        {"pressure 5 1\npressure 5 2\n", SIM_ERR_ORDER, "s.txt:2: field 't_s': breakpoint times must increase"},
        {"pressure 1 131\n", SIM_ERR_RANGE, "field 'p_mpa'"},
        {"pressure -1 10\n", SIM_ERR_RANGE, "field 't_s'"},
        {"temperature 0 -25\n", SIM_ERR_RANGE, "field 'temp_c'"},
        {"at 1 explode\n", SIM_ERR_SYNTAX, "field 'event': unknown event 'explode'"},
        {"at\n", SIM_ERR_SYNTAX, "field 't_s'"},
        {"at x crc 0x181 1\n", SIM_ERR_SYNTAX, "field 't_s'"},
        {"at 1 crc 0x701 1\n", SIM_ERR_RANGE, "0x701 has no CRC"},
        {"at 1 drop 0x080 1\n", SIM_ERR_RANGE, "use sync_missing"},
        {"at 1 drop 0x7FF 1\n", SIM_ERR_RANGE, "not a frame of the arm's bus"},
        {"at 1 drop 0x800 1\n", SIM_ERR_RANGE, "field 'can_id'"},
        {"at 1 repeat 0x181 0\n", SIM_ERR_RANGE, "field 'count'"},
        {"at 1 repeat 0x181 -2\n", SIM_ERR_SYNTAX, "field 'count'"},
        {"at 1 repeat 0x181\n", SIM_ERR_SYNTAX, "field 'repeat': missing"},
        {"at 1 silent 7 1\n", SIM_ERR_RANGE, "field 'node': 7 is not a node"},
        {"at 1 silent 16 0\n", SIM_ERR_RANGE, "field 'duration_s'"},
        {"at 1 encoder_fault 0 1\n", SIM_ERR_RANGE, "field 'joint'"},
        {"at 1 pressure_fault medium 1\n", SIM_ERR_SYNTAX, "field 'band': expected 'low' or 'high'"},
        {"at 1 sync_missing 1 2\n", SIM_ERR_SYNTAX, "field 'sync_missing': too many"},
        {"at 1 fast_test 2 2\n", SIM_ERR_RANGE, "field 'slot_s': must be longer than dash_s"},
        {"at 1 dash 0 0 0 1\n", SIM_ERR_RANGE, "field 'dx'"},
        {"at 1 move 0 30 -30 0 45 0 1.5\n", SIM_ERR_RANGE, "field 'speed_fraction'"},
        {"at 1 move 0 30 -95 0 45 0\n", SIM_ERR_RANGE, "field 'q3_deg'"},
        /* the bus protocol: crc/drop/repeat name dexmon frames, wherever the key stands */
        {"protocol ethercat\n", SIM_ERR_RANGE, "s.txt:1: field 'protocol': unknown protocol 'ethercat'"},
        {"at 1 crc 0x181 1\nprotocol canopen\n", SIM_ERR_RANGE,
         "s.txt:1: field 'can_id': crc names a frame of the dexmon protocol; not with protocol canopen"},
        {"protocol vendor\n\nat 1 drop 0x181 1\n", SIM_ERR_RANGE, "s.txt:3: field 'can_id': drop names"},
        /* the plant's truth */
        {"viscosity_factor 0\n", SIM_ERR_RANGE, "s.txt:1: field 'viscosity_factor': 0 is outside [0.1, 10]"},
        {"\nviscosity_factor 1.4x\n", SIM_ERR_SYNTAX, "s.txt:2: field 'viscosity_factor': expected a number"},
        {"viscosity_factor\n", SIM_ERR_SYNTAX, "s.txt:1: field 'viscosity_factor': missing"},
        {"seal_friction_nm 5 5 5 2 2\n", SIM_ERR_SYNTAX, "s.txt:1: field 'seal_friction_nm': missing"},
        {"seal_friction_nm 5 5 5 2 2 1 1\n", SIM_ERR_SYNTAX, "field 'seal_friction_nm': too many"},
        {"seal_friction_nm 5 5 5 2 2 -1\n", SIM_ERR_RANGE, "s.txt:1: field 'f6': -1 is outside [0, 100]"},
        {"seal_friction_nm 5 x 5 2 2 1\n", SIM_ERR_SYNTAX, "field 'f2': expected a number, got 'x'"},
        {"current_noise_a 1.5\n", SIM_ERR_RANGE, "s.txt:1: field 'current_noise_a': 1.5 is outside [0, 1]"},
        {"current_noise_a -0.001\n", SIM_ERR_RANGE, "field 'current_noise_a'"},
        {"torque_constant_scale 0.4\n", SIM_ERR_RANGE, "field 'torque_constant_scale': 0.4 is outside [0.5, 2]"},
        {"torque_constant_scale 1 2\n", SIM_ERR_SYNTAX, "field 'torque_constant_scale': too many"},
        {"at 3 viscosity_factor\n", SIM_ERR_SYNTAX, "s.txt:1: field 'viscosity_factor': missing"},
        {"at 3 viscosity_factor 11\n", SIM_ERR_RANGE, "s.txt:1: field 'factor': 11 is outside [0.1, 10]"},
        {"at 3 viscosity_factor 1 2\n", SIM_ERR_SYNTAX, "field 'viscosity_factor': too many"},
        {"at 3 viscosity_factor cold\n", SIM_ERR_SYNTAX, "field 'factor': expected a number, got 'cold'"},
    };
    for (size_t i = 0; i < N(cases); i++) {
        err[0] = '\0';
        int rc = sim_scenario_parse(&sc, cases[i].text, "s.txt", err, sizeof err);
        if (rc != cases[i].rc || !strstr(err, cases[i].msg))
            fail_msg("case %zu '%s': rc %d, message '%s' (want %d, '%s')", i, cases[i].text, rc, err, cases[i].rc,
                     cases[i].msg);
    }
}

static void test_sim_scenario_values(void **state)
{
    (void)state;
    const char *text = "# header comment\r\n"
                       "duration_s 12.5   # trailing comment\r\n"
                       "\n"
                       "seed 18446744073709551615\n"
                       "oil synthetic\n"
                       "sync_period_us 500\n"
                       "bitrate_bps 4000000\n"
                       "viscosity_temperature_correction on\n"
                       "pressure 0 0.01\n"
                       "pressure 10 45\n"
                       "at 3 sync_missing 0.0000004\n" /* rounds to 0 us -> out of range */
        ;
    assert_int_equal(sim_scenario_parse(&sc, text, "v.txt", err, sizeof err), SIM_ERR_RANGE);
    assert_non_null(strstr(err, "v.txt:11:"));

    text = "duration_s 12.5\nseed 18446744073709551615\noil synthetic\n"
           "pressure 0 0.01\npressure 10 45\n"
           "at 7 drop 386 2\n"          /* decimal id = 0x182 */
           "at 2.0000004 crc 0x190 1\n" /* microsecond rounding */
           "at 7 repeat 0x705 1\n"      /* equal time: after the drop (file order) */
           "at 1 fast_test\n"
           "at 0 pressure_fault high 0.5\n";
    assert_int_equal(sim_scenario_parse(&sc, text, "v.txt", err, sizeof err), SIM_OK);
    assert_int_equal(sc.duration_us, 12500000);
    assert_true(sc.seed == UINT64_MAX);
    assert_int_equal(sc.oil, SIM_OIL_SYNTHETIC);
    assert_int_equal(sc.sync_period_us, 2000); /* defaults kept */
    assert_int_equal(sc.n_pressure, 2);
    assert_true(sc.pressure[1].value == 45e6);
    assert_int_equal(sc.n_events, 5);
    static const struct {
        sim_event_kind_t kind;
        int64_t t_us;
    } order[] = {
        {SIM_EV_PRESSURE_FAULT, 0}, {SIM_EV_FAST_TEST, 1000000}, {SIM_EV_CRC, 2000000},
        {SIM_EV_DROP, 7000000},     {SIM_EV_REPEAT, 7000000},
    };
    for (size_t i = 0; i < N(order); i++) {
        assert_int_equal(sc.events[i].kind, order[i].kind);
        assert_int_equal(sc.events[i].t_us, order[i].t_us);
    }
    assert_int_equal(sc.events[3].can_id, 0x182);
    assert_int_equal(sc.events[1].dash_us, 1000000); /* fast_test defaults */
    assert_int_equal(sc.events[1].duration_us, 3000000);
    assert_int_equal(sc.events[0].high, 1);

    /* empty text: all defaults */
    assert_int_equal(sim_scenario_parse(&sc, "", "e.txt", err, sizeof err), SIM_OK);
    assert_int_equal(sc.duration_us, 10000000);
    assert_int_equal(sc.oil, SIM_OIL_HYDRAULIC_22);
    assert_true(sc.posture_deg[1] == 30.0 && sc.posture_deg[2] == -30.0 && sc.posture_deg[4] == 45.0);

    /* the plant's truth: defaults, then every key and a step (events in any order) */
    assert_true(sc.viscosity_factor == 1.0 && sc.torque_constant_scale == 1.0);
    assert_true(sc.current_noise_a == SIM_CURRENT_NOISE_DEFAULT_A);
    static const double fc_default[SIM_JOINTS] = {5, 5, 5, 2, 2, 1};
    assert_memory_equal(sc.seal_friction_nm, fc_default, sizeof fc_default);
    text = "viscosity_factor 1.4\nseal_friction_nm 5 10 5 2 2 0.5\ncurrent_noise_a 0\n"
           "torque_constant_scale 0.9\nat 70 viscosity_factor 1.8\nat 20.5 viscosity_factor 0.5\n";
    assert_int_equal(sim_scenario_parse(&sc, text, "t.txt", err, sizeof err), SIM_OK);
    assert_true(sc.viscosity_factor == 1.4 && sc.current_noise_a == 0.0 && sc.torque_constant_scale == 0.9);
    assert_true(sc.seal_friction_nm[1] == 10.0 && sc.seal_friction_nm[5] == 0.5 && sc.seal_friction_nm[0] == 5.0);
    assert_int_equal(sc.n_events, 2);
    assert_int_equal(sc.events[0].kind, SIM_EV_VISCOSITY_FACTOR);
    assert_int_equal(sc.events[0].line, 6);
    static const struct {
        int64_t t_us;
        double factor;
    } steps[] = {{0, 1.4}, {20499999, 1.4}, {20500000, 0.5}, {69999999, 0.5}, {70000000, 1.8}, {900000000, 1.8}};
    for (size_t i = 0; i < N(steps); i++)
        if (sim_viscosity_factor_at(&sc, steps[i].t_us) != steps[i].factor)
            fail_msg("step %zu: factor %g at %lld us, want %g", i, sim_viscosity_factor_at(&sc, steps[i].t_us),
                     (long long)steps[i].t_us, steps[i].factor);

    /* a missing file names itself */
    assert_int_equal(sim_scenario_load(&sc, "/nonexistent/x.scenario", err, sizeof err), SIM_ERR_IO);
    assert_non_null(strstr(err, "/nonexistent/x.scenario: cannot open"));
}

static void test_sim_profile(void **state)
{
    (void)state;
    const sim_point_t p[] = {{1000000, 10.0}, {3000000, 30.0}, {5000000, 30.0}};
    static const struct {
        int64_t t_us;
        double v;
    } cases[] = {
        {0, 10.0}, {1000000, 10.0}, {2000000, 20.0}, {2500000, 25.0}, {3000000, 30.0}, {4000000, 30.0}, {9000000, 30.0},
    };
    for (size_t i = 0; i < N(cases); i++)
        assert_true(fabs(sim_profile_at(p, 3, cases[i].t_us, -1) - cases[i].v) < 1e-12);
    assert_true(sim_profile_at(p, 0, 0, 2.0) == 2.0);
}

/* ---- the plant against doc/MODEL.md, worked by hand ---- */

static void test_sim_viscosity(void **state)
{
    (void)state;
    /* nu in cSt: Table 3 points; 57.5 MPa is midway in ln nu: sqrt(496*857) = 651.975;
     * 130 MPa extends the last segment: 2250 * (2250/857)^(20/40) = 3645.73; below 0 clamps. */
    static const struct {
        sim_oil_t oil;
        double p_mpa, nu_cst;
    } cases[] = {
        {SIM_OIL_HYDRAULIC_22, 0, 157},
        {SIM_OIL_HYDRAULIC_22, 45, 496},
        {SIM_OIL_HYDRAULIC_22, 70, 857},
        {SIM_OIL_HYDRAULIC_22, 110, 2250},
        {SIM_OIL_HYDRAULIC_22, 57.5, 651.975},
        {SIM_OIL_HYDRAULIC_22, 130, 3645.73},
        {SIM_OIL_HYDRAULIC_22, -5, 157},
        {SIM_OIL_HYDRAULIC_10, 110, 270},
        {SIM_OIL_SYNTHETIC, 45, 7},
        {SIM_OIL_NONE, 60, 0},
    };
    for (size_t i = 0; i < N(cases); i++) {
        double nu = sim_oil_nu_m2_s(cases[i].oil, cases[i].p_mpa * 1e6, 2.0, 0) * 1e6;
        if (fabs(nu - cases[i].nu_cst) > 1e-5 * (cases[i].nu_cst + 1))
            fail_msg("case %zu: nu %.6f cSt, want %.6f", i, nu, cases[i].nu_cst);
    }
    /* temperature correction: 12 degC above T_ref, beta 0.035 -> exp(-0.42) = 0.657047 */
    double r =
        sim_oil_nu_m2_s(SIM_OIL_HYDRAULIC_22, 45e6, 14.0, 1) / sim_oil_nu_m2_s(SIM_OIL_HYDRAULIC_22, 45e6, 14.0, 0);
    assert_true(fabs(r - 0.657047) < 1e-6);
    /* dynamic viscosity of 22# at 110 MPa: 870 * 2250e-6 = 1.9575 Pa s */
    assert_true(fabs(sim_oil_mu_pa_s(SIM_OIL_HYDRAULIC_22, 110e6, 2.0, 0) - 1.9575) < 1e-9);
}

static void test_sim_qd_lim(void **state)
{
    (void)state;
    /* By hand from doc/MODEL.md §5. 22# at 0 MPa, joint 1: mu = 0.13659, b = 0.12 mu = 0.0163908,
     * omega0 = 1.15*160*0.37 = 68.08, omega_ss = 3/(3/68.08 + 0.0163908) = 49.6224,
     * /160 = 0.310140. At 110 MPa: mu = 1.9575, b = 0.2349, omega_ss = 3/(0.0440658 + 0.2349)
     * = 10.7540, /160 = 0.0672125. Joint 6: omega0 = 1.15*100*0.70 = 80.5,
     * 0.8/(0.8/80.5 + 0.2349) = 3.26747, /100 = 0.0326747. Joint 2 at 57.5 MPa:
     * mu = 870*651.975e-6 = 0.567219, b = 0.0680662, 6/(6/68.08 + 0.0680662) = 38.4128,
     * /160 = 0.240080. Synthetic at 110 MPa, joint 4: b = 0.12*820*20e-6 = 0.001968,
     * 1.5/(1.5/63.25 + 0.001968) = 58.4 -> 0.584 > rated: 0.55. No oil: rated. */
    static const struct {
        sim_oil_t oil;
        double p_mpa;
        int joint;
        double lim;
    } cases[] = {
        {SIM_OIL_HYDRAULIC_22, 0, 1, 0.310140},
        {SIM_OIL_HYDRAULIC_22, 110, 1, 0.0672125},
        {SIM_OIL_HYDRAULIC_22, 110, 6, 0.0326747},
        {SIM_OIL_HYDRAULIC_22, 57.5, 2, 0.240080},
        {SIM_OIL_SYNTHETIC, 110, 4, 0.55},
        {SIM_OIL_NONE, 110, 1, 0.37},
        {SIM_OIL_NONE, 0, 6, 0.70},
    };
    for (size_t i = 0; i < N(cases); i++) {
        double lim[SIM_JOINTS];
        sim_qd_lim_all(cases[i].oil, cases[i].p_mpa * 1e6, 2.0, 0, lim);
        double got = lim[cases[i].joint - 1];
        if (fabs(got - cases[i].lim) > 2e-6) fail_msg("case %zu: q̇_lim %.7f, want %.7f", i, got, cases[i].lim);
    }
}

static void test_sim_kinematics(void **state)
{
    (void)state;
    const double q0[SIM_JOINTS] = {0};
    double p[3];
    sim_kin_tool_m(q0, p);
    /* doc/MODEL.md §1 check value */
    assert_true(fabs(p[0] - 0.9658) < 1e-4 && fabs(p[1] + 0.1382) < 1e-4 && fabs(p[2] + 0.6822) < 1e-4);
    /* a fast direction moves the tool along the direction, the worst joint at its limit */
    const double q[SIM_JOINTS] = {0, 30 * DEG, -30 * DEG, 0, 45 * DEG, 0};
    double lim[SIM_JOINTS], qd[SIM_JOINTS], jv[3][SIM_JOINTS];
    sim_qd_lim_all(SIM_OIL_HYDRAULIC_22, 70e6, 2.0, 0, lim);
    sim_kin_jacobian(q, jv);
    static const double dirs[][3] = {{1, 0, 0}, {0, -1, 0}, {0, 0, 2}, {1, 1, 1}};
    for (size_t d = 0; d < N(dirs); d++) {
        assert_int_equal(sim_kin_fast_direction(q, dirs[d], lim, qd), 0);
        double v[3] = {0, 0, 0}, worst = 0, vn = 0, dn = 0, dot = 0;
        for (int k = 0; k < 3; k++) {
            for (int j = 0; j < SIM_JOINTS; j++) v[k] += jv[k][j] * qd[j];
            vn += v[k] * v[k];
            dn += dirs[d][k] * dirs[d][k];
            dot += v[k] * dirs[d][k];
        }
        for (int j = 0; j < SIM_JOINTS; j++) worst = fmax(worst, fabs(qd[j]) / lim[j]);
        assert_true(fabs(worst - 1.0) < 1e-12);
        assert_true(dot / sqrt(vn * dn) > 1.0 - 1e-9); /* parallel, same sense */
    }
}

/* ---- the drive: doc/MODEL.md §9 motor torque and the sample ---- */

static void test_sim_motor_torque(void **state)
{
    (void)state;
    /* By hand. At rest in still water only gravity and buoyancy load the joints: each link
     * weighs w_i = (m_i - ρ_w V_i) g = 97.119, 86.08275, 57.879, 62.661375, 43.777125, 38.7495 N
     * at its segment midpoint. At q = 0 the DH chain puts the midpoints at x = 0.0652, 0.4513,
     * 0.8823, 1.00315, 0.98985, 0.9658 m, joints 2, 3, 5 (axes along -y) at x = 0.1304, 0.7722,
     * 1.0139 m; joints 1, 4, 6 have vertical axes (no torque). About a -y axis at x_o the load
     * w at x gives τ = w (x - x_o):
     *   τ_2 = 86.08275*0.3209 + 57.879*0.7519 + 62.661375*0.87275 + 43.777125*0.85945
     *       + 38.7495*0.8354 = 195.82647199 N·m, /(160*0.75) = 1.63188727 N·m at the motor;
     *   τ_3 = 57.879*0.1101 + 62.661375*0.23095 + 43.777125*0.21765 + 38.7495*0.1936
     *       = 37.87411691 N·m -> 0.31561764 N·m;
     *   τ_5 = 43.777125*(-0.02405) + 38.7495*(-0.0481) = -2.91669081 N·m -> -0.03888921 N·m.
     * At rest sign(q̇) = 0 and q̇ = 0: no friction, no viscous torque, whatever the oil.
     * Joint 6 turning alone at 0.1 rad/s (q_typ): link 6's centre is on its axis and its segment
     * points do not move, so τ_6 = 0 and τ_M,6 = f_c,6/(I η) + c_v μ I q̇ = 1/75 + 0.12 μ 100 0.1;
     * 22# at 45 MPa: μ = 870*496e-6 = 0.43152 Pa s -> 0.53115733 N·m; twice the viscosity
     * (factor 2) -> 1.04898133; seal friction 3 N·m -> 3/75 + 0.517824 = 0.557824. */
    static const struct {
        double q_deg[SIM_JOINTS], qd_rad_s[SIM_JOINTS];
        double mu_pa_s, fc6_nm;
        int joint;
        double tau_nm, tau_motor_nm;
    } cases[] = {
        {{0, 0, 0, 0, 0, 0}, {0}, 0.43152, 1, 2, 195.8264719875, 1.6318872665625},
        {{0, 0, 0, 0, 0, 0}, {0}, 0.43152, 1, 3, 37.8741169125, 0.3156176409375},
        {{0, 0, 0, 0, 0, 0}, {0}, 1.9575, 1, 5, -2.91669080625, -0.03888921075},
        {{0, 0, 0, 0, 0, 0}, {0}, 0.0, 1, 1, 0.0, 0.0},
        {{0, 0, 0, 0, 0, 0}, {0}, 0.0, 1, 4, 0.0, 0.0},
        {{0, 30, -30, 0, 45, 0}, {0, 0, 0, 0, 0, 0.1}, 0.43152, 1, 6, 0.0, 0.531157333333333},
        {{0, 30, -30, 0, 45, 0}, {0, 0, 0, 0, 0, 0.1}, 0.86304, 1, 6, 0.0, 1.048981333333333},
        {{0, 30, -30, 0, 45, 0}, {0, 0, 0, 0, 0, 0.1}, 0.43152, 3, 6, 0.0, 0.557824},
        {{0, 30, -30, 0, 45, 0}, {0, 0, 0, 0, 0, -0.1}, 0.43152, 1, 6, 0.0, -0.531157333333333},
    };
    for (size_t i = 0; i < N(cases); i++) {
        double q[SIM_JOINTS], qdd[SIM_JOINTS] = {0}, tau[SIM_JOINTS], tau_m[SIM_JOINTS];
        double fc[SIM_JOINTS] = {5, 5, 5, 2, 2, cases[i].fc6_nm};
        for (int j = 0; j < SIM_JOINTS; j++) q[j] = cases[i].q_deg[j] * DEG;
        sim_dyn_joint_torque_nm(q, cases[i].qd_rad_s, qdd, tau);
        sim_dyn_motor_torque_nm(q, cases[i].qd_rad_s, qdd, cases[i].mu_pa_s, fc, tau_m);
        int j = cases[i].joint - 1;
        if (fabs(tau[j] - cases[i].tau_nm) > 1e-9 * (1 + fabs(cases[i].tau_nm)) ||
            fabs(tau_m[j] - cases[i].tau_motor_nm) > 1e-12 * (1 + fabs(cases[i].tau_motor_nm)))
            fail_msg("case %zu joint %d: τ %.12g τ_M %.12g, want %.12g %.12g", i, j + 1, tau[j], tau_m[j],
                     cases[i].tau_nm, cases[i].tau_motor_nm);
    }
}

static void test_sim_drive_sample(void **state)
{
    (void)state;
    /* At rest at q = 0 with K_t scaled by 2: i_2 = 1.6318872665625 / (2 * 0.6) = 1.3599060555 A
     * (test_sim_motor_torque); the winding heats toward 2 °C + 2 K/W * 0.5 Ω * i² over the time
     * since the last sample with the 60 s time constant. */
    const char *text = "posture_deg 0 0 0 0 0 0\ntorque_constant_scale 2\npressure 0 45\nviscosity_factor 2\n"
                       "at 1 viscosity_factor 0.5\n";
    assert_int_equal(sim_scenario_parse(&sc, text, "d.txt", err, sizeof err), SIM_OK);
    static sim_plant_t pl;
    sim_plant_init(&pl, &sc);
    assert_true(fabs(sim_plant_torque_constant_nm_a(&sc, 1) - 1.2) < 1e-15);
    sim_plant_step(&pl, 30000000);
    sim_plant_sample(&pl, 30000050);
    double i2 = 1.6318872665625 / 1.2;
    assert_true(fabs(pl.current_a[1] - i2) < 1e-9);
    double t_ss = 2.0 + 2.0 * 0.5 * i2 * i2;
    assert_true(fabs(pl.winding_temp_c[1] - (t_ss + (2.0 - t_ss) * exp(-30.00005 / 60.0))) < 1e-9);
    assert_true(fabs(pl.max_current_a[1] - i2) < 1e-9);
    /* the true viscosity (factor 0.5 from 1 s) sets q̇_lim: 22# at 45 MPa, μ = 0.5 * 0.43152 */
    assert_true(pl.viscosity_factor == 0.5);
    assert_true(fabs(pl.mu_pa_s - 0.21576) < 1e-12);
    for (int j = 0; j < SIM_JOINTS; j++) assert_true(pl.qd_lim_rad_s[j] == sim_qd_lim_rad_s(j, pl.mu_pa_s));
    sim_plant_init(&pl, &sc); /* before the step: factor 2 */
    assert_true(fabs(pl.mu_pa_s - 0.86304) < 1e-12);
}

/* ---- running the simulator ---- */

typedef struct {
    uint64_t hash; /* FNV-1a of the candump text */
    uint64_t frames;
    uint64_t bad_crc[0x800];
    uint64_t by_id[0x800];
} digest_t;
static digest_t d1, d2;

static int digest_emit(void *ctx, int64_t t_us, const sim_frame_t *frame)
{
    digest_t *d = ctx;
    char line[64];
    int n = sim_format_candump(line, SIM_LOG_EPOCH_US, t_us, "can0", frame);
    for (int i = 0; i < n; i++) d->hash = (d->hash ^ (uint8_t)line[i]) * 0x100000001B3ull;
    d->frames++;
    if (frame->ext) return 0;
    d->by_id[frame->id]++;
    dxm_frame_t f;
    assert_int_equal(sim_frame_to_dxm(frame, &f), 0);
    if (dxm_kind_protected(dxm_classify(f.id).kind) && f.data[7] != dxm_frame_crc(&f)) d->bad_crc[f.id]++;
    return 0;
}

static void run_digest(const char *text, digest_t *d, uint64_t seed_override)
{
    assert_int_equal(sim_scenario_parse(&sc, text, "run.txt", err, sizeof err), SIM_OK);
    if (seed_override) sc.seed = seed_override;
    memset(d, 0, sizeof *d);
    d->hash = 0xCBF29CE484222325ull;
    assert_int_equal(sim_run(&sim, &sc, digest_emit, d), SIM_OK);
}

static const char *const run_text = "duration_s 3\nseed 11\npressure 0 0.01\npressure 1 45\n"
                                    "at 0.5 dash 1 0 0 0.5\nat 1.2 move 10 40 -20 5 50 10\n"
                                    "at 0.3 crc 0x181 3\nat 0.4 crc 0x190 2\nat 0.6 drop 0x282 1\n"
                                    "at 0.7 repeat 0x185 2\n";

static void test_sim_determinism(void **state)
{
    (void)state;
    run_digest(run_text, &d1, 0);
    run_digest(run_text, &d2, 0);
    assert_true(d1.hash == d2.hash);
    assert_true(d1.frames == d2.frames);
    run_digest(run_text, &d2, 12);
    assert_true(d1.hash != d2.hash); /* the seed matters */
    assert_true(d1.frames == d2.frames);
}

static void test_sim_faults_counted(void **state)
{
    (void)state;
    run_digest(run_text, &d1, 0);
    /* wrong CRCs seen by an independent check of the emitted frames == injected */
    assert_int_equal(d1.bad_crc[0x181], 3);
    assert_int_equal(d1.bad_crc[0x190], 2);
    uint64_t others = 0;
    for (int id = 0; id < 0x800; id++) others += (id == 0x181 || id == 0x190) ? 0 : d1.bad_crc[id];
    assert_int_equal(others, 0);
    /* 3 s, SYNC every 2 ms from 2 ms: 1499 SYNCs (the last at 2.998 s) and as many JOINT_STATE
     * (the frames of the SYNC at 2.998 s all end before 3 s); repeats add, drops remove */
    assert_int_equal(d1.by_id[0x080], 1499);
    assert_int_equal(d1.by_id[0x181], 1499);
    assert_int_equal(d1.by_id[0x185], 1499 + 2);
    assert_int_equal(d1.by_id[0x281], 149);
    assert_int_equal(d1.by_id[0x282], 149 - 1);
    assert_int_equal(d1.by_id[0x190], 150); /* every 20 ms from t = 0 */
    assert_int_equal(d1.by_id[0x701], 3);   /* boot-up at 0, then 1 s, 2 s */
    assert_int_equal(sim.result[0].applied, 3);
    assert_int_equal(sim.node_errors, 0);
    /* the plant never exceeded the viscosity-limited joint speed, and the dash reached it */
    assert_true(sim.max_speed_ratio <= 1.0 + 1e-12);
    assert_true(sim.max_speed_ratio > 0.999);
}

static void test_sim_bus_timing(void **state)
{
    (void)state;
    /* a data frame takes 47 + 8 dlc bits plus at most (34 + 8 dlc - 1) / 4 stuff bits; an
     * extended one 67 + 8 dlc plus at most (54 + 8 dlc - 1) / 4 */
    static const sim_frame_t frames[] = {
        {0x080, 1, {0x01}, 0},
        {0x000, 8, {0}, 0},
        {0x7FF, 8, {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF}, 0},
        {0x181, 8, {0x00, 0x00, 0x04, 0x00, 0x39, 0x30, 0x23, 0xC9}, 0},
        {0x700, 0, {0}, 0},
        {0x1C0AF001, 1, {0x01}, 1},
        {0x00000000, 8, {0}, 1},
        {0x1FFFFFFF, 8, {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF}, 1},
    };
    for (size_t i = 0; i < N(frames); i++) {
        int bits = sim_bus_frame_bits(&frames[i]);
        int base = frames[i].ext ? 67 : 47, stuffable = frames[i].ext ? 54 : 34;
        int lo = base + 8 * frames[i].dlc, hi = lo + (stuffable + 8 * frames[i].dlc - 1) / 4;
        if (bits < lo || bits > hi) fail_msg("frame %zu: %d bits, want %d..%d", i, bits, lo, hi);
    }
    assert_true(sim_bus_frame_bits(&frames[6]) > 67 + 64 + 15);
    /* all-zero and all-one payloads are stuffed hardest: more bits than a mixed one */
    assert_true(sim_bus_frame_bits(&frames[1]) > 47 + 64 + 10);
    /* arbitration: the lowest id among the queue heads goes first */
    sim_bus_t bus;
    sim_bus_init(&bus, 1000000);
    /* an extended id competes with its 11 base bits (0x1C0A1001 >> 18 = 0x702) and loses to a
     * standard frame with the same base (RTR 0 against SRR 1) */
    sim_frame_t a = {0x700, 1, {5}, 0}, b = {0x181, 8, {0}, 0}, c = {0x080, 1, {1}, 0}, out;
    sim_frame_t e = {0x1C0A1001, 8, {0}, 1}, f = {0x702, 1, {0}, 0}, g = {0x703, 1, {0}, 0};
    const sim_frame_t *queued[] = {&a, &b, &c, &e, &f, &g};
    static const int station[] = {3, 1, 0, 2, 4, 5};
    for (size_t i = 0; i < N(queued); i++) assert_int_equal(sim_bus_queue(&bus, station[i], queued[i], 0), 0);
    const sim_frame_t *want[] = {&c, &b, &a, &f, &e, &g};
    int64_t t = 0;
    for (size_t i = 0; i < N(want); i++) {
        assert_true(sim_bus_pending(&bus));
        sim_bus_begin(&bus, t);
        assert_true(bus.end_us - t == sim_bus_frame_bits(want[i])); /* 1 us a bit */
        t = bus.end_us;
        sim_bus_complete(&bus, &out);
        assert_true(out.id == want[i]->id && out.ext == want[i]->ext);
    }
    assert_false(sim_bus_pending(&bus));
    /* a full queue refuses */
    for (int i = 0; i < SIM_BUS_QUEUE; i++) assert_int_equal(sim_bus_queue(&bus, 2, &b, 0), 0);
    assert_int_equal(sim_bus_queue(&bus, 2, &b, 0), SIM_ERR_BUS);
}

static void test_sim_fast_sync(void **state)
{
    (void)state;
    /* 2 kHz SYNC overloads a 1 Mbit/s bus (7 frames of ~120 us every 500 us): refused */
    assert_int_equal(sim_scenario_parse(&sc, "duration_s 0.5\nsync_period_us 500\n", "f.txt", err, sizeof err), 0);
    assert_int_equal(sim_run(&sim, &sc, NULL, NULL), SIM_ERR_BUS);
    /* at 4 Mbit/s it fits: SYNC at 0.5, 1.0, .. 499.5 ms = 999 of them */
    assert_int_equal(
        sim_scenario_parse(&sc, "duration_s 0.5\nsync_period_us 500\nbitrate_bps 4000000\n", "f.txt", err, sizeof err),
        0);
    memset(&d1, 0, sizeof d1);
    assert_int_equal(sim_run(&sim, &sc, digest_emit, &d1), SIM_OK);
    assert_int_equal(d1.by_id[0x080], 999);
    assert_int_equal(d1.by_id[0x186], 999);
}

/* ---- bus protocols ---- */

typedef struct {
    const char *in;   /* dexmon frame, id#hex */
    const char *want; /* the protocol's frames, space-separated id#hex (8-digit id: extended) */
} proto_case_t;

static void parse_frame(const char *text, sim_frame_t *f)
{
    memset(f, 0, sizeof *f);
    const char *hash = strchr(text, '#');
    assert_non_null(hash);
    f->ext = hash - text == 8;
    f->id = (uint32_t)strtoul(text, NULL, 16);
    for (const char *p = hash + 1; p[0] && p[0] != ' ' && p[1]; p += 2) {
        unsigned byte;
        assert_int_equal(sscanf(p, "%2x", &byte), 1);
        f->data[f->dlc++] = (uint8_t)byte;
    }
}

/* Feed the frames one after the other through one translation state; each gives `want`. */
static void check_proto(sim_proto_t proto, const proto_case_t *cases, size_t n)
{
    sim_proto_state_t st;
    memset(&st, 0, sizeof st);
    for (size_t i = 0; i < n; i++) {
        sim_frame_t in, out[SIM_PROTO_MAX_OUT];
        parse_frame(cases[i].in, &in);
        dxm_frame_t dx;
        assert_int_equal(sim_frame_to_dxm(&in, &dx), 0);
        if (dxm_kind_protected(dxm_classify(dx.id).kind)) dxm_frame_seal(&dx);
        int got = sim_proto_translate(proto, &st, &dx, out);
        char text[256] = "", line[64];
        for (int k = 0; k < got; k++) {
            int len = sim_format_candump(line, 0, 0, "x", &out[k]);
            line[len - 1] = '\0';
            snprintf(text + strlen(text), sizeof text - strlen(text), "%s%s", k ? " " : "", strstr(line, "x ") + 2);
        }
        if (strcmp(text, cases[i].want) != 0)
            fail_msg("%s %s: got '%s', want '%s'", sim_proto_name(proto), cases[i].in, text, cases[i].want);
    }
}

static void test_sim_proto_canopen(void **state)
{
    (void)state;
    /* worked by hand (README.md "Bus protocols"): joint 1 at 262144 counts (pi/2) and 0.5 rad/s
     * (5000 = 0x1388): 0x6064 = 262144 * 160 = 41943040 = 0x02800000 increments, 0x606C =
     * 0.5 * 160 * 2^20 / 2pi = 13350884.3 -> 13350884 = 0x00CBB7E4 inc/s; the statusword walks
     * switch on disabled 0x0250, ready 0x0231, switched on 0x0233 to operation enabled 0x0237.
     * An encoder fault: EMCY 0x7305 (register 0x21, joint 1, SYNC counter 7) and FAULT 0x0218,
     * then error reset 0x0000 and switch on disabled again. JOINT_MOTOR 1234 mA: 1234 / 5 A =
     * 246.8 -> 247 per mille (0x00F7), torque 0.3 N m/A * 1.234 A / 1.5 N m -> 247 too. PRESSURE
     * 100000 kPa, 46.00 degC: 0x9130.1 = 100000 (0.01 bar), .2 = 46000 (0.001 degC). */
    static const proto_case_t cases[] = {
        {"080#07", "080#07"},
        {"181#0000040088132000", "181#500200008002 381#E4B7CB00"},
        {"181#0000040088132100", "181#310200008002 381#E4B7CB00"},
        {"181#0000040088132200", "181#330200008002 381#E4B7CB00"},
        {"181#0000040088132300", "181#370200008002 381#E4B7CB00"},
        {"181#0000040088133400", "081#0573210107000000 181#180200008002 381#E4B7CB00"},
        {"181#0000040088132500", "081#0000000107000000 181#500200008002 381#E4B7CB00"},
        {"281#D2047B00C5010500", "281#F700F700"},
        {"190#A0860100F8110700", "190#A0860100B0B30000 290#0000"},
        {"701#05", "701#05"},
        {"7FF#00", ""},
    };
    check_proto(SIM_PROTO_CANOPEN, cases, N(cases));
    assert_int_equal(sim_co_gear_ratio(3), 100);
    assert_int_equal(sim_co_rated_torque_mnm(1), 3000); /* 6 N m / 10 A * 5 A */
}

static void test_sim_proto_vendor(void **state)
{
    (void)state;
    /* worked by hand: 90 deg = float 0x42B40000; 0.5 rad/s = 28.648 deg/s / 0.002 = 14323.9 ->
     * 14324 = 0x37F4; byte 6 ACTIVE (2) << 4; byte 7 counter << 4 | XOR of the 15 nibbles
     * before (4 ^ 2 ^ B ^ 4 ^ 3 ^ 7 ^ F ^ 4 ^ 2 = 4; counter 1: 5). Encoder fault:
     * FAULT (3) << 4 | enc_fault 0x08 (checksum 6 ^ 3 ^ 8 ^ 2 = F). JOINT_MOTOR 1234 mA = 2468 half-mA (0x09A4), torque
     * 0.3702 N m (float 0x3EBD8ADB), 45.3 degC + 50 -> 95 (0x5F). PRESSURE 100000 kPa: page 1
     * 100000 + 101.325 -> 100101 = 0x018705; 46.00 degC: page 2 4600 + 27315 = 31915 = 0x7CAB. */
    static const proto_case_t cases[] = {
        {"080#07", "080#07"},
        {"181#0000040088132000", "1C0A1001#42B4000037F42004"},
        {"181#0000040088132100", "1C0A1001#42B4000037F42015"},
        {"181#0000040088133400", "1C0A1001#42B4000037F4382F"},
        {"281#D2047B00C5010500", "4A1#A409DB8ABD3E5F"},
        {"190#A0860100F8110700", "5F0#0101870500000000 5F0#027CAB0000000000"},
        {"701#00", "1C0AF001#00"},
        {"710#05", "1C0AF010#01"},
    };
    check_proto(SIM_PROTO_VENDOR, cases, N(cases));
}

/* The same scenario in the three protocols: the same plant (its largest currents), the same
 * SYNCs; per SYNC a TPDO1 and TPDO3 (canopen) or a JNTn_STATE (vendor) from every joint. */
static void test_sim_proto_run(void **state)
{
    (void)state;
    static const char *const text = "duration_s 3\nseed 11\npressure 0 0.01\npressure 1 45\n"
                                    "at 0.5 dash 1 0 0 0.5\nat 1.2 move 10 40 -20 5 50 10\n";
    double max_current[SIM_PROTO_COUNT][SIM_JOINTS];
    for (int p = 0; p < SIM_PROTO_COUNT; p++) {
        assert_int_equal(sim_scenario_parse(&sc, text, "run.txt", err, sizeof err), SIM_OK);
        sc.protocol = (sim_proto_t)p;
        memset(&d1, 0, sizeof d1);
        assert_int_equal(sim_run(&sim, &sc, digest_emit, &d1), SIM_OK);
        memcpy(max_current[p], sim.plant.max_current_a, sizeof max_current[p]);
        assert_int_equal(d1.by_id[0x080], 1499);
        if (p == SIM_PROTO_CANOPEN) {
            assert_int_equal(d1.by_id[0x181], 1499);
            assert_int_equal(d1.by_id[0x386], 1499);
            assert_int_equal(d1.by_id[0x283], 149);
            assert_int_equal(d1.by_id[0x290], 150);
        } else if (p == SIM_PROTO_VENDOR) {
            assert_int_equal(sim.n_ext_ids, 13); /* 6 JNTn_STATE, 7 ALIVE_n */
            assert_int_equal(d1.by_id[0x4A2], 149);
            assert_int_equal(d1.by_id[0x5F0], 300);
            assert_int_equal(d1.frames, 1499 + 6 * 1499 + 6 * 149 + 300 + 7 * 3);
        }
        assert_memory_equal(max_current[p], max_current[0], sizeof max_current[p]);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sim_scenario_errors), cmocka_unit_test(test_sim_scenario_values),
        cmocka_unit_test(test_sim_profile),         cmocka_unit_test(test_sim_viscosity),
        cmocka_unit_test(test_sim_qd_lim),          cmocka_unit_test(test_sim_kinematics),
        cmocka_unit_test(test_sim_determinism),     cmocka_unit_test(test_sim_faults_counted),
        cmocka_unit_test(test_sim_bus_timing),      cmocka_unit_test(test_sim_fast_sync),
        cmocka_unit_test(test_sim_motor_torque),    cmocka_unit_test(test_sim_drive_sample),
        cmocka_unit_test(test_sim_proto_canopen),   cmocka_unit_test(test_sim_proto_vendor),
        cmocka_unit_test(test_sim_proto_run),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
