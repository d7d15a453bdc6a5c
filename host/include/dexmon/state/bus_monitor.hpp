// Per-frame bookkeeping of the arm's bus: classify, E2E verdict and counts per CAN id,
// SYNC counter check, HEARTBEAT node states and node-lost timing, CAN error state. Pure.
#pragma once
#include <array>
#include <cstdint>

#include "dexmon/alarm/inputs.hpp"
#include "dexmon/can/frame_source.hpp"
#include "dexmon/model/joints.hpp"
#include "dxm_e2e.h"
#include "dxm_frames.h"

namespace dexmon::state {

// The protocol's ids and nodes, counted in the order of dxm_protocol_ids and dxm_node_ids
// (dxm_frames.h: dxm_id_slot, dxm_node_slot); the alarm inputs' per-node arrays follow it.
constexpr int kNumIds = int(DXM_NUM_IDS);
constexpr int kNumNodes = int(DXM_NUM_NODES);
static_assert(kNumNodes == alarm::kInputNodes && int(DXM_NUM_JOINTS) == kJoints,
              "the protocol's nodes and joints are the alarm inputs' and the model's");

struct IdCounts {
    int64_t ok = 0, ok_some_lost = 0, lost = 0, repeated = 0, wrong_crc = 0, invalid = 0;
    int64_t dropped() const { return repeated + wrong_crc + invalid; }
};

enum class BusState : int8_t { ERROR_ACTIVE = 0, ERROR_WARNING = 1, ERROR_PASSIVE = 2, BUS_OFF = 3, UNKNOWN = 4 };

// Verdicts for the unprotected frames (same names as dxm_e2e):
//   SYNC (0x080): DLC != 1 or counter 0 / > 240 -> INVALID; first -> OK; counter equal to the
//     last accepted -> REPEATED; next in 1..240 (240 -> 1) -> OK; else OK_SOME_LOST with
//     lost = (counter - last - 1) mod 240.
//   HEARTBEAT: DLC != 1 or an NMT state outside {0x00, 0x04, 0x05, 0x7F} -> INVALID; else OK.
// JOINT_STATE / JOINT_MOTOR / PRESSURE: dxm_e2e_check (see dxm_e2e.h).
// Unknown (frames_unknown_id, no verdict): an 11-bit id outside the protocol, a 29-bit id, a
//   remote, CAN FD or CAN XL frame (Frame::format) whatever its id.
// Error frames (Frame::is_error, SocketCAN classes):
//   CAN_ERR_BUSOFF -> BUS_OFF; CAN_ERR_CRTL with *_PASSIVE -> ERROR_PASSIVE, with *_WARNING ->
//   ERROR_WARNING, with CAN_ERR_CRTL_ACTIVE -> ERROR_ACTIVE; CAN_ERR_RESTARTED -> ERROR_ACTIVE;
//   CAN_ERR_CRTL_RX_OVERFLOW counts a controller overflow. A data frame received in UNKNOWN
//   (the start) or BUS_OFF (the controller is receiving again) -> ERROR_ACTIVE.
// Node heard: a node's first accepted frame (HEARTBEAT, or its JOINT_STATE / JOINT_MOTOR /
//   PRESSURE) after start; until then it is awaited (CiA 301: a heartbeat consumer starts
//   with the producer's first message) and never lost.
// Node lost: a heard node is lost when more than node_lost_us passed since its last HEARTBEAT
//   (verdict OK), or since its first frame if it never sent one. node_lost_at_us of a node
//   never heard counts from the monitor's start.
struct Event {
    dxm_kind_t kind = DXM_KIND_UNKNOWN;
    uint8_t index = 0; // joint 1..6, node id, 0
    dxm_e2e_verdict_t verdict = DXM_E2E_INVALID;
    bool accepted = false; // verdict OK or OK_SOME_LOST: the content may be used
    uint8_t lost = 0;
    dxm_sync_t sync{};
    dxm_joint_state_t joint_state{};
    dxm_joint_motor_t joint_motor{};
    dxm_pressure_t pressure{};
    dxm_heartbeat_t heartbeat{};
};

class BusMonitor {
public:
    explicit BusMonitor(int64_t node_lost_us = 3000000) : node_lost_us_(node_lost_us) { reset_nodes(); }
    void set_node_lost_us(int64_t us) { node_lost_us_ = us; }
    // The monitor's start (node-lost timing); the first frame or tick sets it otherwise.
    void start(int64_t now_us) noexcept;

    // Judge one frame received at f.rx_us.
    Event on_frame(const can::Frame& f) noexcept;

    bool node_lost(int slot, int64_t now_us) const noexcept;
    // When node `slot` is (or will be) lost: last heartbeat (or first frame, or start) + node_lost_us.
    int64_t node_lost_at_us(int slot) const noexcept;
    // Seconds since node `slot`'s last accepted HEARTBEAT at now_us; -1 before its first.
    double heartbeat_age_s(int slot, int64_t now_us) const noexcept
    {
        return hb_seen_[size_t(slot)] ? double(now_us - last_hb_us_[size_t(slot)]) * 1e-6 : -1.0;
    }
    bool node_heard(int slot) const noexcept { return heard_[size_t(slot)]; }
    // Rx time of the last accepted frame of any node, -1 before the first.
    int64_t last_node_frame_us() const noexcept { return last_node_us_; }
    int8_t node_nmt_state(int slot) const noexcept { return nmt_[slot]; } // -1 never seen

    const std::array<IdCounts, kNumIds>& counts() const noexcept { return counts_; }
    int64_t frames_total() const noexcept { return frames_total_; }
    int64_t frames_unknown_id() const noexcept { return unknown_; }
    int64_t error_frames() const noexcept { return error_frames_; }
    int64_t controller_overflows() const noexcept { return ctrl_overflows_; }
    // Frames dropped by E2E plus frames inferred lost, over every id (E2E_ERRORS alarm).
    int64_t e2e_errors() const noexcept;
    BusState bus_state() const noexcept { return bus_state_; }

private:
    void reset_nodes();
    void heard(int slot, int64_t rx_us) noexcept;
    void error_frame(const can::Frame& f) noexcept;
    void judge_sync(const dxm_frame_t& df, Event& ev) noexcept;
    void judge_heartbeat(const dxm_frame_t& df, int64_t rx_us, Event& ev) noexcept;
    void judge_protected(int slot, const dxm_frame_t& df, Event& ev) noexcept;
    int64_t node_lost_us_;
    bool started_ = false;
    int64_t start_us_ = 0;
    std::array<dxm_e2e_rx_t, kNumIds> e2e_{};
    std::array<IdCounts, kNumIds> counts_{};
    uint8_t last_sync_ = 0; // 0: none yet
    std::array<int64_t, kNumNodes> last_hb_us_{};
    std::array<bool, kNumNodes> hb_seen_{};
    std::array<bool, kNumNodes> heard_{};
    std::array<int64_t, kNumNodes> first_us_{};
    int64_t last_node_us_ = -1;
    std::array<int8_t, kNumNodes> nmt_{};
    int64_t frames_total_ = 0, unknown_ = 0, error_frames_ = 0, ctrl_overflows_ = 0;
    BusState bus_state_ = BusState::UNKNOWN;
};

} // namespace dexmon::state
