# dexmon configuration of the deep-sea 6-DoF electric manipulator (doc/MODEL.md).
# Every field is required (except links.mass_kg); unknown or repeated fields are errors. SI units
# unless the name says otherwise; [lo, hi] (lo excluded with "(") is a field's range. Joint order 1..6.

urdf: deepsea_arm.urdf          # relative to this file
tool_link: tool                 # the URDF link whose origin is the tool point

links:                          # doc/MODEL.md §2 (masses and inertias come from the URDF)
  radius_m:  [0.080, 0.070, 0.065, 0.060, 0.055, 0.050]     # Morison cylinder radius
  volume_m3: [4.0e-3, 9.0e-3, 4.0e-3, 4.5e-3, 1.5e-3, 2.0e-3]   # displaced volume
  # mass_kg: [14, 18, 10, 11, 6, 6]  # optional override of the URDF masses (inertia scaled)

actuators:                      # doc/MODEL.md §5
  ratio:                [160, 160, 160, 100, 100, 100]
  efficiency:           [0.75, 0.75, 0.75, 0.75, 0.75, 0.75]
  motor_peak_torque_nm: [3.0, 6.0, 4.0, 1.5, 1.5, 0.8]
  rated_speed_rad_s:    [0.37, 0.37, 0.37, 0.55, 0.55, 0.70]
  c_v_m3:               [0.12, 0.12, 0.12, 0.12, 0.12, 0.12]
  torque_constant_nm_a: [0.30, 0.60, 0.40, 0.15, 0.15, 0.08]   # K_t (doc/MODEL.md §9): peak torque / 10 A
  no_load_factor: 1.15          # omega_0 = no_load_factor * ratio * rated_speed

friction:
  coulomb_nm: [5, 5, 5, 2, 2, 1]   # seal friction f_c

hydrodynamics:                  # doc/MODEL.md §3, paper Eq. 3
  rho_w_kg_m3: 1025
  g_m_s2: 9.81
  c_r: 1.1
  c_m: 1.0
  quadrature_points: 8          # Gauss-Legendre points per link

payload:
  mass_kg: 0                    # a point mass at the tool frame, and its displaced volume
  volume_m3: 0

oils:                           # doc/MODEL.md §4, paper Table 3 (valid at oil_temperature.t_ref_c);
                                # p_mpa increasing, nu_cst all > 0 or all 0 (dry, density 0)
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

# The measured viscous torque (doc/MODEL.md §9): per joint, recursive least squares on the motor
# current (JOINT_MOTOR) against the model's load, for the oil's viscosity against the table's
# and the seal friction (host/include/dexmon/estimate/viscous.hpp).
estimation:
  viscosity_source: table       # table | measured: the dexterity from the measured oil once steady
  time_constant_s: 3.0          # memory, in seconds of motion
  min_speed_rad_s: 0.02         # a joint's samples count from this |qd| ...
  max_accel_rad_s2: 0.5         # ... up to this |qdd|
  min_samples: 100              # used samples before a joint is identified
  min_joints: 2                 # identified joints before the pooled estimate is confident
  max_rel_se: 0.03              # the viscosity's relative standard error at most
  max_rel_se_friction: 0.15     # the seal friction's standard error at most, x coulomb_nm

encoders:                       # q_rad = sign * (encoder_rad - offset_rad)
  offset_rad: [0, 0, 0, 0, 0, 0]
  sign:       [1, 1, 1, 1, 1, 1]

bus:                            # doc/PROTOCOL.md timing
  protocol: dexmon              # dexmon | canopen (bus.canopen: the nodes' DCFs) | dbc
  sync_period_s: 0.002
  joint_stale_periods: 3
  pressure_stale_s: 0.1
  node_lost_s: 3.0
  partial_after_periods: 1.5
  # canopen:                    # bus.protocol canopen: the nodes' DCF (or EDS) files
  #   joints:                   # by name, each with the joint it drives (ros2_canopen's bus.yml)
  #     joint_1: {file: ../../examples/canopen/deepsea_drive_j1.dcf, joint: 1}
  #     ...                     # node_id: the DCF's NodeID unless given; heartbeat_timeout_s:
  #   pressure: {file: ../../examples/canopen/pressure_device.eds, node_id: 16}   # bus.node_lost_s unless given
  # dbc: ../../examples/dbc/vendor_arm.dbc             # bus.protocol dbc: the vendor's DBC
  # signal_map: ../../examples/dbc/vendor_arm_map.yaml # and which of its signals is which input

publish:
  channel_prefix: DEXMON_
  dexterity_decimation: 1       # publish every Nth sample set
  status_period_s: 1.0

live:                           # dexmond on a live bus (host/README.md "Live options")
  lag_bound_s: 0.5              # behind the bus by more than this: sets shed, MONITOR_LAGGING
  rcvbuf_mb: 8                  # CAN socket receive buffer (above net.core.rmem_max: CAP_NET_ADMIN)
  realtime_priority: 0          # SCHED_FIFO priority 1..99 of the main thread (CAP_SYS_NICE); 0: off
  mlockall: false               # lock dexmond's memory (CAP_IPC_LOCK or LimitMEMLOCK=infinity)

