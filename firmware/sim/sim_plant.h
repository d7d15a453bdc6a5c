/* sim_plant: the simulated arm in its pressure tank: tank pressure/temperature profile, joint
 * motion (hold, point-to-point, Cartesian dashes) bounded by the viscosity-limited q̇_lim. */
#ifndef SIM_PLANT_H
#define SIM_PLANT_H

#include <stdint.h>

#include "sim_oil.h"
#include "sim_scenario.h"

typedef enum { SIM_MODE_HOLD = 0, SIM_MODE_MOVE, SIM_MODE_DASH } sim_mode_t;

/* Motion and motor state of the arm. All of it is advanced by sim_plant_step. */
typedef struct {
    const sim_scenario_t *sc;
    int64_t t_us;                       /* time of the state below */
    double p_pa, temp_c;                /* tank pressure (gauge) and oil temperature */
    double qd_lim_rad_s[SIM_JOINTS];    /* at p_pa, temp_c */
    double q_rad[SIM_JOINTS], qd_rad_s[SIM_JOINTS], qdd_rad_s2[SIM_JOINTS];
    double winding_temp_c[SIM_JOINTS];
    double motor_torque_nm[SIM_JOINTS]; /* at the motor shaft */
    sim_mode_t mode;
    double target_rad[SIM_JOINTS];      /* MOVE */
    double speed_fraction;              /* MOVE, DASH */
    double dash_dir_rad_s[SIM_JOINTS];  /* DASH: joint rates at full speed (scale 1) */
    double dash_scale;                  /* DASH: 0 .. 1, ramped at the acceleration limit */
    int64_t dash_end_us;
    /* fast test: 6 dashes (+x -x +y -y +z -z), each from the origin, back in between */
    int fast_active, fast_slot;
    int64_t fast_t0_us, fast_dash_us, fast_slot_us;
    double fast_origin_rad[SIM_JOINTS];
    double max_ratio;                   /* largest |q̇_j| / q̇_lim,j seen (diagnostic) */
} sim_plant_t;

/* Motor-side constants of the plausible (not identified) drive model, see README.md. */
#define SIM_PEAK_CURRENT_A 10.0 /* current at τ_mot_max: k_t = τ_mot_max / 10 A */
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
/* Motor phase current (A), from the motor torque and k_t. */
double sim_plant_current_a(const sim_plant_t *pl, int joint_index);

#endif
