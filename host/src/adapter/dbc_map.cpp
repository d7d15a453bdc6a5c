// The signal map (dbc_map.hpp): its YAML read strictly with yaml-cpp and resolved against the DBC.
#include "dexmon/adapter/dbc_map.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <set>

#include "dexmon/util/config_error.hpp"
#include "dexmon/util/file_read.hpp"

namespace dexmon::adapter {
namespace {

// What an input is: a physical quantity (with a unit), or an unscaled integer: a flag (with
// `when`), an NMT state (with `states`), a counter.
enum class Quantity : uint8_t { kAngle, kAngularVelocity, kCurrent, kTemperature, kPressure, kFlag, kNmt, kCounter };
bool is_integer(Quantity q) { return q >= Quantity::kFlag; }

const char* quantity_name(Quantity q)
{
    static const char* names[] = {"an angle", "an angular velocity", "a current", "a temperature", "a pressure"};
    return names[int(q)];
}

struct Unit {
    const char* name;
    Quantity q;
    double scale, offset; // SI = value * scale + offset
    bool counts;          // scale = 2 pi / counts_per_rev
};

// The units a map (or the DBC's signal) may name; msw: metres of sea water, 0.1 bar (EN 13319).
constexpr double kPi = 3.14159265358979323846;
const Unit kUnits[] = {
    {"rad", Quantity::kAngle, 1, 0, false},
    {"deg", Quantity::kAngle, kPi / 180, 0, false},
    {"\xc2\xb0", Quantity::kAngle, kPi / 180, 0, false},
    {"rev", Quantity::kAngle, 2 * kPi, 0, false},
    {"counts", Quantity::kAngle, 0, 0, true},
    {"rad/s", Quantity::kAngularVelocity, 1, 0, false},
    {"deg/s", Quantity::kAngularVelocity, kPi / 180, 0, false},
    {"\xc2\xb0/s", Quantity::kAngularVelocity, kPi / 180, 0, false},
    {"rev/s", Quantity::kAngularVelocity, 2 * kPi, 0, false},
    {"rpm", Quantity::kAngularVelocity, 2 * kPi / 60, 0, false},
    {"counts/s", Quantity::kAngularVelocity, 0, 0, true},
    {"A", Quantity::kCurrent, 1, 0, false},
    {"mA", Quantity::kCurrent, 1e-3, 0, false},
    {"degC", Quantity::kTemperature, 1, 0, false},
    {"\xc2\xb0"
     "C",
     Quantity::kTemperature, 1, 0, false},
    {"K", Quantity::kTemperature, 1, -273.15, false},
    {"Pa", Quantity::kPressure, 1, 0, false},
    {"kPa", Quantity::kPressure, 1e3, 0, false},
    {"MPa", Quantity::kPressure, 1e6, 0, false},
    {"mbar", Quantity::kPressure, 1e2, 0, false},
    {"bar", Quantity::kPressure, 1e5, 0, false},
    {"msw", Quantity::kPressure, 1e4, 0, false},
};

const Unit* find_unit(const std::string& name)
{
    for (const Unit& u : kUnits)
        if (name == u.name) return &u;
    return nullptr;
}

std::string unit_list(Quantity q)
{
    std::string s;
    for (const Unit& u : kUnits)
        if (u.q == q) s += std::string(s.empty() ? "" : ", ") + u.name;
    return s;
}

const std::pair<const char*, uint8_t> kNmtStates[] = {
    {"boot-up", 0}, {"stopped", 4}, {"operational", 5}, {"pre-operational", 127}};

// The map's YAML: every message names the file, the line and the field's path.
class Reader {
public:
    Reader(const DbcDatabase& db, const std::string& file) : db_(db), file_(file) {}

    [[noreturn]] void fail(const YAML::Node& n, const std::string& path, const std::string& msg) const
    {
        const int line = n.IsDefined() && n.Mark().line >= 0 ? n.Mark().line + 1 : 0;
        throw ConfigError(file_ + (line ? ":" + std::to_string(line) : std::string()) + ": " +
                          (path.empty() ? "" : path + ": ") + msg);
    }

