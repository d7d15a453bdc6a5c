/* sim_oil: the plant's compensating oil and its viscosity-limited joint speed
 * (doc/MODEL.md §4 ln-nu interpolation and §5 q̇_lim), written apart from the host's model. */
#ifndef SIM_OIL_H
#define SIM_OIL_H

#define SIM_JOINTS 6

typedef enum {
    SIM_OIL_HYDRAULIC_22 = 0,
    SIM_OIL_HYDRAULIC_10 = 1,
    SIM_OIL_SYNTHETIC = 2,
    SIM_OIL_NONE = 3,
    SIM_OIL_COUNT
} sim_oil_t;

/* Actuator parameters of one joint (doc/MODEL.md §5 table). */
typedef struct {
    double ratio;      /* reduction ratio I */
    double efficiency; /* η */
    double motor_torque_max_nm;
    double rated_speed_rad_s; /* q̇_rated at the joint */
    double cv_m3;             /* Couette coefficient c_v */
} sim_actuator_t;

extern const sim_actuator_t sim_actuators[SIM_JOINTS];

/* Oil name ("hydraulic_22", "hydraulic_10", "synthetic", "none") -> enum; -1 if unknown. */
int sim_oil_from_name(const char *name);
const char *sim_oil_name(sim_oil_t oil);
/* Oil density in kg/m^3 (0 for none). */
double sim_oil_density_kg_m3(sim_oil_t oil);

/* Kinematic viscosity in m^2/s at gauge pressure p_pa and temperature temp_c:
 * ln nu linear in p between Table 3 points, clamped below 0, last segment extended above
 * 110 MPa; if temp_correction, times exp(-β (T - 2 °C)). 0 for oil none. */
double sim_oil_nu_m2_s(sim_oil_t oil, double p_pa, double temp_c, int temp_correction);
/* Dynamic viscosity μ = ρ ν in Pa·s. */
double sim_oil_mu_pa_s(sim_oil_t oil, double p_pa, double temp_c, int temp_correction);

/* Joint velocity boundary q̇_lim,j (rad/s) for dynamic viscosity mu_pa_s:
 * b = c_v μ, ω_ss = τ_max / (τ_max/ω_0 + b), ω_0 = 1.15 I q̇_rated, q̇_lim = min(q̇_rated, ω_ss / I). */
double sim_qd_lim_rad_s(int joint_index, double mu_pa_s);
/* All six at once for the oil state. */
void sim_qd_lim_all(sim_oil_t oil, double p_pa, double temp_c, int temp_correction, double qd_lim_rad_s[SIM_JOINTS]);

#endif
