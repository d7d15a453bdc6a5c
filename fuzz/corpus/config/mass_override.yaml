# dexmon configuration of the deep-sea 6-DoF electric manipulator (shared/design/MODEL.md).
# Every field is required (except links.mass_kg); unknown fields are errors. SI units unless
# the name says otherwise. Per-joint lists are in joint order 1..6.

urdf: deepsea_arm.urdf          # relative to this file
tool_link: tool                 # the URDF link whose origin is the tool point

links:                          # MODEL.md §2 (masses and inertias come from the URDF)
  radius_m:  [0.080, 0.070, 0.065, 0.060, 0.055, 0.050]     # Morison cylinder radius
  volume_m3: [4.0e-3, 9.0e-3, 4.0e-3, 4.5e-3, 1.5e-3, 2.0e-3]   # displaced volume
  mass_kg: [14, 18, 10, 11, 6, 6]  # optional override of the URDF masses (inertia scaled)

actuators:                      # MODEL.md §5
  ratio:                [160, 160, 160, 100, 100, 100]
  efficiency:           [0.75, 0.75, 0.75, 0.75, 0.75, 0.75]
  motor_peak_torque_nm: [3.0, 6.0, 4.0, 1.5, 1.5, 0.8]
  rated_speed_rad_s:    [0.37, 0.37, 0.37, 0.55, 0.55, 0.70]
  c_v_m3:               [0.12, 0.12, 0.12, 0.12, 0.12, 0.12]
  no_load_factor: 1.15          # omega_0 = no_load_factor * ratio * rated_speed

friction:
  coulomb_nm: [5, 5, 5, 2, 2, 1]   # seal friction f_c

hydrodynamics:                  # MODEL.md §3, paper Eq. 3
  rho_w_kg_m3: 1025
  g_m_s2: 9.81
  c_r: 1.1
  c_m: 1.0
  quadrature_points: 8          # Gauss-Legendre points per link (1..16)

payload:
  mass_kg: 0                    # point mass at the tool frame
  volume_m3: 0

oils:                           # MODEL.md §4, paper Table 3 (valid at oil_temperature.t_ref_c)
  hydraulic_22:
    density_kg_m3: 870
    p_mpa:  [0, 45, 70, 110]
    nu_cst: [157, 496, 857, 2250]
    beta_per_k: 0.035
  hydraulic_10:
    density_kg_m3: 860
    p_mpa:  [0, 45, 70, 110]
    nu_cst: [50, 94, 135, 270]
    beta_per_k: 0.035
  synthetic:                    # kerosene + transformer oil
    density_kg_m3: 820
    p_mpa:  [0, 45, 70, 110]
    nu_cst: [4, 7, 11, 20]
    beta_per_k: 0.020
  none:                         # no oil: dry joint
    density_kg_m3: 0
    p_mpa:  [0]
    nu_cst: [0]
    beta_per_k: 0

oil: hydraulic_22               # the oil in the arm

oil_temperature:
  t_ref_c: 2.0
  correction: false             # nu(p,T) = nu(p,T_ref) exp(-beta (T - T_ref))

depth:
  mpa_per_m: 0.01               # depth_m = p_mpa / mpa_per_m (the paper's convention)

speed_mode: limit               # limit: qd_ref = max(|qd|, qd_lim); measured: qd_ref = |qd|

encoders:                       # q_rad = sign * (encoder_rad - offset_rad)
  offset_rad: [0, 0, 0, 0, 0, 0]
  sign:       [1, 1, 1, 1, 1, 1]

bus:                            # PROTOCOL.md timing
  sync_period_s: 0.002
  joint_stale_periods: 3
  pressure_stale_s: 0.1
  node_lost_s: 3.0
  partial_after_periods: 1.5

publish:
  channel_prefix: DEXMON_
  dexterity_decimation: 1       # publish every Nth sample set
  status_period_s: 1.0

# ISA-18.2 alarms: raise when the value crosses the threshold for on_delay_s, clear when it
# is back past threshold +- deadband for off_delay_s. Severity: info | warning | critical.
alarms:
  DEXTERITY_LOW:                # I_mean below (m): two levels
    enabled: true
    warning_m: 0.30
    critical_m: 0.15
    deadband_m: 0.02
    on_delay_s: 0.2
    off_delay_s: 1.0
  TORQUE_BOUND_EXHAUSTED:       # any joint's tau_mod / tau_mod_dry below
    enabled: true
    severity: warning
    threshold_fraction: 0.10
    deadband_fraction: 0.02
    on_delay_s: 0.2
    off_delay_s: 1.0
  SENSOR_STALE:                 # a joint or the pressure stale (PROTOCOL.md timeouts)
    enabled: true
    severity: warning
    on_delay_s: 0.0
    off_delay_s: 0.5
  NODE_LOST:                    # no HEARTBEAT for bus.node_lost_s
    enabled: true
    severity: critical
    on_delay_s: 0.0
    off_delay_s: 1.0
  E2E_ERRORS:                   # dropped frames (WRONG_CRC, REPEATED, INVALID, lost) per second above
    enabled: true
    severity: warning
    threshold_per_s: 5.0
    deadband_per_s: 1.0
    on_delay_s: 1.0
    off_delay_s: 5.0
  CAN_BUS_OFF:
    enabled: true
    severity: critical
    on_delay_s: 0.0
    off_delay_s: 1.0
  CAN_ERROR_PASSIVE:
    enabled: true
    severity: warning
    on_delay_s: 0.0
    off_delay_s: 1.0
  DEPTH_RATING:                 # pressure above (MPa): the arm is rated to 11000 m
    enabled: true
    severity: critical
    threshold_mpa: 110
    deadband_mpa: 1.0
    on_delay_s: 0.5
    off_delay_s: 2.0
  NEAR_SINGULAR:                # manipulability below (m^3) or J_v condition number above
    enabled: true
    severity: warning
    manipulability_min_m3: 1.0e-3
    condition_max: 100
    deadband_fraction: 0.1      # relative, on both thresholds
    on_delay_s: 0.2
    off_delay_s: 1.0
