// The CANopen CiA 402 / 404 input adapter (canopen_adapter.hpp): the nodes' PDO mappings and
// scaling from their DCFs, then verdicts and readings per frame.
#include "dexmon/adapter/canopen_adapter.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>

#include "dexmon/util/config_error.hpp"
#include "dexmon_joint_state_t.h"
#include "dxm_frames.h"

namespace dexmon::adapter {
namespace {

constexpr uint16_t kStateFlags = DEXMON_JOINT_STATE_T_FLAG_ENCODER_FAULT | DEXMON_JOINT_STATE_T_FLAG_MOTOR_ENABLED |
                                 DEXMON_JOINT_STATE_T_FLAG_OVER_TEMPERATURE | DEXMON_JOINT_STATE_T_FLAG_LIMIT_SWITCH |
                                 DEXMON_JOINT_STATE_T_FLAG_DRIVER_FAULT;

std::string hex(uint32_t v, int digits)
{
    char b[16];
    std::snprintf(b, sizeof b, "0x%0*X", digits, v);
    return b;
}

CanopenAdapter::Role joint_role(uint16_t index, uint8_t sub)
{
    if (sub != 0) return CanopenAdapter::Role::NONE;
    switch (index) {
    case 0x6041: return CanopenAdapter::Role::STATUSWORD;
    case 0x6064: return CanopenAdapter::Role::POSITION;
    case 0x606C: return CanopenAdapter::Role::VELOCITY;
    case 0x6078: return CanopenAdapter::Role::CURRENT;
    default: return CanopenAdapter::Role::NONE;
    }
}

int group_of(CanopenAdapter::Role r)
{
    switch (r) {
    case CanopenAdapter::Role::STATUSWORD:
    case CanopenAdapter::Role::POSITION:
    case CanopenAdapter::Role::VELOCITY: return CanopenAdapter::kJointGroup;
    case CanopenAdapter::Role::CURRENT: return CanopenAdapter::kMotorGroup;
    case CanopenAdapter::Role::PRESSURE:
    case CanopenAdapter::Role::TEMPERATURE:
    case CanopenAdapter::Role::STATUS: return CanopenAdapter::kEnvGroup;
    default: return -1;
    }
}

// A mapped object's raw value from a little-endian payload, as a double.
double field(const PdoEntry& e, const uint8_t* data) noexcept
{
    uint64_t all = 0;
    for (int i = 7; i >= 0; --i) all = all << 8 | data[i];
    uint64_t v = e.bits >= 64 ? all >> e.offset : (all >> e.offset) & ((uint64_t(1) << e.bits) - 1);
    if (e.is_float && e.bits == 32) {
        const uint32_t w = uint32_t(v);
        float x;
        std::memcpy(&x, &w, sizeof x);
        return double(x);
    }
    if (e.is_float) {
        double x;
        std::memcpy(&x, &v, sizeof x);
        return x;
    }
    if (e.is_signed && e.bits < 64 && (v >> (e.bits - 1)) & 1u) return double(int64_t(v | (~uint64_t(0) << e.bits)));
    return e.is_signed ? double(int64_t(v)) : double(v);
}

bool nmt_known(uint8_t s)
{
    return s == DXM_NMT_BOOTUP || s == DXM_NMT_STOPPED || s == DXM_NMT_OPERATIONAL || s == DXM_NMT_PRE_OPERATIONAL;
}

// CiA 402 statusword -> joint_state_t flags (canopen_adapter.hpp).
uint16_t drive_flags(uint16_t sw, bool& fault) noexcept
{
    fault = (sw & 0x4F) == 0x08 || (sw & 0x4F) == 0x0F; // FAULT, fault reaction active
    uint16_t f = 0;
    if ((sw & 0x6F) == 0x27) f |= DEXMON_JOINT_STATE_T_FLAG_MOTOR_ENABLED;
    if (fault) f |= DEXMON_JOINT_STATE_T_FLAG_ENCODER_FAULT | DEXMON_JOINT_STATE_T_FLAG_DRIVER_FAULT;
    if (sw & 0x0080) f |= DEXMON_JOINT_STATE_T_FLAG_OVER_TEMPERATURE;
    if (sw & 0x0800) f |= DEXMON_JOINT_STATE_T_FLAG_LIMIT_SWITCH;
    return f;
}

} // namespace

const char* emcy_name(uint16_t code) noexcept
{
    struct Named {
        uint16_t code;
        const char* name;
    };
    static const Named kCodes[] = {
        {0x0000, "error reset or no error"},
        {0x1000, "generic error"},
        {0x2310, "continuous over current"},
        {0x2320, "short circuit at outputs"},
        {0x3210, "DC link over-voltage"},
        {0x3220, "DC link under-voltage"},
        {0x4210, "excess temperature device"},
        {0x4310, "excess temperature drive"},
        {0x5530, "data storage error"},
        {0x6100, "internal software"},
        {0x7121, "motor blocked"},
        {0x7305, "incremental sensor 1 fault"},
        {0x7306, "incremental sensor 2 fault"},
        {0x8110, "CAN overrun"},
        {0x8120, "CAN in error passive mode"},
        {0x8130, "life guard or heartbeat error"},
        {0x8140, "recovered from bus off"},
        {0x8210, "PDO not processed due to length error"},
        {0x8611, "following error"},
        {0x9000, "external error"},
    };
    for (const Named& n : kCodes)
        if (n.code == code) return n.name;
    static const char* const kClasses[16] = {"error reset or no error",
                                             "generic",
                                             "current",
                                             "voltage",
                                             "temperature",
                                             "device hardware",
                                             "device software",
                                             "additional modules",
                                             "monitoring",
                                             "external error",
                                             "reserved",
                                             "reserved",
                                             "reserved",
                                             "reserved",
                                             "reserved",
                                             "device specific"};
    return (code >> 8) == 0xFF ? "device specific" : kClasses[code >> 12];
}

CanopenAdapter::CanopenAdapter(const CanopenConfig& cfg)
{
    slot_of_.fill(-1);
    add_message(0x080, "SYNC", {Kind::SYNC, -1, -1});
    std::array<std::pair<std::string, const CanopenNodeConfig*>, kJoints> joints{};
    for (const auto& kv : cfg.joints)
        if (kv.second.joint >= 1 && kv.second.joint <= kJoints)
            joints[size_t(kv.second.joint - 1)] = {kv.first, &kv.second};
    for (int j = 0; j < kJoints; ++j) {
        if (!joints[size_t(j)].second)
            throw ConfigError("bus.canopen.joints: no node for joint " + std::to_string(j + 1));
        add_node(j, joints[size_t(j)].first, *joints[size_t(j)].second, j + 1);
    }
    add_node(kPressureNode, "pressure", cfg.pressure, 0);
}

void CanopenAdapter::add_message(uint32_t id, const std::string& name, Ref r)
{
    if (slot_of_[id] >= 0)
        throw ConfigError(name + ": COB-ID " + hex(id, 3) + " is also " + messages_[size_t(slot_of_[id])].name);
    slot_of_[id] = int16_t(messages_.size());
    messages_.push_back({id, false, name});
    refs_.push_back(r);
}

void CanopenAdapter::add_node(int slot, const std::string& name, const CanopenNodeConfig& c, int joint)
{
    const ObjectDictionary od(c.file, c.node_id);
    Node& n = node_[size_t(slot)];
    n.joint = joint;
    std::vector<Entry*> entries;
    n.pdos.reserve(od.tpdos().size());
    for (const Tpdo& t : od.tpdos()) {
        Pdo p;
        p.bytes = t.bytes;
        for (const PdoEntry& e : t.map) p.entries.push_back({e, joint ? joint_role(e.index, e.sub) : Role::NONE, 1.0});
        n.pdos.push_back(std::move(p));
    }
    for (Pdo& p : n.pdos)
        for (Entry& e : p.entries) {
            entries.push_back(&e);
            n.statusword |= e.role == Role::STATUSWORD;
        }
    if (joint)
        joint_scaling(od, n, entries);
    else
        env_scaling(od, entries);
    for (size_t i = 0; i < n.pdos.size(); ++i) {
        Pdo& p = n.pdos[i];
        for (const Entry& e : p.entries)
            if (group_of(e.role) >= 0) p.groups = uint8_t(p.groups | 1u << group_of(e.role));
        if (!p.groups) continue;
        if (i >= 32)
            throw ConfigError(od.path() + ": TPDO" + std::to_string(od.tpdos()[i].number) + ": at most 32 TPDOs");
        for (int g = 0; g < kGroups; ++g)
            if (p.groups & (1u << g)) {
                n.sync_group[size_t(g)] =
                    (n.group[size_t(g)] == 0 || n.sync_group[size_t(g)]) && od.tpdos()[i].synchronous();
                n.group[size_t(g)] |= 1u << i;
            }
        add_message(od.tpdos()[i].cob_id,
                    "TPDO" + std::to_string(od.tpdos()[i].number) + " node " + std::to_string(od.node_id()),
                    {Kind::TPDO, int8_t(slot), int16_t(i)});
    }
    const int id = od.node_id();
    add_message(uint32_t(0x080 + id), "EMCY node " + std::to_string(id), {Kind::EMCY, int8_t(slot), -1});
    add_message(uint32_t(0x700 + id), "HEARTBEAT node " + std::to_string(id), {Kind::HEARTBEAT, int8_t(slot), -1});
    NodeInfo info;
    info.id = id;
    info.name = name + " (node " + std::to_string(id) + ")";
    info.lost_only_after_heartbeat = true;
    info.lost_after_us = std::llround(c.heartbeat_timeout_s * 1e6);
    nodes_.push_back(info);
}

void CanopenAdapter::joint_scaling(const ObjectDictionary& od, Node& n, std::vector<Entry*>& entries)
{
    bool have_q = false, have_qd = false;
    for (const Entry* e : entries) {
        have_q |= e->role == Role::POSITION;
        have_qd |= e->role == Role::VELOCITY;
    }
    if (!have_q || !have_qd)
        throw ConfigError(od.path() + ": no TPDO maps " + (have_q ? "0x606C velocity" : "0x6064 position") +
                          " actual value (a joint's drive must send both)");
    const double inc = double(od.integer(0x608F, 1, "encoder increments, to scale 0x6064"));
    const double inc_revs = double(od.integer(0x608F, 2, "motor revolutions of 0x608F.1"));
    const double motor = double(od.integer(0x6091, 1, "gear ratio motor revolutions"));
    const double shaft = double(od.integer(0x6091, 2, "gear ratio shaft revolutions"));
    if (!(inc > 0 && inc_revs > 0 && motor > 0 && shaft > 0))
        throw ConfigError(od.path() + ": the scaling objects 0x608F and 0x6091 must be > 0");
    n.gear = motor / shaft;
    const double rad_per_inc = 2 * M_PI * inc_revs / inc / n.gear;
    double a_per_pm = 0;
    for (Entry* e : entries) {
        if (e->role == Role::CURRENT && a_per_pm == 0)
            a_per_pm = double(od.integer(0x6075, 0, "motor rated current, to scale 0x6078")) * 1e-6;
        e->scale = e->role == Role::POSITION || e->role == Role::VELOCITY ? rad_per_inc
                   : e->role == Role::CURRENT                             ? a_per_pm
                                                                          : 1.0;
    }
}

// The CiA 404 channels: which is the pressure, which the temperature, and their scales.
void CanopenAdapter::env_scaling(const ObjectDictionary& od, std::vector<Entry*>& entries)
{
    int p_ch = 0, t_ch = 0;
    for (Entry* e : entries) {
        const uint16_t ix = e->e.index;
        if (ix == 0x6150) e->role = Role::STATUS;
        if (ix != 0x9130 && ix != 0x7130 && ix != 0x6130) continue;
        const uint32_t unit = uint32_t(od.integer(0x6131, e->e.sub, "the channel's SI unit"));
        const int prefix = int(int8_t(unit >> 24));
        const uint8_t u = uint8_t(unit >> 16);
        const double digits = ix == 0x6130 ? 0.0 : double(od.integer(0x6132, e->e.sub, "the channel's decimal digits"));
        const double step = std::pow(10.0, prefix - digits);
        if (u == 0x4E || u == 0x22) {
            e->role = Role::PRESSURE;
            e->scale = step * (u == 0x4E ? 1e5 : 1.0);
            p_ch = e->e.sub;
        } else if (u == 0x2D && prefix == 0) {
            e->role = Role::TEMPERATURE;
            e->scale = step;
            t_ch = e->e.sub;
        }
    }
    for (Entry* e : entries)
        if (e->role == Role::STATUS && e->e.sub != p_ch) e->role = Role::NONE;
    if (!p_ch || !t_ch)
        throw ConfigError(od.path() + ": no TPDO maps a process value (0x9130, 0x7130, 0x6130) in " +
                          (p_ch ? "degC (0x6131 unit 0x002D0000)" : "bar or Pa (0x6131 unit 0x004E0000, 0x00220000)"));
}

void CanopenAdapter::reset() noexcept
{
    for (Live& l : state_) l = Live{};
    last_sync_ = 0;
}

void CanopenAdapter::decode(const can::Frame& f, Decoded& d) noexcept
{
    d.n = 0;
    d.lost = 0;
    d.node = -1;
    d.verdict = DXM_E2E_INVALID;
    d.slot = f.is_extended || f.format != can::FrameFormat::CLASSIC || f.id > 0x7FF ? -1 : slot_of_[f.id];
    if (d.slot < 0) return;
    const Ref& r = refs_[size_t(d.slot)];
    d.node = r.node;
    switch (r.kind) {
    case Kind::SYNC: return sync(f, d);
    case Kind::TPDO: return tpdo(r, f, d);
    case Kind::EMCY: return emcy(f, d);
    case Kind::HEARTBEAT: return heartbeat(f, d);
    }
}

void CanopenAdapter::sync(const can::Frame& f, Decoded& d) noexcept
{
    Reading r;
    r.kind = Reading::SYNC;
    if (f.dlc == 1) {
        const uint8_t c = f.data[0];
        if (c == 0 || c > DXM_SYNC_COUNTER_MAX) return; // INVALID
        const int delta = last_sync_ == 0 ? 1 : int(dxm_sync_steps(last_sync_, c));
        if (delta == 0) {
            d.verdict = DXM_E2E_REPEATED;
            return;
        }
        d.verdict = delta == 1 ? DXM_E2E_OK : DXM_E2E_OK_SOME_LOST;
        if (delta > 1) d.lost = uint8_t(delta - 1);
        last_sync_ = c;
        r.counter = c;
    } else if (f.dlc == 0) {
        d.verdict = DXM_E2E_OK;
    } else {
        return;
    }
    for (int s = 0; s < kNodeSlots; ++s)
        for (int g = 0; g < kGroups; ++g)
            if (node_[size_t(s)].sync_group[size_t(g)]) state_[size_t(s)].got[size_t(g)] = 0;
    d.r[size_t(d.n++)] = r;
}

void CanopenAdapter::tpdo(const Ref& r, const can::Frame& f, Decoded& d) noexcept
{
    const Node& n = node_[size_t(r.node)];
    const Pdo& p = n.pdos[size_t(r.pdo)];
    if (f.dlc < p.bytes) return; // INVALID
    d.verdict = DXM_E2E_OK;
    Live& l = state_[size_t(r.node)];
    for (const Entry& e : p.entries) {
        if (e.role == Role::NONE) continue;
        const double v = field(e.e, f.data);
        switch (e.role) {
        case Role::STATUSWORD: l.statusword = uint16_t(v); break;
        case Role::POSITION: l.q = v * e.scale; break;
        case Role::VELOCITY: l.qd = v * e.scale; break;
        case Role::CURRENT: l.current = v * e.scale; break;
        case Role::PRESSURE: l.pressure = v * e.scale; break;
        case Role::TEMPERATURE: l.temperature = v * e.scale; break;
        case Role::STATUS: l.status = uint8_t(v); break;
        case Role::NONE: break;
        }
    }
    for (int g = 0; g < kGroups; ++g) {
        if (!(p.groups & (1u << g))) continue;
        l.got[size_t(g)] |= 1u << r.pdo;
        if (l.got[size_t(g)] == n.group[size_t(g)]) emit(r.node, g, d);
    }
}

void CanopenAdapter::emit(int slot, int group, Decoded& d) noexcept
{
    const Node& n = node_[size_t(slot)];
    Live& l = state_[size_t(slot)];
    l.got[size_t(group)] = 0;
    Reading r;
    r.joint = uint8_t(n.joint);
    if (group == kJointGroup) {
        r.kind = Reading::JOINT;
        r.a = l.q;
        r.b = l.qd;
        if (n.statusword) r.flags = drive_flags(l.statusword, r.fault);
        r.flags_mask = n.statusword ? kStateFlags : 0;
    } else if (group == kMotorGroup) {
        r.kind = Reading::MOTOR;
        r.a = l.current;
        r.b = l.qd * n.gear;
    } else {
        r.kind = Reading::PRESSURE;
        r.a = l.pressure;
        r.b = l.temperature;
        r.fault = (l.status & 0x07) != 0;
    }
    d.r[size_t(d.n++)] = r;
}

void CanopenAdapter::emcy(const can::Frame& f, Decoded& d) noexcept
{
    if (f.dlc != 8) return; // INVALID
    d.verdict = DXM_E2E_OK;
    Live& l = state_[size_t(d.node)];
    ++l.emcy;
    l.last_code = uint16_t(f.data[0] | f.data[1] << 8);
    Reading r;
    r.kind = Reading::EMCY;
    r.joint = uint8_t(node_[size_t(d.node)].joint);
    r.code = l.last_code;
    r.error_register = f.data[2];
    d.r[size_t(d.n++)] = r;
}

void CanopenAdapter::heartbeat(const can::Frame& f, Decoded& d) noexcept
{
    if (f.dlc != 1 || !nmt_known(f.data[0])) return; // INVALID
    d.verdict = DXM_E2E_OK;
    Reading r;
    r.kind = Reading::NMT;
    r.nmt = f.data[0];
    d.r[size_t(d.n++)] = r;
}

} // namespace dexmon::adapter