    // A mapping whose keys are all in ALLOWED, none twice; REQUIRED ones present.
    void keys(const YAML::Node& n, const std::string& path, const std::set<std::string>& allowed,
              const std::set<std::string>& required = {}) const
    {
        if (!n.IsMap()) fail(n, path, "a mapping is expected");
        std::set<std::string> seen;
        for (const auto& kv : n) {
            const std::string k = kv.first.Scalar();
            const std::string at = path.empty() ? k : path + "." + k;
            if (!allowed.count(k)) fail(kv.first, at, "unknown key (known: " + join(allowed) + ")");
            if (!seen.insert(k).second) fail(kv.first, at, "repeated key");
        }
        for (const std::string& k : required)
            if (!seen.count(k)) fail(n, path.empty() ? k : path + "." + k, "missing");
    }

    int64_t integer(const YAML::Node& n, const std::string& path, int64_t lo, int64_t hi) const
    {
        if (!n.IsScalar()) fail(n, path, "an integer is expected");
        int64_t v = 0;
        if (!YAML::convert<int64_t>::decode(n, v)) fail(n, path, "'" + n.Scalar() + "' is not an integer");
        if (v < lo || v > hi)
            fail(n, path, std::to_string(v) + " is outside " + std::to_string(lo) + ".." + std::to_string(hi));
        return v;
    }

    double number(const YAML::Node& n, const std::string& path) const
    {
        double v = 0;
        if (!n.IsScalar() || !YAML::convert<double>::decode(n, v) || !std::isfinite(v) || v <= 0)
            fail(n, path, "a positive number is expected");
        return v;
    }

    MapInput input(const YAML::Node& n, const std::string& path, Quantity q) const;
    const DbcDatabase& db() const { return db_; }
    int message(const YAML::Node& n, const std::string& path) const;

private:
    static std::string join(const std::set<std::string>& s)
    {
        std::string out;
        for (const std::string& k : s) out += (out.empty() ? "" : ", ") + k;
        return out;
    }
    DbcSignalRef signal(const YAML::Node& n, const std::string& path) const;
    void scale(MapInput& in, const YAML::Node& n, const YAML::Node& at, const std::string& path, Quantity q) const;
    int64_t value_of(const DbcSignal& s, const YAML::Node& n, const std::string& path) const;
    void states(MapInput& in, const YAML::Node& n, const std::string& path) const;

