// The DBC input adapter (dbc_adapter.hpp): the signal map's inputs per message, verdicts, readings.
#include "dexmon/adapter/dbc_adapter.hpp"

#include <algorithm>
#include <cmath>

#include "dexmon/util/config_error.hpp"
#include "dexmon_joint_state_t.h"
#include "dxm_frames.h"

namespace dexmon::adapter {
namespace {

// joint_state_t.FLAG_* of each MapFlag (its bit order).
constexpr uint16_t kFlagBits[kMapFlags] = {
    DEXMON_JOINT_STATE_T_FLAG_ENCODER_FAULT,    DEXMON_JOINT_STATE_T_FLAG_MOTOR_ENABLED,
    DEXMON_JOINT_STATE_T_FLAG_OVER_TEMPERATURE, DEXMON_JOINT_STATE_T_FLAG_LIMIT_SWITCH,
    DEXMON_JOINT_STATE_T_FLAG_OVERCURRENT,      DEXMON_JOINT_STATE_T_FLAG_DRIVER_FAULT};

// A flag or a fault: set when the raw value is one of `when`, or not 0 without a list.
double flag_value(const MapInput& in, int64_t raw)
{
    if (in.when.empty()) return raw != 0;
    return std::find(in.when.begin(), in.when.end(), raw) != in.when.end();
}

} // namespace

DbcAdapter::DbcAdapter(DbcDatabase db, SignalMap map) : db_(std::move(db)), map_(std::move(map))
{
    for (int j = 0; j < kMapJoints; ++j) {
        const JointMap& jm = map_.joints[size_t(j)];
        NodeInputs& n = node_[j];
        n.q = add_input(jm.position, j, Role::kValue);
        n.qd = add_input(jm.velocity, j, Role::kValue);
        n.current = add_input(jm.current, j, Role::kValue);
        n.speed = add_input(jm.motor_speed, j, Role::kValue);
        n.winding = add_input(jm.winding_temp, j, Role::kValue);
        for (int k = 0; k < kMapFlags; ++k) n.flags[k] = add_input(jm.flags[size_t(k)], j, Role::kFlag);
        n.heartbeat = add_input(jm.heartbeat, j, Role::kNmt);
        const std::vector<std::string>& tx = db_.messages[size_t(jm.position.message)].senders;
        nodes_.push_back({jm.node_id, tx.empty() ? "joint " + std::to_string(j + 1) : tx[0], jm.heartbeat.mapped()});
    }
    const PressureMap& pm = map_.pressure;
    NodeInputs& p = node_[kPressureNode];
    p.pressure = add_input(pm.pressure, kPressureNode, Role::kValue);
    p.temperature = add_input(pm.temperature, kPressureNode, Role::kValue);
    p.fault = add_input(pm.fault, kPressureNode, Role::kFlag);
    p.heartbeat = add_input(pm.heartbeat, kPressureNode, Role::kNmt);
    const std::vector<std::string>& tx = db_.messages[size_t(pm.pressure.message)].senders;
    nodes_.push_back({pm.node_id, tx.empty() ? "pressure" : tx[0], pm.heartbeat.mapped()});
    if (map_.sync_counter.mapped()) add_input(map_.sync_counter, -1, Role::kCounter);
    for (const MapInput& c : map_.counters) add_input(c, -1, Role::kCounter);
    add_slots();
    add_readings();
    last_counter_.assign(map_.counters.size(), -1);
    size_t widest = 0;
    for (const DbcMessage& m : db_.messages) widest = std::max(widest, m.signals.size());
    values_.resize(widest);
}

int DbcAdapter::add_input(const MapInput& in, int node, Role role)
{
    if (!in.mapped()) return -1;
    const DbcSignal& sig = db_.messages[size_t(in.message)].signals[size_t(in.signal)];
    Input i;
    i.in = &in;
    i.signal = uint16_t(in.signal);
    i.node = node;
    i.role = role;
    i.checked = role == Role::kNmt || sig.type == ValueType::kFloat32 || sig.type == ValueType::kFloat64;
    i.scale = in.scale;
    i.offset = in.offset;
    inputs_.push_back(i);
    return int(inputs_.size() - 1);
}

void DbcAdapter::add_slots()
{
    slot_of_.assign(db_.messages.size(), -1);
    std::vector<bool> mapped(db_.messages.size(), false);
    for (const Input& i : inputs_) mapped[size_t(i.in->message)] = true;
    if (map_.sync_message >= 0) mapped[size_t(map_.sync_message)] = true;
    for (size_t m = 0; m < db_.messages.size(); ++m) {
        if (!mapped[m]) continue;
        const DbcMessage& dm = db_.messages[m];
        slot_of_[m] = int(slots_.size());
        Slot s;
        s.message = int(m);
        s.sync = int(m) == map_.sync_message;
        s.period_us = dm.cycle_time_ms ? std::llround(*dm.cycle_time_ms * 1e3) : 0;
        slots_.push_back(s);
        messages_.push_back({dm.id, dm.extended, dm.name});
    }
    for (size_t i = 0; i < inputs_.size(); ++i) {
        const Input& in = inputs_[i];
        Slot& s = slots_[size_t(slot_of_[size_t(in.in->message)])];
        s.inputs.push_back(int(i));
        if (in.checked) s.checks.push_back(int(i));
        if (in.in->period_us) s.period_us = in.in->period_us;
        if (!s.line) s.line = in.in->line;
        if (in.node >= 0) s.node = s.node == -1 || s.node == in.node ? in.node : -2; // -2: several
    }
    for (size_t k = 0; k < map_.counters.size(); ++k)
        slots_[size_t(slot_of_[size_t(map_.counters[k].message)])].counter = int(k);
}

int DbcAdapter::slot_of_input(int i) const noexcept
{
    return i < 0 ? -1 : slot_of_[size_t(inputs_[size_t(i)].in->message)];
}

// Which readings each slot's frames emit; a slot of more than a Decoded holds is refused.
void DbcAdapter::add_readings()
{
    for (int j = 0; j < kNodeSlots; ++j) {
        const NodeInputs& n = node_[j];
        if (j < kMapJoints) {
            slots_[size_t(slot_of_input(n.q))].joint_state |= uint8_t(1u << j);
            const int motor = n.current >= 0 ? n.current : n.speed >= 0 ? n.speed : n.winding;
            if (motor >= 0) slots_[size_t(slot_of_input(motor))].joint_motor |= uint8_t(1u << j);
        } else {
            for (int i : {n.pressure, n.temperature, n.fault})
                if (i >= 0) slots_[size_t(slot_of_input(i))].pressure = true;
        }
        if (n.heartbeat >= 0) slots_[size_t(slot_of_input(n.heartbeat))].heartbeat = j;
    }
    for (Slot& s : slots_) {
        if (s.node == -2) s.node = -1;
        const int n = int(s.sync) + __builtin_popcount(s.joint_state) + __builtin_popcount(s.joint_motor) +
                      int(s.pressure) + int(s.heartbeat >= 0);
        if (n > Decoded::kMaxReadings)
            throw ConfigError(map_.path + ":" + std::to_string(s.line) + ": message " +
                              db_.messages[size_t(s.message)].name + " would carry " + std::to_string(n) +
                              " readings; a frame holds at most " + std::to_string(Decoded::kMaxReadings));
    }
}

void DbcAdapter::reset() noexcept
{
    for (Input& i : inputs_) {
        i.seen = false;
        i.value = 0;
    }
    std::fill(last_counter_.begin(), last_counter_.end(), -1);
    last_sync_ = 0;
}

void DbcAdapter::decode(const can::Frame& f, Decoded& d) noexcept
{
    d.n = 0;
    d.lost = 0;
    d.node = -1;
    d.slot = -1;
    d.verdict = DXM_E2E_INVALID;
    if (f.format != can::FrameFormat::CLASSIC) return; // a remote frame carries no signal
    const DbcMessage* m = db_.find(f.id, f.is_extended);
    if (!m) return;
    d.slot = slot_of_[size_t(m - db_.messages.data())];
    if (d.slot < 0) return;
    const Slot& s = slots_[size_t(d.slot)];
    d.node = s.node;
    if (adapter::decode(*m, f.data, f.dlc, values_.data()) != DecodeStatus::kOk || !valid(s)) return; // INVALID
    d.verdict = DXM_E2E_OK;
    if (s.sync) sync_verdict(s, d);
    if (s.counter >= 0 && d.accepted()) counter_verdict(s, d);
    if (!d.accepted()) return;
    update(s);
    emit(s, d);
}

// Every mapped value of the frame usable: floats finite, heartbeat values mapped (the only
// inputs that can be otherwise: a scaled integer is always finite).
bool DbcAdapter::valid(const Slot& s) const noexcept
{
    for (int i : s.checks) {
        const Input& in = inputs_[size_t(i)];
        const DbcValue& v = values_[in.signal];
        if (!v.present) continue;
        if (!std::isfinite(v.physical)) return false;
        if (in.role == Role::kNmt && nmt_of(*in.in, in.raw(v)) < 0) return false;
    }
    return true;
}

int DbcAdapter::nmt_of(const MapInput& in, int64_t raw) noexcept
{
    if (in.states.empty())
        return raw == DXM_NMT_BOOTUP || raw == DXM_NMT_STOPPED || raw == DXM_NMT_OPERATIONAL ||
                       raw == DXM_NMT_PRE_OPERATIONAL
                   ? int(raw)
                   : -1;
    for (const auto& st : in.states)
        if (st.first == raw) return st.second;
    return -1;
}

// The SYNC counter, as dexmon's SYNC (dexmon_adapter.hpp): 1..240, lost ones counted.
void DbcAdapter::sync_verdict(const Slot& s, Decoded& d) noexcept
{
    (void)s;
    if (!map_.sync_counter.mapped()) return;
    const uint64_t c = values_[size_t(map_.sync_counter.signal)].raw;
    if (c == 0 || c > DXM_SYNC_COUNTER_MAX) {
        d.verdict = DXM_E2E_INVALID;
        return;
    }
    if (last_sync_ != 0) {
        const unsigned delta = dxm_sync_steps(unsigned(last_sync_), unsigned(c));
        d.verdict = delta == 0 ? DXM_E2E_REPEATED : delta == 1 ? DXM_E2E_OK : DXM_E2E_OK_SOME_LOST;
        if (delta > 1) d.lost = uint8_t(std::min(delta - 1, 255u));
    }
    if (d.accepted()) last_sync_ = int32_t(c);
}

// A rolling counter: +1 modulo 2^length per frame.
void DbcAdapter::counter_verdict(const Slot& s, Decoded& d) noexcept
{
    const MapInput& c = map_.counters[size_t(s.counter)];
    const DbcSignal& sig = db_.messages[size_t(c.message)].signals[size_t(c.signal)];
    const uint32_t mod = 1u << sig.length_bits;
    const int32_t v = int32_t(values_[size_t(c.signal)].raw);
    int32_t& last = last_counter_[size_t(s.counter)];
    if (last >= 0) {
        const uint32_t delta = (uint32_t(v) + mod - uint32_t(last)) % mod;
        d.verdict = delta == 0 ? DXM_E2E_REPEATED : delta == 1 ? DXM_E2E_OK : DXM_E2E_OK_SOME_LOST;
        if (delta > 1) d.lost = uint8_t(std::min(delta - 1, 255u));
    }
    if (d.accepted()) last = v;
}

void DbcAdapter::update(const Slot& s) noexcept
{
    for (int i : s.inputs) {
        Input& in = inputs_[size_t(i)];
        const DbcValue& v = values_[in.signal];
        if (!v.present) continue;
        switch (in.role) {
        case Role::kValue: in.value = v.physical * in.scale + in.offset; break;
        case Role::kFlag: in.value = flag_value(*in.in, in.raw(v)); break;
        case Role::kNmt: in.value = nmt_of(*in.in, in.raw(v)); break;
        case Role::kCounter: in.value = double(in.raw(v)); break;
        }
        in.seen = true;
    }
}

bool DbcAdapter::present(int i) const noexcept { return i >= 0 && values_[inputs_[size_t(i)].signal].present; }

void DbcAdapter::flags_of(int joint, Reading& r) const noexcept
{
    for (int k = 0; k < kMapFlags; ++k) {
        const int i = node_[joint].flags[k];
        if (i < 0 || !inputs_[size_t(i)].seen) continue;
        r.flags_mask = uint16_t(r.flags_mask | kFlagBits[k]);
        if (inputs_[size_t(i)].value != 0) r.flags = uint16_t(r.flags | kFlagBits[k]);
    }
}

void DbcAdapter::emit(const Slot& s, Decoded& d) noexcept
{
    auto add = [&d](const Reading& r) { d.r[size_t(d.n++)] = r; };
    if (s.sync) {
        Reading r;
        r.kind = Reading::SYNC;
        r.counter = map_.sync_counter.mapped() ? int16_t(last_sync_) : -1;
        add(r);
    }
    for (int j = 0; j < kMapJoints; ++j) {
        const NodeInputs& n = node_[j];
        if ((s.joint_state >> j & 1) && present(n.q) && heard(n.qd)) {
            Reading r;
            r.kind = Reading::JOINT;
            r.joint = uint8_t(j + 1);
            r.a = value(n.q);
            r.b = value(n.qd);
            flags_of(j, r);
            add(r);
        }
        if ((s.joint_motor >> j & 1) && heard(n.current) && heard(n.speed) && heard(n.winding) &&
            (present(n.current) || present(n.speed) || present(n.winding))) {
            Reading r;
            r.kind = Reading::MOTOR;
            r.joint = uint8_t(j + 1);
            r.a = value(n.current);
            r.b = value(n.speed);
            r.c = value(n.winding);
            flags_of(j, r);
            add(r);
        }
    }
    const NodeInputs& p = node_[kPressureNode];
    if (s.pressure && heard(p.pressure) && heard(p.temperature) && heard(p.fault) &&
        (present(p.pressure) || present(p.temperature) || present(p.fault))) {
        Reading r;
        r.kind = Reading::PRESSURE;
        r.a = value(p.pressure);
        r.b = value(p.temperature);
        r.fault = value(p.fault) != 0;
        add(r);
    }
    if (s.heartbeat >= 0) {
        Reading r;
        r.kind = Reading::NMT;
        r.nmt = uint8_t(value(node_[s.heartbeat].heartbeat));
        add(r);
    }
}

std::unique_ptr<Adapter> make_dbc_adapter(const std::string& dbc_path, const std::string& map_path)
{
    DbcDatabase db = read_dbc(dbc_path);
    SignalMap map = read_signal_map(db, map_path);
    return std::make_unique<DbcAdapter>(std::move(db), std::move(map));
}

} // namespace dexmon::adapter
