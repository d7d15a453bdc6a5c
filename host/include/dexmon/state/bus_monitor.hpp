// Per-frame bookkeeping of the arm's bus: the input adapter's verdicts counted per message,
// the nodes' heartbeats, states and node-lost timing, the CAN error state. Pure.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "dexmon/adapter/input.hpp"
#include "dexmon/alarm/inputs.hpp"
#include "dexmon/can/frame_source.hpp"
#include "dexmon/model/joints.hpp"
#include "dxm_frames.h"

namespace dexmon::state {

// Node slots: adapter/input.hpp's (the joints' nodes, then the pressure source), which the
// alarm inputs' per-node arrays follow.
constexpr int kNumNodes = adapter::kNodeSlots;
static_assert(kNumNodes == alarm::kInputNodes && int(DXM_NUM_JOINTS) == kJoints && int(DXM_NUM_NODES) == kNumNodes,
              "the nodes and joints of the protocols are the alarm inputs' and the model's");

struct IdCounts {
    int64_t ok = 0, ok_some_lost = 0, lost = 0, repeated = 0, wrong_crc = 0, invalid = 0;
    int64_t dropped() const { return repeated + wrong_crc + invalid; }
};

enum class BusState : int8_t { ERROR_ACTIVE = 0, ERROR_WARNING = 1, ERROR_PASSIVE = 2, BUS_OFF = 3, UNKNOWN = 4 };

// The bus as a whole, whatever its protocol: each data frame goes to the input adapter, whose
// verdict is counted per message slot; the nodes' liveness from their frames; the CAN error
// state from error frames (Frame::is_error, SocketCAN classes):
//   CAN_ERR_BUSOFF -> BUS_OFF; CAN_ERR_CRTL with *_PASSIVE -> ERROR_PASSIVE, with *_WARNING ->
//   ERROR_WARNING, with CAN_ERR_CRTL_ACTIVE -> ERROR_ACTIVE; CAN_ERR_RESTARTED -> ERROR_ACTIVE;
//   CAN_ERR_CRTL_RX_OVERFLOW counts a controller overflow. A data frame received in UNKNOWN
//   (the start) or BUS_OFF (the controller is receiving again) -> ERROR_ACTIVE.
// Node heard: a node's first accepted frame after start; until then it is awaited (CiA 301:
//   a heartbeat consumer starts with the producer's first message) and never lost.
// Node lost: a heard node is lost when more than node_lost_us (its NodeInfo::lost_after_us
//   when set) passed since its last heartbeat (an accepted NMT reading), or since its first
//   frame if it never sent one (never, for a node lost_only_after_heartbeat: CiA 301).
//   node_lost_at_us of a node never heard counts from the monitor's start.
class BusMonitor {
public:
    // The adapter outlives the monitor; its message and node lists size the counts.
    explicit BusMonitor(adapter::Adapter& a, int64_t node_lost_us = 3000000);
    void set_node_lost_us(int64_t us) { node_lost_us_ = us; }
    // The monitor's start (node-lost timing); the first frame or tick sets it otherwise.
    void start(int64_t now_us) noexcept;

    // Judge one frame received at f.rx_us; what the adapter made of it (no slot, no
    // readings for an error frame or a frame of no known message).
    const adapter::Decoded& on_frame(const can::Frame& f) noexcept;

    bool node_lost(int slot, int64_t now_us) const noexcept;
    // When node `slot` is (or will be) lost: last heartbeat (or first frame, or start) + node_lost_us.
    int64_t node_lost_at_us(int slot) const noexcept;
    // Seconds since node `slot`'s last accepted heartbeat at now_us; -1 before its first.
    double heartbeat_age_s(int slot, int64_t now_us) const noexcept
    {
        return hb_seen_[size_t(slot)] ? double(now_us - last_hb_us_[size_t(slot)]) * 1e-6 : -1.0;
    }
    bool node_heard(int slot) const noexcept { return heard_[size_t(slot)]; }
    // Rx time of the last accepted frame of any node, -1 before the first.
    int64_t last_node_frame_us() const noexcept { return last_node_us_; }
    int8_t node_nmt_state(int slot) const noexcept { return nmt_[size_t(slot)]; } // -1 never seen

    const adapter::Adapter& adapter() const noexcept { return adapter_; }
    const std::vector<IdCounts>& counts() const noexcept { return counts_; } // per message slot
    int64_t frames_total() const noexcept { return frames_total_; }
    int64_t frames_unknown_id() const noexcept { return unknown_; }
    int64_t error_frames() const noexcept { return error_frames_; }
    int64_t controller_overflows() const noexcept { return ctrl_overflows_; }
    // Frames dropped by E2E plus frames inferred lost, over every message (E2E_ERRORS alarm).
    int64_t e2e_errors() const noexcept;
    BusState bus_state() const noexcept { return bus_state_; }

private:
    void reset_nodes();
    void heard(int slot, int64_t rx_us) noexcept;
    void error_frame(const can::Frame& f) noexcept;

    adapter::Adapter& adapter_;
    adapter::Decoded d_;
    int64_t node_lost_us_;
    bool started_ = false;
    int64_t start_us_ = 0;
    std::vector<IdCounts> counts_;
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