# ISA-18.2 alarms: raise when the value crosses the threshold for on_delay_s, clear when it
# is back past threshold +- deadband for off_delay_s. Severity: info | warning | critical.
# Optional per alarm: latching (false: back to normal it waits for a reset, an ack) and
# suppressed_when (plant states in which it means nothing: motors_disabled, launch_recovery,
# node_preoperational; see suppression below). A node's alarms wait for its first frame.
alarms:
  DEXTERITY_LOW:                # I_mean below (m): two levels. The on-delays of this and the
    enabled: true               # next outlast a 1-s dash of the fast-move test: a dip while
    warning_m: 0.30             # moving fast is no alarm, a sustained loss (depth) is
    critical_m: 0.15
    deadband_m: 0.02
    on_delay_s: 1.5
    off_delay_s: 1.0
    suppressed_when: [motors_disabled]
  TORQUE_BOUND_EXHAUSTED:       # any joint's tau_mod / tau_mod_dry below
    enabled: true
    severity: warning
    threshold_fraction: 0.10
    deadband_fraction: 0.02
    on_delay_s: 1.5
    off_delay_s: 1.0
    suppressed_when: [motors_disabled]
  BUS_SILENT:                   # no frame from any node for timeout_s: one alarm for the bus,
    enabled: true               # SENSOR_STALE and NODE_LOST wait meanwhile (first-out); the
    severity: critical          # on-delay outlasts a stalled canplayer in the loaded CAN VM
    timeout_s: 0.1
    on_delay_s: 2.0
    off_delay_s: 1.0
    suppressed_when: [launch_recovery]
  SENSOR_STALE:                 # a joint or the pressure stale (doc/PROTOCOL.md timeouts); the output
    enabled: true               # is invalid at once, the alarm waits on_delay_s (no chattering)
    severity: warning
    on_delay_s: 0.3
    off_delay_s: 0.5
    suppressed_when: [launch_recovery, node_preoperational]
  NODE_LOST:                    # no HEARTBEAT for bus.node_lost_s
    enabled: true
    severity: critical
    on_delay_s: 0.0
    off_delay_s: 1.0
    suppressed_when: [launch_recovery]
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
    suppressed_when: [launch_recovery]
  NEAR_SINGULAR:                # manipulability below (m^3) or J_v condition number above
    enabled: true
    severity: warning
    manipulability_min_m3: 1.0e-3
    condition_max: 100
    deadband_fraction: 0.1      # relative, on both thresholds
    on_delay_s: 0.2
    off_delay_s: 1.0
    suppressed_when: [motors_disabled]
  OIL_VISCOSITY_DEVIATION:      # the measured oil viscosity off the table's: |measured / table - 1| above
    enabled: true               # (only while the estimate is confident: estimation above)
    severity: warning
    band_fraction: 0.25
    deadband_fraction: 0.05
    on_delay_s: 10.0
    off_delay_s: 10.0
  SEAL_FRICTION_HIGH:           # a joint's measured seal friction / friction.coulomb_nm above (once identified)
    enabled: true
    severity: warning
    threshold_factor: 1.5
    deadband_factor: 0.1
    on_delay_s: 10.0
    off_delay_s: 10.0
  DRIVE_FAULT:                  # a joint's CiA 402 drive reports FAULT (bus.protocol canopen)
    enabled: true
    severity: critical
    on_delay_s: 0.0
    off_delay_s: 0.5
  MONITOR_LAGGING:              # dexmond behind the bus by more than live.lag_bound_s: it sheds whole
    enabled: true               # sample sets until its socket is drained (STATUS lag_us, sets_shed)
    severity: warning
    on_delay_s: 0.0
    off_delay_s: 2.0            # outlasts the throttle periods of a loaded PC (one alarm, no chatter)

suppression:                    # ISA-18.2 suppressed by design: the plant states of suppressed_when
  launch_recovery_mpa: [0, 0.005]   # pressure band on deck and in the splash zone (0.5 m of water)
  launch_recovery_hold_s: 5     # inside (outside) the band this long before it starts (ends)

# journal.path and commands.keys_file: "" = none; a relative name is relative to this file.
# dexmond.service gives its own on its command line (dexmond --journal, --keys-file).
journal:                        # SQLite (WAL): every alarm change, command, load, start and stop
  path: ""
  retention_days: 90            # older transitions, commands and events are deleted
  synchronous: normal           # normal: survives a crash of dexmond; full: also a power cut

commands:                       # operator commands on <prefix>ALARM_COMMAND (dexmon alarm ...)
  keys_file: ""                 # "OPERATOR HEXKEY [ROLE]" lines, only dexmond's user may read it
  window_s: 30                  # a command's time within +- this of dexmond's clock
  shelve_max_s: 28800           # the longest shelve of a key of role operator (8 h)
  engineer_shelve_max_s: 604800 # the longest shelve of a key of role engineer (7 d)
  legacy_ack: false             # apply the unauthenticated <prefix>ALARM_ACK (anyone on the LAN)

# Optional, absent here:
# commands.arm_id: arm7          # the arm named in signed commands (absent: this machine's /etc/machine-id)
# calibration: calibration.yaml  # a `dexmon calibrate` file: its c_v_m3, coulomb_nm, torque_constant_nm_a
# record:                        # dexmond's own LCM log of everything it publishes
#   path: dexmond.lcmlog         # relative to this file
#   split_mb: 0                  # a new file once the current one exceeds this (MiB), 0: never
#   rotate: 0                    # files kept, PATH.0 (newest) .. PATH.N-1 (needed by split_mb)
