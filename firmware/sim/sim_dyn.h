/* sim_dyn: the arm's true inverse dynamics for the plant: recursive Newton–Euler over the Table 1
 * DH chain with doc/MODEL.md §2 cylinders, buoyancy and Morison loads (§3), and §9's motor torque.
 *
 * Written apart from host/ (the second implementation the tests compare the host's model with).
 * Frames: link i's frame is DH frame i-1 turned by q_i (doc/MODEL.md §1, as in deepsea_arm.urdf);
 * link i is a solid cylinder from its origin to (a_i, 0, d_i), centre of mass and of buoyancy
 * at the midpoint. Loads on a link: gravity m·g, buoyancy −ρ_w·V·g at the centre, and per unit
 * length of the segment the Morison force of still water −ρ_w (C_R r ‖v‖ v + C_M π r² v̇)
 * (v, v̇: velocity and classical acceleration of the segment point), integrated with 8-point
 * Gauss–Legendre. No heap, no state: every function is pure.
 *
 * Example (hand-checkable, tests/unit/test_sim.c): joint 6 alone turning at q̇_6 = 0.1 rad/s
 * at rest otherwise: link 6's centre lies on its axis and its segment points do not move, so
 * τ_6 = 0 and τ_M,6 = f_c,6/(I_6 η_6) + c_v μ I_6 q̇_6 = 1/75 + 0.12·μ·10 N·m. */
#ifndef SIM_DYN_H
#define SIM_DYN_H

#include "sim_oil.h"

#define SIM_RHO_WATER_KG_M3 1025.0
#define SIM_GRAVITY_M_S2 9.81
#define SIM_C_DRAG 1.1       /* C_R */
#define SIM_C_ADDED_MASS 1.0 /* C_M */

/* doc/MODEL.md §2, link 1..6. */
extern const double sim_link_mass_kg[SIM_JOINTS];
extern const double sim_link_radius_m[SIM_JOINTS];
extern const double sim_link_volume_m3[SIM_JOINTS];
/* doc/MODEL.md §3 default seal friction f_c (joint side), N·m. */
extern const double sim_seal_friction_default_nm[SIM_JOINTS];

/* Pose of link i's frame (i = 0..5 for links 1..6) in base axes: rotation r[i] (columns are
 * the link's axes) and origin p_m[i]. */
void sim_dyn_link_frames(const double q_rad[SIM_JOINTS], double r[SIM_JOINTS][3][3], double p_m[SIM_JOINTS][3]);

/* Joint torques τ = M q̈ + N q̇ + W + g + O (N·m, joint side) for the state (q, q̇, q̈). */
void sim_dyn_joint_torque_nm(const double q_rad[SIM_JOINTS], const double qd_rad_s[SIM_JOINTS],
                             const double qdd_rad_s2[SIM_JOINTS], double tau_nm[SIM_JOINTS]);

/* Motor-shaft torque of doc/MODEL.md §9 with the plant's own oil and seals:
 * τ_M,j = τ_j/(I_j η_j) + f_c,j sign(q̇_j)/(I_j η_j) + c_v,j μ I_j q̇_j, τ from
 * sim_dyn_joint_torque_nm, μ = mu_pa_s (the true dynamic viscosity), f_c = seal_friction_nm.
 * sign(q̇) is 0 for |q̇| <= SIM_REST_SPEED_RAD_S: a joint at rest, held by stiction. (A
 * point-to-point move ends in a creep of decaying, sometimes alternating, speeds far below
 * one encoder count per second; friction does not flip with them.) */
#define SIM_REST_SPEED_RAD_S 1e-6
void sim_dyn_motor_torque_nm(const double q_rad[SIM_JOINTS], const double qd_rad_s[SIM_JOINTS],
                             const double qdd_rad_s2[SIM_JOINTS], double mu_pa_s,
                             const double seal_friction_nm[SIM_JOINTS], double tau_motor_nm[SIM_JOINTS]);

#endif
