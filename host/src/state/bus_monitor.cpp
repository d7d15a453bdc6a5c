// BusMonitor: E2E verdicts and counts per id, SYNC check, nodes, CAN error state.
#include "dexmon/state/bus_monitor.hpp"

#include <linux/can/error.h>

namespace dexmon::state {

void BusMonitor::reset_nodes()
{
    nmt_.fill(-1);
    hb_seen_.fill(false);
    last_hb_us_.fill(0);
    heard_.fill(false);
}

void BusMonitor::heard(int slot, int64_t rx_us) noexcept
{
    if (slot < 0) return;
    if (!heard_[size_t(slot)]) {
        heard_[size_t(slot)] = true;
        first_us_[size_t(slot)] = rx_us;
    }
    if (rx_us > last_node_us_) last_node_us_ = rx_us;
}

void BusMonitor::start(int64_t now_us) noexcept
{
    if (started_) return;
    started_ = true;
    start_us_ = now_us;
}

namespace {
void count(IdCounts& c, dxm_e2e_verdict_t v, uint8_t lost)
{
    switch (v) {
    case DXM_E2E_OK: ++c.ok; break;
    case DXM_E2E_OK_SOME_LOST:
        ++c.ok_some_lost;
        c.lost += lost;
        break;
    case DXM_E2E_REPEATED: ++c.repeated; break;
    case DXM_E2E_WRONG_CRC: ++c.wrong_crc; break;
    case DXM_E2E_INVALID: ++c.invalid; break;
    }
}
bool nmt_known(uint8_t s)
{
    return s == DXM_NMT_BOOTUP || s == DXM_NMT_STOPPED || s == DXM_NMT_OPERATIONAL || s == DXM_NMT_PRE_OPERATIONAL;
}
} // namespace

// An error frame: the controller's state (SocketCAN's classes, bus_monitor.hpp).
void BusMonitor::error_frame(const can::Frame& f) noexcept
{
    ++error_frames_;
    if (f.id & CAN_ERR_CRTL) {
        const uint8_t c = f.data[1];
        if (c & CAN_ERR_CRTL_RX_OVERFLOW) ++ctrl_overflows_;
        if (c & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE))
            bus_state_ = BusState::ERROR_PASSIVE;
        else if (c & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING))
            bus_state_ = BusState::ERROR_WARNING;
        else if (c & CAN_ERR_CRTL_ACTIVE)
            bus_state_ = BusState::ERROR_ACTIVE;
    }
    if (f.id & CAN_ERR_RESTARTED) bus_state_ = BusState::ERROR_ACTIVE;
    if (f.id & CAN_ERR_BUSOFF) bus_state_ = BusState::BUS_OFF;
}

// SYNC: its counter against the last accepted one (1..240, wrapping).
void BusMonitor::judge_sync(const dxm_frame_t& df, Event& ev) noexcept
{
    if (dxm_unpack_sync(&df, &ev.sync) != DXM_OK) {
        ev.verdict = DXM_E2E_INVALID;
    } else if (last_sync_ == 0) {
        ev.verdict = DXM_E2E_OK;
    } else {
        const int delta = int(dxm_sync_steps(last_sync_, ev.sync.counter));
        if (delta == 0) {
            ev.verdict = DXM_E2E_REPEATED;
        } else if (delta == 1) {
            ev.verdict = DXM_E2E_OK;
        } else {
            ev.verdict = DXM_E2E_OK_SOME_LOST;
            ev.lost = uint8_t(delta - 1);
        }
    }
    if (dxm_e2e_accepted(ev.verdict)) last_sync_ = ev.sync.counter;
}

// HEARTBEAT: a known NMT state, the node's heartbeat time.
void BusMonitor::judge_heartbeat(const dxm_frame_t& df, int64_t rx_us, Event& ev) noexcept
{
    const bool ok = dxm_unpack_heartbeat(&df, &ev.heartbeat) == DXM_OK && nmt_known(ev.heartbeat.nmt_state);
    ev.verdict = ok ? DXM_E2E_OK : DXM_E2E_INVALID;
    const int n = dxm_node_slot(ev.index);
    if (!ok || n < 0) return;
    hb_seen_[size_t(n)] = true;
    last_hb_us_[size_t(n)] = rx_us;
    nmt_[size_t(n)] = int8_t(ev.heartbeat.nmt_state);
}

// JOINT_STATE, JOINT_MOTOR, PRESSURE: the E2E check of their id, then their content.
void BusMonitor::judge_protected(int slot, const dxm_frame_t& df, Event& ev) noexcept
{
    ev.verdict = dxm_e2e_check(&e2e_[size_t(slot)], &df, &ev.lost);
    if (!dxm_e2e_accepted(ev.verdict)) return;
    int rc = DXM_OK;
    if (ev.kind == DXM_KIND_JOINT_STATE) rc = dxm_unpack_joint_state(&df, &ev.joint_state);
    if (ev.kind == DXM_KIND_JOINT_MOTOR) rc = dxm_unpack_joint_motor(&df, &ev.joint_motor);
    if (ev.kind == DXM_KIND_PRESSURE) rc = dxm_unpack_pressure(&df, &ev.pressure);
    if (rc != DXM_OK) ev.verdict = DXM_E2E_INVALID; // cannot happen after a good E2E check
}

Event BusMonitor::on_frame(const can::Frame& f) noexcept
{
    start(f.rx_us);
    ++frames_total_;
    Event ev;
    if (f.is_error) {
        error_frame(f);
        return ev;
    }
    if (bus_state_ == BusState::UNKNOWN || bus_state_ == BusState::BUS_OFF) bus_state_ = BusState::ERROR_ACTIVE;
    // a 29-bit id, a remote, FD or XL frame: none is the protocol's
    const int slot = f.is_extended || f.format != can::FrameFormat::CLASSIC ? -1 : dxm_id_slot(uint16_t(f.id));
    if (slot < 0) {
        ++unknown_;
        return ev;
    }
    dxm_frame_t df;
    df.id = uint16_t(f.id);
    df.dlc = f.dlc;
    for (int i = 0; i < 8; ++i) df.data[i] = f.data[i];
    const dxm_class_t cls = dxm_classify(df.id);
    ev.kind = cls.kind;
    ev.index = cls.index;
    if (cls.kind == DXM_KIND_SYNC)
        judge_sync(df, ev);
    else if (cls.kind == DXM_KIND_HEARTBEAT)
        judge_heartbeat(df, f.rx_us, ev);
    else
        judge_protected(slot, df, ev);
    ev.accepted = dxm_e2e_accepted(ev.verdict);
    count(counts_[size_t(slot)], ev.verdict, ev.lost);
    if (ev.accepted && cls.kind != DXM_KIND_SYNC) heard(dxm_node_slot(ev.index), f.rx_us);
    return ev;
}

int64_t BusMonitor::node_lost_at_us(int slot) const noexcept
{
    return (hb_seen_[slot]         ? last_hb_us_[slot]
            : heard_[size_t(slot)] ? first_us_[size_t(slot)]
                                   : start_us_) +
           node_lost_us_;
}

bool BusMonitor::node_lost(int slot, int64_t now_us) const noexcept
{
    if (!started_ || !heard_[size_t(slot)]) return false;
    return now_us > node_lost_at_us(slot);
}

int64_t BusMonitor::e2e_errors() const noexcept
{
    int64_t n = 0;
    for (const IdCounts& c : counts_) n += c.dropped() + c.lost;
    return n;
}

} // namespace dexmon::state
