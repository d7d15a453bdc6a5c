/* dxm_sim_dyn: the plant's dynamics (firmware/sim/sim_dyn.c) on states read from stdin, for
 * tests/py/test_sim_dynamics.py. One request a line, one answer line each, numbers as %.17g:
 *   frames q1..q6                      -> 6 x (r00 r01 r02 r10 .. r22 px py pz): link frames in base axes
 *   torque OIL CORR P_PA T_C FACTOR f_c1..f_c6 q1..q6 qd1..qd6 qdd1..qdd6
 *                                      -> τ_1..τ_6 (joint side) τ_M,1..τ_M,6 (motor shaft, doc/MODEL.md §9)
 * OIL is an oil name, CORR 0|1 the viscosity temperature correction; μ is the plant's
 * FACTOR·μ_table(P, T). Exit 2 on a malformed line (naming it). */
#define _POSIX_C_SOURCE 200809L /* strtok_r */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sim_dyn.h"
#include "sim_plant.h"

static int read_doubles(char **save, double *out, int n)
{
    for (int k = 0; k < n; k++) {
        char *tok = strtok_r(NULL, " \t\n", save), *end;
        if (!tok) return -1;
        out[k] = strtod(tok, &end);
        if (*end) return -1;
    }
    return 0;
}

static int frames(char **save)
{
    double q[SIM_JOINTS], r[SIM_JOINTS][3][3], p[SIM_JOINTS][3];
    if (read_doubles(save, q, SIM_JOINTS)) return -1;
    sim_dyn_link_frames(q, r, p);
    for (int i = 0; i < SIM_JOINTS; i++) {
        for (int k = 0; k < 9; k++) printf("%.17g ", r[i][k / 3][k % 3]);
        printf("%.17g %.17g %.17g%s", p[i][0], p[i][1], p[i][2], i + 1 < SIM_JOINTS ? " " : "\n");
    }
    return 0;
}

static int torque(char **save)
{
    static sim_scenario_t sc;
    char *oil = strtok_r(NULL, " \t\n", save);
    double v[4 + 4 * SIM_JOINTS];
    if (!oil || sim_oil_from_name(oil) < 0 || read_doubles(save, v, 4 + 4 * SIM_JOINTS)) return -1;
    sim_scenario_defaults(&sc);
    sc.oil = (sim_oil_t)sim_oil_from_name(oil);
    sc.viscosity_temp_correction = v[0] != 0.0;
    double mu = sim_plant_true_mu_pa_s(&sc, v[1], v[2], v[3]);
    const double *fc = v + 4, *q = fc + SIM_JOINTS, *qd = q + SIM_JOINTS, *qdd = qd + SIM_JOINTS;
    double tau[SIM_JOINTS], tau_m[SIM_JOINTS];
    sim_dyn_joint_torque_nm(q, qd, qdd, tau);
    sim_dyn_motor_torque_nm(q, qd, qdd, mu, fc, tau_m);
    for (int j = 0; j < SIM_JOINTS; j++) printf("%.17g ", tau[j]);
    for (int j = 0; j < SIM_JOINTS; j++) printf("%.17g%s", tau_m[j], j + 1 < SIM_JOINTS ? " " : "\n");
    return 0;
}

int main(void)
{
    char line[4096];
    for (int n = 1; fgets(line, sizeof line, stdin); n++) {
        char *save = NULL, *cmd = strtok_r(line, " \t\n", &save);
        int rc = !cmd                         ? -1
                 : strcmp(cmd, "frames") == 0 ? frames(&save)
                 : strcmp(cmd, "torque") == 0 ? torque(&save)
                                              : -1;
        if (rc || strtok_r(NULL, " \t\n", &save)) {
            fprintf(stderr, "dxm_sim_dyn: stdin:%d: malformed request\n", n);
            return 2;
        }
    }
    return 0;
}
