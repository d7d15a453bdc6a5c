// The input adapter of this project's own protocol (doc/PROTOCOL.md, firmware/protocol): ids,
// E2E verdicts (counter + CRC), SYNC counter and HEARTBEAT checks, the frames' decoding.
//
// Verdicts: SYNC (0x080): DLC != 1 or counter 0 / > 240 -> INVALID; first -> OK; the counter
// of the last accepted -> REPEATED; the next (240 -> 1) -> OK; else OK_SOME_LOST with lost =
// the SYNCs between. HEARTBEAT: DLC != 1 or an NMT state outside {0x00, 0x04, 0x05, 0x7F} ->
// INVALID. JOINT_STATE / JOINT_MOTOR / PRESSURE: dxm_e2e_check (dxm_e2e.h). Readings: q and qd
// of the encoder in rad, rad/s; the motor's current, speed, winding temperature; pressure Pa
// (gauge) and oil temperature.
#pragma once
#include <array>

#include "dexmon/adapter/input.hpp"
#include "dxm_frames.h"

namespace dexmon::adapter {

class DexmonAdapter final : public Adapter {
public:
    DexmonAdapter();
    const char* name() const override { return "dexmon"; }
    const std::vector<MessageInfo>& messages() const override { return messages_; }
    const std::vector<NodeInfo>& nodes() const override { return nodes_; }
    void decode(const can::Frame& f, Decoded& out) noexcept override;
    void reset() noexcept override;

private:
    void sync(const dxm_frame_t& df, Decoded& d) noexcept;
    void heartbeat(const dxm_frame_t& df, Decoded& d) noexcept;
    void protected_frame(dxm_kind_t kind, uint8_t index, const dxm_frame_t& df, Decoded& d) noexcept;

    std::vector<MessageInfo> messages_;
    std::vector<NodeInfo> nodes_;
    std::array<dxm_e2e_rx_t, DXM_NUM_IDS> e2e_{};
    uint8_t last_sync_ = 0; // 0: none yet
};

} // namespace dexmon::adapter