    const DbcDatabase& db_;
    const std::string& file_;
};

int Reader::message(const YAML::Node& n, const std::string& path) const
{
    if (!n.IsScalar()) fail(n, path, "a message name is expected");
    const int m = db_.message_index(n.Scalar());
    if (m < 0) fail(n, path, "the DBC " + db_.path + " has no message " + n.Scalar());
    const DbcMessage& msg = db_.messages[size_t(m)];
    if (msg.length_bytes > 8)
        fail(n, path,
             "message " + msg.name + " is " + std::to_string(msg.length_bytes) +
                 " bytes: dexmond reads classic CAN frames (at most 8)");
    return m;
}

DbcSignalRef Reader::signal(const YAML::Node& n, const std::string& path) const
{
    if (!n.IsScalar()) fail(n, path, "MESSAGE.SIGNAL is expected");
    const std::string& s = n.Scalar();
    const size_t dot = s.find('.');
    if (dot == std::string::npos) fail(n, path, "'" + s + "' is not MESSAGE.SIGNAL");
    const std::string msg = s.substr(0, dot), sig = s.substr(dot + 1);
    if (db_.message_index(msg) < 0) fail(n, path, s + ": the DBC " + db_.path + " has no message " + msg);
    const DbcSignalRef ref = db_.signal_ref(msg, sig);
    if (ref.signal < 0) fail(n, path, s + ": message " + msg + " has no signal " + sig);
    const DbcMessage& m = db_.messages[size_t(ref.message)];
    if (m.length_bytes > 8)
        fail(n, path,
             "message " + m.name + " is " + std::to_string(m.length_bytes) +
                 " bytes: dexmond reads classic CAN frames (at most 8)");
    return ref;
}

MapInput Reader::input(const YAML::Node& n, const std::string& path, Quantity q) const
{
    const bool full = n.IsMap();
    if (full) {
        std::set<std::string> allowed = {"signal", "period_ms"};
        if (q == Quantity::kFlag) allowed.insert("when");
        if (q == Quantity::kNmt) allowed.insert("states");
        if (!is_integer(q)) allowed.insert({"unit", "counts_per_rev"});
        keys(n, path, allowed, {"signal"});
    }
    const YAML::Node sig = full ? n["signal"] : n;
    const DbcSignalRef ref = signal(sig, path);
    MapInput in;
    in.message = ref.message;
    in.signal = ref.signal;
    in.line = sig.Mark().line + 1;
    const DbcMessage& m = db_.messages[size_t(ref.message)];
    if (m.cycle_time_ms) in.period_us = std::llround(*m.cycle_time_ms * 1e3);
    if (full && n["period_ms"]) in.period_us = std::llround(number(n["period_ms"], path + ".period_ms") * 1e3);
    if (!is_integer(q)) {
        scale(in, full ? n : YAML::Node(), sig, path, q);
    } else {
        const DbcSignal& s = m.signals[size_t(ref.signal)];
        if (s.type == ValueType::kFloat32 || s.type == ValueType::kFloat64 || s.factor != 1 || s.offset != 0)
            fail(sig, path, sig.Scalar() + " is a float or scaled: a flag or state is an unscaled integer signal");
        if (full && n["when"]) {
            const YAML::Node w = n["when"];
            if (!w.IsSequence() || w.size() == 0)
                fail(w, path + ".when", "a list of values or value names is expected");
            for (size_t i = 0; i < w.size(); ++i)
                in.when.push_back(value_of(s, w[i], path + ".when[" + std::to_string(i) + "]"));
        }
        if (full && n["states"]) states(in, n["states"], path + ".states");
    }
    return in;
}

// The unit of IN: the map's (N: its mapping, or null), else the DBC's; AT: the signal's node.
void Reader::scale(MapInput& in, const YAML::Node& n, const YAML::Node& at, const std::string& path, Quantity q) const
{
    const DbcSignal& s = db_.messages[size_t(in.message)].signals[size_t(in.signal)];
    const Unit* dbc_unit = find_unit(s.unit);
    const bool opts = n.IsMap();
    const YAML::Node un = opts ? n["unit"] : YAML::Node();
    const YAML::Node cpr = opts ? n["counts_per_rev"] : YAML::Node();
    const bool has_unit = opts && n["unit"], has_cpr = opts && n["counts_per_rev"];
    const Unit* u = dbc_unit && dbc_unit->q == q ? dbc_unit : nullptr;
    if (has_unit) {
        u = un.IsScalar() ? find_unit(un.Scalar()) : nullptr;
        if (!u || u->q != q)
            fail(un, path + ".unit", "not a unit of " + std::string(quantity_name(q)) + " (" + unit_list(q) + ")");
        if (dbc_unit && dbc_unit != u && dbc_unit->scale != u->scale)
            fail(un, path + ".unit",
                 "unit " + un.Scalar() + ", but the DBC's signal " + db_.messages[size_t(in.message)].name + "." +
                     s.name + " is in " + s.unit);
    }
    if (!u)
        fail(at, path,
             "the DBC gives signal " + s.name + " the unit \"" + s.unit + "\": give unit: (" + unit_list(q) + ")");
    if (u->counts != has_cpr)
        fail(has_cpr ? cpr : at, path + ".counts_per_rev",
             u->counts ? "missing: unit " + std::string(u->name) + " needs the counts per revolution"
                       : "only with unit counts or counts/s");
    in.scale = u->counts ? 2 * kPi / number(cpr, path + ".counts_per_rev") : u->scale;
    in.offset = u->offset;
}

int64_t Reader::value_of(const DbcSignal& s, const YAML::Node& n, const std::string& path) const
{
    if (!n.IsScalar()) fail(n, path, "a value or a value name is expected");
    for (const DbcValueName& v : s.value_names)
        if (v.name == n.Scalar()) return v.value;
    int64_t v = 0;
    if (YAML::convert<int64_t>::decode(n, v)) return v;
    std::string names;
    for (const DbcValueName& vn : s.value_names) names += (names.empty() ? "" : ", ") + vn.name;
    fail(n, path, "signal " + s.name + " has no value named " + n.Scalar() + (names.empty() ? "" : " (" + names + ")"));
}

void Reader::states(MapInput& in, const YAML::Node& n, const std::string& path) const
{
    const DbcSignal& s = db_.messages[size_t(in.message)].signals[size_t(in.signal)];
    if (!n.IsMap() || n.size() == 0) fail(n, path, "a mapping of the signal's values to NMT states is expected");
    for (const auto& kv : n) {
        const std::string at = path + "." + kv.first.Scalar();
        const int64_t raw = value_of(s, kv.first, at);
        for (const auto& st : in.states)
            if (st.first == raw) fail(kv.first, at, "repeated value");
        int nmt = -1;
        for (const auto& k : kNmtStates)
            if (kv.second.IsScalar() && kv.second.Scalar() == k.first) nmt = k.second;
        if (nmt < 0) fail(kv.second, at, "not an NMT state (boot-up, stopped, operational, pre-operational)");
        in.states.push_back({raw, uint8_t(nmt)});
    }
}

const char* const kFlagKeys[kMapFlags] = {"encoder_fault", "motor_enabled", "over_temperature",
                                          "limit_switch",  "overcurrent",   "driver_fault"};

MapInput optional_input(const Reader& r, const YAML::Node& n, const char* key, const std::string& path, Quantity q)
{
    return n[key] ? r.input(n[key], path + "." + key, q) : MapInput{};
}

JointMap joint(const Reader& r, const YAML::Node& n, const std::string& path, int joint_no)
{
    std::set<std::string> allowed = {
        "joint", "node_id", "position", "velocity", "current", "motor_speed", "winding_temperature", "heartbeat"};
    for (const char* k : kFlagKeys) allowed.insert(k);
    r.keys(n, path, allowed, {"joint", "position", "velocity"});
    JointMap j;
    j.node_id = n["node_id"] ? int32_t(r.integer(n["node_id"], path + ".node_id", 0, 0x1FFFFFFF)) : joint_no;
    j.position = r.input(n["position"], path + ".position", Quantity::kAngle);
    j.velocity = r.input(n["velocity"], path + ".velocity", Quantity::kAngularVelocity);
    j.current = optional_input(r, n, "current", path, Quantity::kCurrent);
    j.motor_speed = optional_input(r, n, "motor_speed", path, Quantity::kAngularVelocity);
    j.winding_temp = optional_input(r, n, "winding_temperature", path, Quantity::kTemperature);
    for (int k = 0; k < kMapFlags; ++k) j.flags[size_t(k)] = optional_input(r, n, kFlagKeys[k], path, Quantity::kFlag);
    j.heartbeat = optional_input(r, n, "heartbeat", path, Quantity::kNmt);
    return j;
}

int joint_number(const Reader& r, const YAML::Node& n, const std::string& path)
{
    if (!n.IsMap()) r.fail(n, path, "a mapping is expected");
    if (!n["joint"]) r.fail(n, path + ".joint", "missing");
    return int(r.integer(n["joint"], path + ".joint", 1, kMapJoints));
}

void joints(const Reader& r, const YAML::Node& n, SignalMap& map)
{
    if (!n.IsSequence() || n.size() != kMapJoints) r.fail(n, "joints", "a list of the 6 joints is expected");
    std::array<int, kMapJoints> line{};
    for (size_t i = 0; i < n.size(); ++i) {
        const std::string path = "joints[" + std::to_string(i) + "]";
        const int j = joint_number(r, n[i], path);
        if (line[size_t(j - 1)])
            r.fail(n[i]["joint"], path + ".joint",
                   "joint " + std::to_string(j) + " again (line " + std::to_string(line[size_t(j - 1)]) + ")");
        line[size_t(j - 1)] = n[i]["joint"].Mark().line + 1;
        map.joints[size_t(j - 1)] = joint(r, n[i], path, j);
    }
}

PressureMap pressure(const Reader& r, const YAML::Node& n)
{
    r.keys(n, "pressure", {"node_id", "pressure", "temperature", "fault", "heartbeat"}, {"pressure", "temperature"});
    PressureMap p;
    p.node_id = n["node_id"] ? int32_t(r.integer(n["node_id"], "pressure.node_id", 0, 0x1FFFFFFF)) : 16;
    p.pressure = r.input(n["pressure"], "pressure.pressure", Quantity::kPressure);
    p.temperature = r.input(n["temperature"], "pressure.temperature", Quantity::kTemperature);
    p.fault = optional_input(r, n, "fault", "pressure", Quantity::kFlag);
    p.heartbeat = optional_input(r, n, "heartbeat", "pressure", Quantity::kNmt);
    return p;
}

void sync(const Reader& r, const YAML::Node& n, SignalMap& map)
{
    r.keys(n, "sync", {"message", "counter"}, {"message"});
    map.sync_message = r.message(n["message"], "sync.message");
    if (!n["counter"]) return;
    const DbcMessage& m = r.db().messages[size_t(map.sync_message)];
    const YAML::Node c = n["counter"];
    if (!c.IsScalar()) r.fail(c, "sync.counter", "a signal name of message " + m.name + " is expected");
    const DbcSignalRef ref = r.db().signal_ref(m.name, c.Scalar());
    if (ref.signal < 0) r.fail(c, "sync.counter", "message " + m.name + " has no signal " + c.Scalar());
    const DbcSignal& s = m.signals[size_t(ref.signal)];
    if (s.type != ValueType::kUnsigned || s.factor != 1 || s.offset != 0 || s.multiplexer >= 0)
        r.fail(c, "sync.counter", "the SYNC counter is an unsigned, unscaled, unmultiplexed signal");
    map.sync_counter.message = ref.message;
    map.sync_counter.signal = ref.signal;
    map.sync_counter.line = c.Mark().line + 1;
}

void counters(const Reader& r, const YAML::Node& n, SignalMap& map)
{
    if (!n.IsSequence()) r.fail(n, "counters", "a list of MESSAGE.SIGNAL is expected");
    for (size_t i = 0; i < n.size(); ++i) {
        const std::string path = "counters[" + std::to_string(i) + "]";
        MapInput c = r.input(n[i], path, Quantity::kCounter);
        const DbcSignal& s = r.db().messages[size_t(c.message)].signals[size_t(c.signal)];
        if (s.type != ValueType::kUnsigned || s.length_bits > 16 || s.multiplexer >= 0)
            r.fail(n[i], path, "a rolling counter is an unsigned, unmultiplexed signal of at most 16 bits");
        for (const MapInput& o : map.counters)
            if (o.message == c.message)
                r.fail(n[i], path, "a second counter of the same message (line " + std::to_string(o.line) + ")");
        map.counters.push_back(c);
    }
}

} // namespace

SignalMap parse_signal_map(const DbcDatabase& db, const std::string& text, const std::string& name)
{
    YAML::Node root;
    try {
        root = YAML::Load(text);
    } catch (const YAML::Exception& e) {
        throw ConfigError(name + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax: " + e.msg);
    }
    const Reader r(db, name);
    r.keys(root, "", {"sync", "joints", "pressure", "counters"}, {"joints", "pressure"});
    SignalMap map;
    map.path = name;
    if (root["sync"]) sync(r, root["sync"], map);
    joints(r, root["joints"], map);
    map.pressure = pressure(r, root["pressure"]);
    if (root["counters"]) counters(r, root["counters"], map);
    return map;
}

SignalMap read_signal_map(const DbcDatabase& db, const std::string& path)
{
    return parse_signal_map(db, util::read_regular<ConfigError>(path, util::kYaml), path);
}

} // namespace dexmon::adapter
