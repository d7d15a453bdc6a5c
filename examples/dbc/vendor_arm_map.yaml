# The VA6 arm's bus (vendor_arm.dbc) as dexmon's inputs: the signal map of the DBC adapter
# (host/include/dexmon/adapter/dbc_map.hpp). Each input is MESSAGE.SIGNAL of the DBC, or a
# mapping {signal, unit, counts_per_rev, period_ms} (flags: {signal, when}; heartbeats:
# {signal, states}). A unit left out is the DBC's own; the period, its GenMsgCycleTime.

# The set trigger: every joint samples at this frame (the CiA 301 SYNC counter 1..240).
sync:
  message: CYCLE
  counter: cycle_no

joints:
  - joint: 1
    node_id: 1
    position: JNT1_STATE.angle                 # float32, deg
    velocity: {signal: JNT1_STATE.speed, unit: deg/s}
    current: JNT1_DRIVE.current                # A
    winding_temperature: JNT1_DRIVE.winding_temp
    motor_enabled: {signal: JNT1_STATE.drive_state, when: [ACTIVE]}
    encoder_fault: JNT1_STATE.enc_fault
    limit_switch: JNT1_STATE.limit_active
    over_temperature: JNT1_STATE.overtemp_warn
    driver_fault: JNT1_STATE.drive_fault
    heartbeat:
      signal: ALIVE_1.node_state
      states: {BOOT: boot-up, RUN: operational, IDLE: pre-operational, HALT: stopped}
  - joint: 2
    node_id: 2
    position: JNT2_STATE.angle                 # float32, deg
    velocity: {signal: JNT2_STATE.speed, unit: deg/s}
    current: JNT2_DRIVE.current                # A
    winding_temperature: JNT2_DRIVE.winding_temp
    motor_enabled: {signal: JNT2_STATE.drive_state, when: [ACTIVE]}
    encoder_fault: JNT2_STATE.enc_fault
    limit_switch: JNT2_STATE.limit_active
    over_temperature: JNT2_STATE.overtemp_warn
    driver_fault: JNT2_STATE.drive_fault
    heartbeat:
      signal: ALIVE_2.node_state
      states: {BOOT: boot-up, RUN: operational, IDLE: pre-operational, HALT: stopped}
  - joint: 3
    node_id: 3
    position: JNT3_STATE.angle                 # float32, deg
    velocity: {signal: JNT3_STATE.speed, unit: deg/s}
    current: JNT3_DRIVE.current                # A
    winding_temperature: JNT3_DRIVE.winding_temp
    motor_enabled: {signal: JNT3_STATE.drive_state, when: [ACTIVE]}
    encoder_fault: JNT3_STATE.enc_fault
    limit_switch: JNT3_STATE.limit_active
    over_temperature: JNT3_STATE.overtemp_warn
    driver_fault: JNT3_STATE.drive_fault
    heartbeat:
      signal: ALIVE_3.node_state
      states: {BOOT: boot-up, RUN: operational, IDLE: pre-operational, HALT: stopped}
  - joint: 4
    node_id: 4
    position: JNT4_STATE.angle                 # float32, deg
    velocity: {signal: JNT4_STATE.speed, unit: deg/s}
    current: JNT4_DRIVE.current                # A
    winding_temperature: JNT4_DRIVE.winding_temp
    motor_enabled: {signal: JNT4_STATE.drive_state, when: [ACTIVE]}
    encoder_fault: JNT4_STATE.enc_fault
    limit_switch: JNT4_STATE.limit_active
    over_temperature: JNT4_STATE.overtemp_warn
    driver_fault: JNT4_STATE.drive_fault
    heartbeat:
      signal: ALIVE_4.node_state
      states: {BOOT: boot-up, RUN: operational, IDLE: pre-operational, HALT: stopped}
  - joint: 5
    node_id: 5
    position: JNT5_STATE.angle                 # float32, deg
    velocity: {signal: JNT5_STATE.speed, unit: deg/s}
    current: JNT5_DRIVE.current                # A
    winding_temperature: JNT5_DRIVE.winding_temp
    motor_enabled: {signal: JNT5_STATE.drive_state, when: [ACTIVE]}
    encoder_fault: JNT5_STATE.enc_fault
    limit_switch: JNT5_STATE.limit_active
    over_temperature: JNT5_STATE.overtemp_warn
    driver_fault: JNT5_STATE.drive_fault
    heartbeat:
      signal: ALIVE_5.node_state
      states: {BOOT: boot-up, RUN: operational, IDLE: pre-operational, HALT: stopped}
  - joint: 6
    node_id: 6
    position: JNT6_STATE.angle                 # float32, deg
    velocity: {signal: JNT6_STATE.speed, unit: deg/s}
    current: JNT6_DRIVE.current                # A
    winding_temperature: JNT6_DRIVE.winding_temp
    motor_enabled: {signal: JNT6_STATE.drive_state, when: [ACTIVE]}
    encoder_fault: JNT6_STATE.enc_fault
    limit_switch: JNT6_STATE.limit_active
    over_temperature: JNT6_STATE.overtemp_warn
    driver_fault: JNT6_STATE.drive_fault
    heartbeat:
      signal: ALIVE_6.node_state
      states: {BOOT: boot-up, RUN: operational, IDLE: pre-operational, HALT: stopped}

# Page 1 of ENV carries the pressure and the sensor's state, page 2 the oil temperature.
pressure:
  node_id: 16
  pressure: ENV.pressure                         # bar, gauge
  temperature: ENV.oil_temp                      # degC
  fault: {signal: ENV.sensor_state, when: [OVER_RANGE, FAILED]}
  heartbeat:
    signal: ALIVE_16.node_state
    states: {BOOT: boot-up, RUN: operational, IDLE: pre-operational, HALT: stopped}

# Rolling counters (+1 per frame, modulo 2^length): lost and repeated frames are counted.
counters: [JNT1_STATE.seq, JNT2_STATE.seq, JNT3_STATE.seq, JNT4_STATE.seq, JNT5_STATE.seq, JNT6_STATE.seq]
