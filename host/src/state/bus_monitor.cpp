// BusMonitor: the adapter's verdicts counted per message, nodes, CAN error state.
#include "dexmon/state/bus_monitor.hpp"

#include <linux/can/error.h>

namespace dexmon::state {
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

} // namespace

BusMonitor::BusMonitor(adapter::Adapter& a, int64_t node_lost_us)
    : adapter_(a), node_lost_us_(node_lost_us), counts_(a.messages().size())
{
    reset_nodes();
}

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

const adapter::Decoded& BusMonitor::on_frame(const can::Frame& f) noexcept
{
    start(f.rx_us);
    ++frames_total_;
    if (f.is_error) {
        error_frame(f);
        d_.slot = d_.node = -1;
        d_.n = 0;
        d_.verdict = DXM_E2E_INVALID;
        return d_;
    }
    if (bus_state_ == BusState::UNKNOWN || bus_state_ == BusState::BUS_OFF) bus_state_ = BusState::ERROR_ACTIVE;
    adapter_.decode(f, d_);
    if (d_.slot < 0) {
        ++unknown_;
        return d_;
    }
    count(counts_[size_t(d_.slot)], d_.verdict, d_.lost);
    if (!d_.accepted() || d_.node < 0) return d_;
    heard(d_.node, f.rx_us);
    for (int i = 0; i < d_.n; ++i)
        if (d_.r[size_t(i)].kind == adapter::Reading::NMT) {
            const size_t n = size_t(d_.node);
            hb_seen_[n] = true;
            last_hb_us_[n] = f.rx_us;
            nmt_[n] = int8_t(d_.r[size_t(i)].nmt);
        }
    return d_;
}

int64_t BusMonitor::node_lost_at_us(int slot) const noexcept
{
    const int64_t own = adapter_.nodes()[size_t(slot)].lost_after_us;
    return (hb_seen_[size_t(slot)] ? last_hb_us_[size_t(slot)]
            : heard_[size_t(slot)] ? first_us_[size_t(slot)]
                                   : start_us_) +
           (own > 0 ? own : node_lost_us_);
}

bool BusMonitor::node_lost(int slot, int64_t now_us) const noexcept
{
    if (!started_ || !heard_[size_t(slot)]) return false;
    if (!hb_seen_[size_t(slot)] && adapter_.nodes()[size_t(slot)].lost_only_after_heartbeat) return false;
    return now_us > node_lost_at_us(slot);
}

int64_t BusMonitor::e2e_errors() const noexcept
{
    int64_t n = 0;
    for (const IdCounts& c : counts_) n += c.dropped() + c.lost;
    return n;
}

} // namespace dexmon::state
