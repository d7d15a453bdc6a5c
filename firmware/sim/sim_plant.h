/* sim_plant: the simulated arm in its pressure tank: tank pressure/temperature profile, joint
 * motion (hold, point-to-point, Cartesian dashes) bounded by the viscosity-limited q̇_lim, and
 * the drive's motor torque and current from the arm's true dynamics (sim_dyn, doc/MODEL.md §9). */
#ifndef SIM_PLANT_H
#define SIM_PLANT_H

#include <stdint.h>

#include "sim_oil.h"
#include "sim_scenario.h"

typedef enum { SIM_MODE_HOLD = 0, SIM_MODE_MOVE, SIM_MODE_DASH } sim_mode_t;

/* Motion and motor state of the arm. All of it is advanced by sim_plant_step. */
typedef struct {
    const sim_scenario_t *sc;
    int64_t t_us;                    /* time of the state below */
    double p_pa, temp_c;             /* tank pressure (gauge) and oil temperature */
    double viscosity_factor;         /* the plant's truth at t_us */
    double mu_pa_s;                  /* true dynamic viscosity: factor · μ_table(p_pa, temp_c) */
    double qd_lim_rad_s[SIM_JOINTS]; /* for mu_pa_s */
    double q_rad[SIM_JOINTS], qd_rad_s[SIM_JOINTS], qdd_rad_s2[SIM_JOINTS];
    /* the drive at the last sim_plant_sample */
    int64_t sample_t_us;
    double motor_torque_nm[SIM_JOINTS]; /* at the motor shaft */
    double current_a[SIM_JOINTS];       /* true phase current, τ_M / K_t */
    double winding_temp_c[SIM_JOINTS];
    double max_current_a[SIM_JOINTS];    /* largest |current_a| sampled (diagnostic) */
    double max_torque_ratio[SIM_JOINTS]; /* largest |τ_M| / τ_mot_max sampled (diagnostic) */
    sim_mode_t mode;
    double target_rad[SIM_JOINTS];     /* MOVE */
    double speed_fraction;             /* MOVE, DASH */
    double dash_dir_rad_s[SIM_JOINTS]; /* DASH: joint rates at full speed (scale 1) */
    double dash_scale;                 /* DASH: 0 .. 1, ramped at the acceleration limit */
    int64_t dash_end_us;
    /* fast test: 6 dashes (+x -x +y -y +z -z), each from the origin, back in between */
    int fast_active, fast_slot;
    int64_t fast_t0_us, fast_dash_us, fast_slot_us;
    double fast_origin_rad[SIM_JOINTS];
    double max_ratio; /* largest |q̇_j| / q̇_lim,j seen (diagnostic) */
} sim_plant_t;

/* Motor-side constants of the plausible (not identified) drive model, see README.md. */
#define SIM_PEAK_CURRENT_A 10.0 /* current at τ_mot_max: K_t = τ_mot_max / 10 A (nominal) */
#define SIM_WINDING_R_OHM 0.5
#define SIM_THERMAL_R_K_W 2.0
#define SIM_THERMAL_TAU_S 60.0

void sim_plant_init(sim_plant_t *pl, const sim_scenario_t *sc);
/* Advance the state to t_us (> pl->t_us; steps of at most sc->tick_us). */
void sim_plant_step(sim_plant_t *pl, int64_t t_us);
/* Start a motion event (MOVE, DASH, FAST_TEST) at pl->t_us; other kinds are ignored. */
void sim_plant_command(sim_plant_t *pl, const sim_event_t *ev);
/* Joint angle at t_us >= pl->t_us, extrapolated at the current rate (for sampling between steps). */
double sim_plant_q_at(const sim_plant_t *pl, int joint_index, int64_t t_us);
/* Sample the drive at t_us (>= pl->t_us, the SYNC instant the encoders are read at): the
 * state of that instant (q extrapolated as sim_plant_q_at, q̇ and q̈ of the last step) gives
 * motor_torque_nm (sim_dyn_motor_torque_nm with mu_pa_s and the scenario's seal friction) and
 * current_a = τ_M / K_t; the winding temperature moves toward T_oil + R_th R i² over the time
 * since the last sample (exact first-order step with the current held). */
void sim_plant_sample(sim_plant_t *pl, int64_t t_us);
/* The plant's torque constant K_t of a joint: torque_constant_scale · τ_mot_max / 10 A. */
double sim_plant_torque_constant_nm_a(const sim_scenario_t *sc, int joint_index);
/* The plant's true dynamic viscosity: factor · μ_table(p, T) of the scenario's oil (with its
 * temperature correction setting). */
double sim_plant_true_mu_pa_s(const sim_scenario_t *sc, double p_pa, double temp_c, double factor);

#endif
