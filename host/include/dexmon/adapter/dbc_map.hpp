// The signal map of a DBC-described bus: which MESSAGE.SIGNAL of the DBC is each dexmon input
// (a YAML file read with yaml-cpp), resolved against the DBC with each value's scale to SI.
//
// Example (examples/dbc/vendor_arm_map.yaml):
//   sync: {message: CYCLE, counter: cycle_no}
//   joints:
//     - joint: 1
//       position: JNT1_STATE.angle                  # the unit from the DBC ("deg")
//       velocity: {signal: JNT1_STATE.speed, unit: deg/s}
//       motor_enabled: {signal: JNT1_STATE.drive_state, when: [ACTIVE]}
//       heartbeat: {signal: ALIVE_1.node_state, states: {BOOT: boot-up, RUN: operational}}
//   pressure: {pressure: ENV.pressure, temperature: ENV.oil_temp, fault: {signal: ENV.sensor_state}}
//   counters: [JNT1_STATE.seq]
// An input is `MESSAGE.SIGNAL` or a mapping {signal, unit, counts_per_rev, period_ms, when,
// states}. Every error is a ConfigError "MAP:LINE: FIELD: what is wrong", e.g.
//   "arm_map.yaml:7: joints[0].velocity: JNT1_STATE.sped: message JNT1_STATE has no signal sped"
//   "arm_map.yaml:9: joints[0].position: unit rad, but the DBC's signal JNT1_STATE.angle is in deg"
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "dexmon/adapter/dbc.hpp"

namespace dexmon::adapter {

// The joints' flags a map may give, in joint_state_t.FLAG_* bit order (ENCODER_FAULT = 1 ...).
enum MapFlag : uint8_t { kEncoderFault, kMotorEnabled, kOverTemperature, kLimitSwitch, kOvercurrent, kDriverFault };
constexpr int kMapFlags = 6;
constexpr int kMapJoints = 6;

// One dexmon input <- one DBC signal. Unmapped: message < 0.
struct MapInput {
    int message = -1, signal = -1; // DbcSignalRef
    int line = 0;                  // of the map's field
    double scale = 1, offset = 0;  // SI = physical * scale + offset
    // A flag or a fault: the raw values that set it (empty: any value but 0).
    std::vector<int64_t> when;
    // A heartbeat: raw value -> CiA 301 NMT state (empty: the raw value is the NMT state).
    std::vector<std::pair<int64_t, uint8_t>> states;
    int64_t period_us = 0; // expected period: period_ms, else the message's GenMsgCycleTime; 0: none
    bool mapped() const { return message >= 0; }
};

struct JointMap {
    int32_t node_id = 0;
    MapInput position, velocity;                 // rad, rad/s
    MapInput current, motor_speed, winding_temp; // A, rad/s, degC (the MOTOR reading)
    std::array<MapInput, kMapFlags> flags;       // MapFlag order
    MapInput heartbeat;                          // NMT state
};

struct PressureMap {
    int32_t node_id = 0;
    MapInput pressure, temperature; // Pa (gauge), degC
    MapInput fault;
    MapInput heartbeat;
};

struct SignalMap {
    std::string path;
    int sync_message = -1;                   // the set trigger (SYNC-like message), -1: none
    MapInput sync_counter;                   // its counter 1..240 (the CiA 301 SYNC counter's range)
    std::array<JointMap, kMapJoints> joints; // joint 1..6
    PressureMap pressure;
    std::vector<MapInput> counters; // rolling counters: +1 mod 2^length per frame of their message
};

// Reads PATH (YAML, at most util::kYaml.max_bytes) against DB, or throws ConfigError naming
// PATH:LINE and the field: an unknown key, message or signal, a unit of another quantity than
// the input's or unlike the DBC's, a value name the signal has not, a joint twice or missing,
// a message wider than a classic frame's 8 bytes.
SignalMap read_signal_map(const DbcDatabase& db, const std::string& path);
// The same on TEXT, errors naming NAME.
SignalMap parse_signal_map(const DbcDatabase& db, const std::string& text, const std::string& name);

} // namespace dexmon::adapter
