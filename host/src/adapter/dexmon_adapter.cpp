// The dexmon protocol's input adapter (dexmon_adapter.hpp): verdicts and readings per frame.
#include "dexmon/adapter/dexmon_adapter.hpp"

#include "dexmon_joint_state_t.h"

namespace dexmon::adapter {
namespace {

bool nmt_known(uint8_t s)
{
    return s == DXM_NMT_BOOTUP || s == DXM_NMT_STOPPED || s == DXM_NMT_OPERATIONAL || s == DXM_NMT_PRE_OPERATIONAL;
}

std::string message_name(uint32_t id)
{
    const dxm_class_t c = dxm_classify(uint16_t(id));
    switch (c.kind) {
    case DXM_KIND_SYNC: return "SYNC";
    case DXM_KIND_JOINT_STATE: return "JOINT_STATE_" + std::to_string(c.index);
    case DXM_KIND_JOINT_MOTOR: return "JOINT_MOTOR_" + std::to_string(c.index);
    case DXM_KIND_PRESSURE: return "PRESSURE";
    case DXM_KIND_HEARTBEAT: return "HEARTBEAT_" + std::to_string(c.index);
    default: return "?";
    }
}

constexpr uint16_t kStateFlags = DEXMON_JOINT_STATE_T_FLAG_ENCODER_FAULT | DEXMON_JOINT_STATE_T_FLAG_MOTOR_ENABLED |
                                 DEXMON_JOINT_STATE_T_FLAG_OVER_TEMPERATURE | DEXMON_JOINT_STATE_T_FLAG_LIMIT_SWITCH;
constexpr uint16_t kMotorFlags = DEXMON_JOINT_STATE_T_FLAG_OVERCURRENT | DEXMON_JOINT_STATE_T_FLAG_DRIVER_FAULT;

} // namespace

DexmonAdapter::DexmonAdapter()
{
    for (uint16_t id : dxm_protocol_ids) messages_.push_back({id, false, message_name(id)});
    for (uint8_t n : dxm_node_ids)
        nodes_.push_back({n, n == DXM_NODE_PRESSURE ? "pressure node" : "joint node " + std::to_string(n), true});
}

void DexmonAdapter::reset() noexcept
{
    e2e_ = {};
    last_sync_ = 0;
}

void DexmonAdapter::decode(const can::Frame& f, Decoded& d) noexcept
{
    d.n = 0;
    d.lost = 0;
    d.node = -1;
    d.verdict = DXM_E2E_INVALID;
    // a 29-bit id, a remote, FD or XL frame: none is the protocol's
    d.slot = f.is_extended || f.format != can::FrameFormat::CLASSIC ? -1 : dxm_id_slot(uint16_t(f.id));
    if (d.slot < 0) return;
    dxm_frame_t df;
    df.id = uint16_t(f.id);
    df.dlc = f.dlc;
    for (int i = 0; i < 8; ++i) df.data[i] = f.data[i];
    const dxm_class_t cls = dxm_classify(df.id);
    if (cls.kind == DXM_KIND_SYNC) return sync(df, d);
    d.node = dxm_node_slot(cls.index);
    if (cls.kind == DXM_KIND_HEARTBEAT) return heartbeat(df, d);
    protected_frame(cls.kind, cls.index, df, d);
}

void DexmonAdapter::sync(const dxm_frame_t& df, Decoded& d) noexcept
{
    dxm_sync_t s;
    if (dxm_unpack_sync(&df, &s) != DXM_OK) return; // INVALID
    if (last_sync_ == 0) {
        d.verdict = DXM_E2E_OK;
    } else {
        const int delta = int(dxm_sync_steps(last_sync_, s.counter));
        d.verdict = delta == 0 ? DXM_E2E_REPEATED : delta == 1 ? DXM_E2E_OK : DXM_E2E_OK_SOME_LOST;
        if (delta > 1) d.lost = uint8_t(delta - 1);
    }
    if (!d.accepted()) return;
    last_sync_ = s.counter;
    Reading r;
    r.kind = Reading::SYNC;
    r.counter = s.counter;
    d.r[size_t(d.n++)] = r;
}

void DexmonAdapter::heartbeat(const dxm_frame_t& df, Decoded& d) noexcept
{
    dxm_heartbeat_t h;
    if (dxm_unpack_heartbeat(&df, &h) != DXM_OK || !nmt_known(h.nmt_state)) return; // INVALID
    d.verdict = DXM_E2E_OK;
    Reading r;
    r.kind = Reading::NMT;
    r.nmt = h.nmt_state;
    d.r[size_t(d.n++)] = r;
}

void DexmonAdapter::protected_frame(dxm_kind_t kind, uint8_t index, const dxm_frame_t& df, Decoded& d) noexcept
{
    d.verdict = dxm_e2e_check(&e2e_[size_t(d.slot)], &df, &d.lost);
    if (!d.accepted()) return;
    Reading r;
    int rc = DXM_OK;
    if (kind == DXM_KIND_JOINT_STATE) {
        dxm_joint_state_t js;
        rc = dxm_unpack_joint_state(&df, &js);
        r.kind = Reading::JOINT;
        r.joint = index;
        r.a = dxm_counts_to_rad(js.position_counts);
        r.b = dxm_velocity_to_rad_s(js.velocity_e4rad_s);
        r.flags_mask = kStateFlags;
        r.flags = uint16_t((js.encoder_fault ? DEXMON_JOINT_STATE_T_FLAG_ENCODER_FAULT : 0) |
                           (js.motor_enabled ? DEXMON_JOINT_STATE_T_FLAG_MOTOR_ENABLED : 0) |
                           (js.over_temperature ? DEXMON_JOINT_STATE_T_FLAG_OVER_TEMPERATURE : 0) |
                           (js.limit_switch ? DEXMON_JOINT_STATE_T_FLAG_LIMIT_SWITCH : 0));
    } else if (kind == DXM_KIND_JOINT_MOTOR) {
        dxm_joint_motor_t jm;
        rc = dxm_unpack_joint_motor(&df, &jm);
        r.kind = Reading::MOTOR;
        r.joint = index;
        r.a = dxm_current_to_a(jm.current_ma);
        r.b = dxm_motor_speed_to_rad_s(jm.speed_e1rad_s);
        r.c = dxm_winding_temp_to_c(jm.winding_temp_e1c);
        r.flags_mask = kMotorFlags;
        r.flags = uint16_t((jm.overcurrent ? DEXMON_JOINT_STATE_T_FLAG_OVERCURRENT : 0) |
                           (jm.driver_fault ? DEXMON_JOINT_STATE_T_FLAG_DRIVER_FAULT : 0));
    } else {
        dxm_pressure_t pr;
        rc = dxm_unpack_pressure(&df, &pr);
        r.kind = Reading::PRESSURE;
        r.a = dxm_kpa_to_pa(pr.pressure_kpa);
        r.b = dxm_oil_temp_to_c(pr.oil_temp_e2c);
        r.fault = pr.sensor_fault || pr.over_range;
    }
    if (rc != DXM_OK) { // cannot happen after a good E2E check
        d.verdict = DXM_E2E_INVALID;
        return;
    }
    d.r[0] = r;
    d.n = 1;
}

} // namespace dexmon::adapter
