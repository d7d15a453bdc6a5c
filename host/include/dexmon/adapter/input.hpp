// The input adapters' interface: what a protocol (dexmon's own, CANopen CiA 402, a DBC) makes
// of one CAN frame, in the monitor's own terms, and the messages and nodes it watches.
//
// Example (the dexmon adapter, doc/PROTOCOL.md): `182#55550100D4FE2EB5` -> message slot 2
// (JOINT_STATE 2), node slot 1, verdict OK, one Reading {JOINT, joint 2, q_rad 0.0261..,
// qd_rad_s -0.0300, flags MOTOR_ENABLED}. Everything downstream (sample sets, staleness,
// evaluation, alarms, messages) reads Readings only, whatever the bus speaks.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "dexmon/can/frame_source.hpp"
#include "dxm_e2e.h"

namespace dexmon::adapter {

// Node slots every adapter maps its nodes to: the joints' nodes 0..5 (joints 1..6), then the
// pressure and temperature source (the alarms' per-node instances 1..6 and 16).
constexpr int kNodeSlots = 7;
constexpr int kPressureNode = 6;

// One value the bus carried, in SI units, before the YAML's encoder offset and sign.
struct Reading {
    enum Kind : uint8_t { SYNC, JOINT, MOTOR, PRESSURE, NMT, EMCY };
    Kind kind = SYNC;
    uint8_t joint = 0;          // JOINT, MOTOR: 1..6
    int16_t counter = -1;       // SYNC: its counter 1..240, -1 without one
    uint16_t flags = 0;         // JOINT, MOTOR: joint_state_t.FLAG_* the frame sets (the others it leaves)
    uint16_t flags_mask = 0;    // which FLAG_* bits this frame speaks for
    double a = 0, b = 0, c = 0; // JOINT: q_rad, qd_rad_s; MOTOR: current_a, speed_rad_s, winding_temp_c;
                                // PRESSURE: pressure_pa, oil_temp_c
    bool fault = false;         // PRESSURE: sensor fault or over range; JOINT: the drive is in FAULT (CiA 402)
    uint8_t nmt = 0;            // NMT: the node's CiA 301 state (0 boot-up, 4 stopped, 5 operational, 127 pre-op)
    uint16_t code = 0;          // EMCY: the CiA 301 error code (0x0000: error reset)
    uint8_t error_register = 0; // EMCY: the node's 0x1001
};

// What one frame is: its message slot (-1: no message the adapter knows), its sender's node
// slot (-1: none), its verdict (dxm_e2e.h's names; an adapter without E2E protection says OK
// or INVALID) and the readings it carries.
struct Decoded {
    static constexpr int kMaxReadings = 8;
    int slot = -1;
    int node = -1;
    dxm_e2e_verdict_t verdict = DXM_E2E_INVALID;
    uint8_t lost = 0; // frames inferred lost before this one (OK_SOME_LOST)
    int n = 0;
    std::array<Reading, kMaxReadings> r{};
    bool accepted() const { return dxm_e2e_accepted(verdict); }
};

// A message the adapter counts (STATUS's per-message arrays, in this order).
struct MessageInfo {
    uint32_t can_id = 0; // 11- or 29-bit
    bool extended = false;
    std::string name; // "JOINT_STATE_3", "TPDO1 node 3", "JNT3_STATE"
};

// A node the adapter watches, in node-slot order (kNodeSlots of them).
struct NodeInfo {
    int32_t id = 0; // its CAN node id (STATUS node_id), 0 when the protocol has none
    std::string name;
    // Liveness: a heartbeat (NMT readings) judged after its first one (CiA 301), else any
    // accepted frame of the node.
    bool heartbeat = true;
    // CiA 301 heartbeat consumer: never lost before its first heartbeat (else also lost when
    // it sends frames but no heartbeat).
    bool lost_only_after_heartbeat = false;
    int64_t lost_after_us = 0; // lost this long after its last heartbeat; 0: bus.node_lost_s
};

class Adapter {
public:
    virtual ~Adapter() = default;
    virtual const char* name() const = 0; // "dexmon", "canopen", "dbc" (STATUS source line)
    virtual const std::vector<MessageInfo>& messages() const = 0;
    virtual const std::vector<NodeInfo>& nodes() const = 0;
    // The hot path: one data frame (not an error frame) into `out`; allocates nothing.
    virtual void decode(const can::Frame& f, Decoded& out) noexcept = 0;
    // Forget every frame seen (a new start of the monitor).
    virtual void reset() noexcept = 0;
};

} // namespace dexmon::adapter
