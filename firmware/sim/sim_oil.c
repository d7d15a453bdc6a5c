/* Table 3 viscosities, doc/MODEL.md §5 actuators, and the viscosity-limited joint speed. */
#include "sim_oil.h"

#include <math.h>
#include <string.h>

const sim_actuator_t sim_actuators[SIM_JOINTS] = {
    {160, 0.75, 3.0, 0.37, 0.12}, {160, 0.75, 6.0, 0.37, 0.12}, {160, 0.75, 4.0, 0.37, 0.12},
    {100, 0.75, 1.5, 0.55, 0.12}, {100, 0.75, 1.5, 0.55, 0.12}, {100, 0.75, 0.8, 0.70, 0.12},
};

#define N_PTS 4
static const double table_p_mpa[N_PTS] = {0, 45, 70, 110};
static const struct {
    const char *name;
    double density_kg_m3;
    double nu_cst[N_PTS];
    double beta_per_k;
} oils[SIM_OIL_COUNT] = {
    {"hydraulic_22", 870, {157, 496, 857, 2250}, 0.035},
    {"hydraulic_10", 860, {50, 94, 135, 270}, 0.035},
    {"synthetic", 820, {4, 7, 11, 20}, 0.020},
    {"none", 0, {0, 0, 0, 0}, 0},
};

int sim_oil_from_name(const char *name)
{
    for (int i = 0; i < SIM_OIL_COUNT; i++)
        if (strcmp(name, oils[i].name) == 0) return i;
    return -1;
}

const char *sim_oil_name(sim_oil_t oil) { return oils[oil].name; }

double sim_oil_density_kg_m3(sim_oil_t oil) { return oils[oil].density_kg_m3; }

double sim_oil_nu_m2_s(sim_oil_t oil, double p_pa, double temp_c, int temp_correction)
{
    if (oil == SIM_OIL_NONE) return 0.0;
    const double *nu = oils[oil].nu_cst;
    double p_mpa = p_pa * 1e-6;
    if (p_mpa < 0) p_mpa = 0;
    int k = 0; /* segment [k, k+1]; the last one is extended */
    while (k < N_PTS - 2 && p_mpa > table_p_mpa[k + 1]) k++;
    double f = (p_mpa - table_p_mpa[k]) / (table_p_mpa[k + 1] - table_p_mpa[k]);
    double ln_nu = log(nu[k]) + f * (log(nu[k + 1]) - log(nu[k]));
    double nu_cst = exp(ln_nu);
    if (temp_correction) nu_cst *= exp(-oils[oil].beta_per_k * (temp_c - 2.0));
    return nu_cst * 1e-6;
}

double sim_oil_mu_pa_s(sim_oil_t oil, double p_pa, double temp_c, int temp_correction)
{
    return oils[oil].density_kg_m3 * sim_oil_nu_m2_s(oil, p_pa, temp_c, temp_correction);
}

double sim_qd_lim_rad_s(int joint_index, double mu_pa_s)
{
    const sim_actuator_t *a = &sim_actuators[joint_index];
    double omega0 = 1.15 * a->ratio * a->rated_speed_rad_s;
    double b = a->cv_m3 * mu_pa_s;
    double omega_ss = a->motor_torque_max_nm / (a->motor_torque_max_nm / omega0 + b);
    double lim = omega_ss / a->ratio;
    return lim < a->rated_speed_rad_s ? lim : a->rated_speed_rad_s;
}

void sim_qd_lim_all(sim_oil_t oil, double p_pa, double temp_c, int temp_correction, double qd_lim_rad_s[SIM_JOINTS])
{
    double mu = sim_oil_mu_pa_s(oil, p_pa, temp_c, temp_correction);
    for (int j = 0; j < SIM_JOINTS; j++) qd_lim_rad_s[j] = sim_qd_lim_rad_s(j, mu);
}
