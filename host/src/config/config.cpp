// Strict YAML loader of dexmon's Config: parse (types, missing/unknown keys) then validate
// (ranges, cross-field rules). Every error names file, line (where known) and field path.
#include "dexmon/config/config.hpp"

#include "dexmon/alarm/table.hpp"
#include "dexmon/util/file_read.hpp"

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <set>
#include <sstream>

namespace dexmon {
namespace {

std::string fmt(double v)
{
    std::ostringstream s;
    s.precision(12);
    s << v;
    return s.str();
}

std::string int_range(long long lo, long long hi) { return std::to_string(lo) + ".." + std::to_string(hi); }

std::string dir_of(const std::string& path)
{
    const size_t slash = path.find_last_of('/');
    return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}

// Parsing: yaml-cpp nodes -> Config fields, recording the line of every field read.
class Parser {
public:
    Parser(const std::string& file, Config& cfg) : file_(file), cfg_(cfg) {}

    [[noreturn]] void fail(const YAML::Node& at, const std::string& path, const std::string& msg)
    {
        std::string where = file_;
        if (at.IsDefined() && at.Mark().line >= 0) where += ":" + std::to_string(at.Mark().line + 1);
        throw ConfigError(where + ": " + path + ": " + msg);
    }

    // A mapping whose keys are exactly `required` plus any of `optional`.
    void keys(const YAML::Node& map, const std::string& path, std::initializer_list<const char*> required,
              std::initializer_list<const char*> optional = {})
    {
        keys(map, path, std::set<std::string>(required.begin(), required.end()),
             std::set<std::string>(optional.begin(), optional.end()));
    }
    void keys(const YAML::Node& map, const std::string& path, const std::set<std::string>& required,
              const std::set<std::string>& optional = {})
    {
        if (!map.IsMap()) fail(map, path.empty() ? "(top level)" : path, "must be a mapping");
        for (const auto& kv : map) {
            const std::string k = kv.first.as<std::string>();
            if (!required.count(k) && !optional.count(k)) fail(kv.first, join(path, k), "unknown field");
        }
        for (const std::string& k : required)
            if (!map[k]) fail(map, join(path, k), "missing field");
    }

    static std::string join(const std::string& path, const std::string& key)
    {
        return path.empty() ? key : path + "." + key;
    }

    void mark(const YAML::Node& n, const std::string& path)
    {
        if (n.Mark().line >= 0) cfg_.field_lines[path] = n.Mark().line + 1;
    }

    double number(const YAML::Node& n, const std::string& path)
    {
        mark(n, path);
        if (!n.IsScalar()) fail(n, path, "must be a number");
        double v = 0;
        try {
            v = n.as<double>();
        } catch (const YAML::Exception&) {
            fail(n, path, "'" + n.Scalar() + "' is not a number");
        }
        if (!std::isfinite(v)) fail(n, path, "'" + n.Scalar() + "' is not finite");
        return v;
    }

    // An integer in lo..hi. Every integer field is read this way: a number too large for any
    // integer type (99999999999999999999) is outside the range like any other, not "not an
    // integer" here and accepted there.
    int integer(const YAML::Node& n, const std::string& path, int lo, int hi)
    {
        mark(n, path);
        if (!n.IsScalar()) fail(n, path, "must be an integer");
        const std::string& s = n.Scalar();
        char* end = nullptr;
        const double v = std::strtod(s.c_str(), &end);
        if (s.empty() || end == s.c_str() || *end != '\0') fail(n, path, "'" + s + "' is not an integer");
        if (!(v >= lo && v <= hi)) fail(n, path, s + " is outside " + int_range(lo, hi));
        if (v != std::floor(v)) fail(n, path, "'" + s + "' is not an integer");
        return int(v);
    }

    bool boolean(const YAML::Node& n, const std::string& path)
    {
        mark(n, path);
        if (!n.IsScalar()) fail(n, path, "must be true or false");
        try {
            return n.as<bool>();
        } catch (const YAML::Exception&) {
            fail(n, path, "'" + n.Scalar() + "' is not true or false");
        }
    }

    std::string string(const YAML::Node& n, const std::string& path)
    {
        mark(n, path);
        if (!n.IsScalar() || n.Scalar().empty()) fail(n, path, "must be a non-empty string");
        return n.Scalar();
    }

    // A file name, "" allowed (none); relative to the YAML's directory like urdf.
    std::string file_name(const YAML::Node& n, const std::string& path)
    {
        mark(n, path);
        if (!n.IsScalar()) fail(n, path, "must be a file name or \"\"");
        const std::string f = n.Scalar();
        return f.empty() || f[0] == '/' ? f : dir_of(file_) + f;
    }

    std::vector<double> list(const YAML::Node& n, const std::string& path)
    {
        mark(n, path);
        if (!n.IsSequence()) fail(n, path, "must be a list of numbers");
        std::vector<double> out;
        for (size_t i = 0; i < n.size(); ++i) out.push_back(number(n[i], path + "[" + std::to_string(i) + "]"));
        return out;
    }

    Arr6 arr6(const YAML::Node& n, const std::string& path)
    {
        const std::vector<double> v = list(n, path);
        if (v.size() != kJoints) fail(n, path, "has " + std::to_string(v.size()) + " values, needs 6 (one per joint)");
        Arr6 a{};
        std::copy(v.begin(), v.end(), a.begin());
        return a;
    }

    Severity severity(const YAML::Node& n, const std::string& path)
    {
        const std::string s = string(n, path);
        if (s == "info") return Severity::info;
        if (s == "warning") return Severity::warning;
        if (s == "critical") return Severity::critical;
        fail(n, path, "'" + s + "' is not info, warning or critical");
    }

    void parse(const YAML::Node& root);
    // A `dexmon calibrate` file: c_v_m3, coulomb_nm, torque_constant_nm_a (each optional)
    // replace the actuators' and the friction's lists.
    void calibration(const YAML::Node& root);

    // yaml-cpp keeps both entries of a mapping whose key repeats, and node[key] finds the
    // first: a second `c_r:` would be ignored without a word. Every mapping of the document is
    // walked once for repeated keys (aliases included, at most kMaxNodes nodes and kMaxDepth
    // levels: an alias can refer to itself or expand exponentially).
    void unique_keys(const YAML::Node& n, const std::string& path, int depth = 0);

private:
    static constexpr int kMaxDepth = 32;
    static constexpr long kMaxNodes = 100000;
    long nodes_ = 0;
    void alarm(const YAML::Node& alarms, const alarm::Descriptor& row);
    uint8_t suppressed_when(const YAML::Node& n, const std::string& path);
    void operations(const YAML::Node& root);

    std::string file_;
    Config& cfg_;
};

void Parser::unique_keys(const YAML::Node& n, const std::string& path, int depth)
{
    if (++nodes_ > kMaxNodes) fail(n, path, "more than " + std::to_string(kMaxNodes) + " nodes (aliases expanded)");
    if (depth > kMaxDepth) fail(n, path, "nested more than " + std::to_string(kMaxDepth) + " levels");
    if (n.IsSequence()) {
        for (size_t i = 0; i < n.size(); ++i) unique_keys(n[i], path + "[" + std::to_string(i) + "]", depth + 1);
        return;
    }
    if (!n.IsMap()) return;
    std::map<std::string, int> seen; // key -> its 1-based line
    for (const auto& kv : n) {
        if (!kv.first.IsScalar()) fail(kv.first, path.empty() ? "(top level)" : path, "a key must be a plain name");
        const std::string& k = kv.first.Scalar();
        const auto ins = seen.emplace(k, kv.first.Mark().line + 1);
        if (!ins.second)
            fail(kv.first, join(path, k), "duplicate key (first at line " + std::to_string(ins.first->second) + ")");
        unique_keys(kv.second, join(path, k), depth + 1);
    }
}

// One section alarms.<row.name>: enabled, on/off delays, severity (if the row reads it) and
// the row's numeric fields, nothing else.
void Parser::alarm(const YAML::Node& alarms, const alarm::Descriptor& row)
{
    const std::string path = std::string("alarms.") + row.name;
    const YAML::Node n = alarms[row.name];
    std::set<std::string> fields = {"enabled", "on_delay_s", "off_delay_s"};
    if (row.yaml_severity) fields.insert("severity");
    for (const alarm::Key& k : row.keys)
        if (k.name) fields.insert(k.name);
    keys(n, path, fields, {"latching", "suppressed_when"});
    AlarmConfig& a = cfg_.alarms[row.name];
    a.enabled = boolean(n["enabled"], join(path, "enabled"));
    a.severity = row.yaml_severity ? severity(n["severity"], join(path, "severity")) : Severity::warning;
    for (size_t i = 0; i < row.keys.size(); ++i)
        if (row.keys[i].name) a.value[i] = number(n[row.keys[i].name], join(path, row.keys[i].name));
    a.on_delay_s = number(n["on_delay_s"], join(path, "on_delay_s"));
    a.off_delay_s = number(n["off_delay_s"], join(path, "off_delay_s"));
    if (n["latching"]) a.latching = boolean(n["latching"], join(path, "latching"));
    if (n["suppressed_when"]) a.suppressed_when = suppressed_when(n["suppressed_when"], join(path, "suppressed_when"));
}

uint8_t Parser::suppressed_when(const YAML::Node& n, const std::string& path)
{
    mark(n, path);
    if (!n.IsSequence()) fail(n, path, "must be a list of motors_disabled, launch_recovery, node_preoperational");
    uint8_t bits = 0;
    for (size_t i = 0; i < n.size(); ++i) {
        const std::string s = string(n[i], path + "[" + std::to_string(i) + "]");
        if (s == "motors_disabled")
            bits |= kMotorsDisabled;
        else if (s == "launch_recovery")
            bits |= kLaunchRecovery;
        else if (s == "node_preoperational")
            bits |= kNodePreoperational;
        else
            fail(n[i], path + "[" + std::to_string(i) + "]",
                 "'" + s + "' is not motors_disabled, launch_recovery or node_preoperational");
    }
    return bits;
}

// The optional sections journal, commands and suppression (config.hpp has their defaults).
void Parser::operations(const YAML::Node& root)
{
    Config& c = cfg_;
    if (const YAML::Node j = root["journal"]) {
        keys(j, "journal", {"path", "retention_days", "synchronous"});
        c.journal.path = file_name(j["path"], "journal.path");
        c.journal.retention_days = number(j["retention_days"], "journal.retention_days");
        const std::string sync = string(j["synchronous"], "journal.synchronous");
        if (sync != "normal" && sync != "full")
            fail(j["synchronous"], "journal.synchronous", "'" + sync + "' is not normal or full");
        c.journal.synchronous_full = sync == "full";
    }
    if (const YAML::Node k = root["commands"]) {
        keys(k, "commands", {"keys_file", "window_s", "shelve_max_s", "legacy_ack"});
        c.commands.keys_file = file_name(k["keys_file"], "commands.keys_file");
        c.commands.window_s = number(k["window_s"], "commands.window_s");
        c.commands.shelve_max_s = number(k["shelve_max_s"], "commands.shelve_max_s");
        c.commands.legacy_ack = boolean(k["legacy_ack"], "commands.legacy_ack");
    }
    if (const YAML::Node s = root["suppression"]) {
        keys(s, "suppression", {"launch_recovery_mpa", "launch_recovery_hold_s"});
        c.suppression.launch_recovery_hold_s =
            number(s["launch_recovery_hold_s"], "suppression.launch_recovery_hold_s");
        const std::vector<double> band = list(s["launch_recovery_mpa"], "suppression.launch_recovery_mpa");
        if (band.size() != 2)
            fail(s["launch_recovery_mpa"], "suppression.launch_recovery_mpa", "needs [min, max] (MPa)");
        c.suppression.launch_recovery_min_mpa = band[0];
        c.suppression.launch_recovery_max_mpa = band[1];
    }
}

void Parser::parse(const YAML::Node& root)
{
    keys(root, "",
         {"urdf", "tool_link", "links", "actuators", "friction", "hydrodynamics", "payload", "oils", "oil",
          "oil_temperature", "depth", "speed_mode", "estimation", "encoders", "bus", "publish", "alarms"},
         {"calibration", "record", "journal", "commands", "suppression"});
    Config& c = cfg_;
    const std::string urdf = string(root["urdf"], "urdf");
    c.urdf_path = (urdf[0] == '/') ? urdf : dir_of(file_) + urdf;
    c.tool_link = string(root["tool_link"], "tool_link");

    const YAML::Node links = root["links"];
    keys(links, "links", {"radius_m", "volume_m3"}, {"mass_kg"});
    c.links.radius_m = arr6(links["radius_m"], "links.radius_m");
    c.links.volume_m3 = arr6(links["volume_m3"], "links.volume_m3");
    if (links["mass_kg"]) c.links.mass_kg = arr6(links["mass_kg"], "links.mass_kg");

    const YAML::Node act = root["actuators"];
    keys(act, "actuators",
         {"ratio", "efficiency", "motor_peak_torque_nm", "rated_speed_rad_s", "c_v_m3", "torque_constant_nm_a",
          "no_load_factor"});
    c.actuators.ratio = arr6(act["ratio"], "actuators.ratio");
    c.actuators.efficiency = arr6(act["efficiency"], "actuators.efficiency");
    c.actuators.motor_peak_torque_nm = arr6(act["motor_peak_torque_nm"], "actuators.motor_peak_torque_nm");
    c.actuators.rated_speed_rad_s = arr6(act["rated_speed_rad_s"], "actuators.rated_speed_rad_s");
    c.actuators.c_v_m3 = arr6(act["c_v_m3"], "actuators.c_v_m3");
    c.actuators.torque_constant_nm_a = arr6(act["torque_constant_nm_a"], "actuators.torque_constant_nm_a");
    c.actuators.no_load_factor = number(act["no_load_factor"], "actuators.no_load_factor");

    keys(root["friction"], "friction", {"coulomb_nm"});
    c.friction.coulomb_nm = arr6(root["friction"]["coulomb_nm"], "friction.coulomb_nm");

    const YAML::Node hy = root["hydrodynamics"];
    keys(hy, "hydrodynamics", {"rho_w_kg_m3", "g_m_s2", "c_r", "c_m", "quadrature_points"});
    c.hydrodynamics.rho_w_kg_m3 = number(hy["rho_w_kg_m3"], "hydrodynamics.rho_w_kg_m3");
    c.hydrodynamics.g_m_s2 = number(hy["g_m_s2"], "hydrodynamics.g_m_s2");
    c.hydrodynamics.c_r = number(hy["c_r"], "hydrodynamics.c_r");
    c.hydrodynamics.c_m = number(hy["c_m"], "hydrodynamics.c_m");
    c.hydrodynamics.quadrature_points =
        integer(hy["quadrature_points"], "hydrodynamics.quadrature_points", 1, kMaxQuadraturePoints);

    const YAML::Node pl = root["payload"];
    keys(pl, "payload", {"mass_kg", "volume_m3"});
    c.payload.mass_kg = number(pl["mass_kg"], "payload.mass_kg");
    c.payload.volume_m3 = number(pl["volume_m3"], "payload.volume_m3");

    const YAML::Node oils = root["oils"];
    if (!oils.IsMap() || oils.size() == 0) fail(oils, "oils", "must be a non-empty mapping of oils");
    for (const auto& kv : oils) {
        OilConfig o;
        o.name = kv.first.as<std::string>();
        const std::string path = "oils." + o.name;
        keys(kv.second, path, {"density_kg_m3", "p_mpa", "nu_cst", "beta_per_k"});
        o.density_kg_m3 = number(kv.second["density_kg_m3"], path + ".density_kg_m3");
        o.p_mpa = list(kv.second["p_mpa"], path + ".p_mpa");
        o.nu_cst = list(kv.second["nu_cst"], path + ".nu_cst");
        o.beta_per_k = number(kv.second["beta_per_k"], path + ".beta_per_k");
        c.oils[o.name] = o;
    }
    c.oil = string(root["oil"], "oil");

    const YAML::Node ot = root["oil_temperature"];
    keys(ot, "oil_temperature", {"t_ref_c", "correction"});
    c.oil_temperature.t_ref_c = number(ot["t_ref_c"], "oil_temperature.t_ref_c");
    c.oil_temperature.correction = boolean(ot["correction"], "oil_temperature.correction");

    keys(root["depth"], "depth", {"mpa_per_m"});
    c.depth.mpa_per_m = number(root["depth"]["mpa_per_m"], "depth.mpa_per_m");

    const std::string sm = string(root["speed_mode"], "speed_mode");
    if (sm == "limit")
        c.speed_mode = SpeedMode::limit;
    else if (sm == "measured")
        c.speed_mode = SpeedMode::measured;
    else
        fail(root["speed_mode"], "speed_mode", "'" + sm + "' is not limit or measured");

    const YAML::Node est = root["estimation"];
    keys(est, "estimation",
         {"viscosity_source", "time_constant_s", "min_speed_rad_s", "max_accel_rad_s2", "min_samples", "min_joints",
          "max_rel_se", "max_rel_se_friction"});
    const std::string vs = string(est["viscosity_source"], "estimation.viscosity_source");
    if (vs == "table")
        c.estimation.viscosity_source = ViscositySource::table;
    else if (vs == "measured")
        c.estimation.viscosity_source = ViscositySource::measured;
    else
        fail(est["viscosity_source"], "estimation.viscosity_source", "'" + vs + "' is not table or measured");
    c.estimation.time_constant_s = number(est["time_constant_s"], "estimation.time_constant_s");
    c.estimation.min_speed_rad_s = number(est["min_speed_rad_s"], "estimation.min_speed_rad_s");
    c.estimation.max_accel_rad_s2 = number(est["max_accel_rad_s2"], "estimation.max_accel_rad_s2");
    c.estimation.min_samples = integer(est["min_samples"], "estimation.min_samples", 1, 1000000);
    c.estimation.min_joints = integer(est["min_joints"], "estimation.min_joints", 1, kJoints);
    c.estimation.max_rel_se = number(est["max_rel_se"], "estimation.max_rel_se");
    c.estimation.max_rel_se_friction = number(est["max_rel_se_friction"], "estimation.max_rel_se_friction");

    const YAML::Node enc = root["encoders"];
    keys(enc, "encoders", {"offset_rad", "sign"});
    c.encoders.offset_rad = arr6(enc["offset_rad"], "encoders.offset_rad");
    {
        const YAML::Node s = enc["sign"];
        mark(s, "encoders.sign");
        if (!s.IsSequence() || s.size() != kJoints) fail(s, "encoders.sign", "needs a list of 6 values (+1 or -1)");
        for (int j = 0; j < kJoints; ++j)
            c.encoders.sign[j] = integer(s[j], "encoders.sign[" + std::to_string(j) + "]", -1000000, 1000000);
    }

    const YAML::Node bus = root["bus"];
    keys(bus, "bus",
         {"sync_period_s", "joint_stale_periods", "pressure_stale_s", "node_lost_s", "partial_after_periods"});
    c.bus.sync_period_s = number(bus["sync_period_s"], "bus.sync_period_s");
    c.bus.joint_stale_periods = number(bus["joint_stale_periods"], "bus.joint_stale_periods");
    c.bus.pressure_stale_s = number(bus["pressure_stale_s"], "bus.pressure_stale_s");
    c.bus.node_lost_s = number(bus["node_lost_s"], "bus.node_lost_s");
    c.bus.partial_after_periods = number(bus["partial_after_periods"], "bus.partial_after_periods");

    const YAML::Node pub = root["publish"];
    keys(pub, "publish", {"channel_prefix", "dexterity_decimation", "status_period_s"});
    c.publish.channel_prefix = string(pub["channel_prefix"], "publish.channel_prefix");
    c.publish.dexterity_decimation =
        integer(pub["dexterity_decimation"], "publish.dexterity_decimation", 1, kMaxDecimation);
    c.publish.status_period_s = number(pub["status_period_s"], "publish.status_period_s");

    if (const YAML::Node rec = root["record"]) {
        keys(rec, "record", {"path"}, {"split_mb", "rotate"});
        const std::string path = string(rec["path"], "record.path");
        c.record.path = (path[0] == '/') ? path : dir_of(file_) + path;
        if (rec["split_mb"]) c.record.split_mb = number(rec["split_mb"], "record.split_mb");
        if (rec["rotate"]) c.record.rotate = integer(rec["rotate"], "record.rotate", 0, kMaxRotate);
    }

    const YAML::Node al = root["alarms"];
    std::set<std::string> sections;
    for (const alarm::Descriptor& row : alarm::table())
        if (!row.fixed) sections.insert(row.name);
    keys(al, "alarms", sections);
    for (const alarm::Descriptor& row : alarm::table())
        if (!row.fixed) alarm(al, row);
    operations(root);
}

void Parser::calibration(const YAML::Node& root)
{
    keys(root, "", {}, {"c_v_m3", "coulomb_nm", "torque_constant_nm_a"});
    // checked here, so that a message names this file (c_v, f_c >= 0; K_t > 0)
    auto take = [&](const char* key, Arr6& into, bool positive) {
        const YAML::Node n = root[key];
        if (!n) return;
        const Arr6 v = arr6(n, key);
        for (int j = 0; j < kJoints; ++j)
            if (positive ? !(v[j] > 0) : v[j] < 0)
                fail(n, std::string(key) + "[" + std::to_string(j) + "] (joint " + std::to_string(j + 1) + ")",
                     fmt(v[j]) + (positive ? " is not above 0" : " is negative"));
        into = v;
    };
    take("c_v_m3", cfg_.actuators.c_v_m3, false);
    take("coulomb_nm", cfg_.friction.coulomb_nm, false);
    take("torque_constant_nm_a", cfg_.actuators.torque_constant_nm_a, true);
}

// Validation over the parsed struct; field_lines gives the line where the field came from.
class Checker {
public:
    explicit Checker(const Config& c) : c_(c) {}

    [[noreturn]] void fail(const std::string& key, const std::string& label, const std::string& msg) const
    {
        std::string where = c_.source_path.empty() ? std::string("(config)") : c_.source_path;
        auto it = c_.field_lines.find(key);
        if (it == c_.field_lines.end()) {
            // An element of a list: fall back to the list's line.
            const size_t br = key.find('[');
            if (br != std::string::npos) it = c_.field_lines.find(key.substr(0, br));
        }
        if (it != c_.field_lines.end()) where += ":" + std::to_string(it->second);
        throw ConfigError(where + ": " + label + ": " + msg);
    }
    void fail(const std::string& key, const std::string& msg) const { fail(key, key, msg); }

    // The range of a number: [lo, hi], lo excluded when lo_open.
    struct Range {
        double lo, hi;
        bool lo_open = false;
    };

    void check(const std::string& key, const std::string& label, double v, const Range& r) const
    {
        const std::string s = fmt(v);
        if (!std::isfinite(v)) fail(key, label, s + " is not finite");
        const std::string must = (r.lo_open ? ", must be > " : ", must be >= ") + fmt(r.lo);
        if (r.lo_open ? !(v > r.lo) : v < r.lo) {
            if (r.lo == 0) fail(key, label, s + (v < 0 ? " is negative" : " is zero") + must);
            fail(key, label, s + (v == r.lo ? " is not above " : " is below ") + fmt(r.lo) + must);
        }
        if (v > r.hi) fail(key, label, s + " is above " + fmt(r.hi) + ", must be <= " + fmt(r.hi));
    }
    void check(const std::string& key, double v, const Range& r) const { check(key, key, v, r); }

    void joints(const std::string& key, const Arr6& a, const Range& r) const
    {
        for (int j = 0; j < kJoints; ++j) {
            const std::string k = key + "[" + std::to_string(j) + "]";
            check(k, k + " (joint " + std::to_string(j + 1) + ")", a[j], r);
        }
    }

    void integer(const std::string& key, int v, int lo, int hi) const
    {
        if (v < lo || v > hi) fail(key, std::to_string(v) + " is outside " + int_range(lo, hi));
    }

    void oil(const OilConfig& o) const
    {
        const std::string p = "oils." + o.name;
        if (o.p_mpa.empty()) fail(p + ".p_mpa", "is empty");
        if (o.p_mpa.size() > static_cast<size_t>(kMaxOilKnots))
            fail(p + ".p_mpa",
                 "has " + std::to_string(o.p_mpa.size()) + " points, at most " + std::to_string(kMaxOilKnots));
        if (o.nu_cst.size() != o.p_mpa.size())
            fail(p + ".nu_cst",
                 "has " + std::to_string(o.nu_cst.size()) + " values but p_mpa has " + std::to_string(o.p_mpa.size()));
        for (size_t i = 0; i < o.p_mpa.size(); ++i) {
            const std::string k = p + ".p_mpa[" + std::to_string(i) + "]";
            check(k, o.p_mpa[i], {0, 1000});
            if (i > 0 && !(o.p_mpa[i] > o.p_mpa[i - 1]))
                fail(k, fmt(o.p_mpa[i]) + " is not above the previous pressure " + fmt(o.p_mpa[i - 1]) +
                            " (pressures must increase)");
        }
        bool any_zero = false, any_positive = false;
        for (size_t i = 0; i < o.nu_cst.size(); ++i) {
            const std::string k = p + ".nu_cst[" + std::to_string(i) + "]";
            if (o.nu_cst[i] < 0) fail(k, fmt(o.nu_cst[i]) + " is a negative viscosity");
            check(k, o.nu_cst[i], {0, 1e7});
            (o.nu_cst[i] == 0 ? any_zero : any_positive) = true;
        }
        if (any_zero && any_positive)
            fail(p + ".nu_cst", "mixes zero and positive viscosities (all 0 means a dry joint)");
        check(p + ".density_kg_m3", o.density_kg_m3, {0, 2000, any_positive}); // 0 only for a dry joint
        check(p + ".beta_per_k", o.beta_per_k, {0, 1});
    }

    // The delays, and each numeric field of the row in its range (table.hpp: Key).
    void alarm(const alarm::Descriptor& row, const AlarmConfig& a) const
    {
        const std::string p = std::string("alarms.") + row.name + ".";
        check(p + "on_delay_s", a.on_delay_s, {0, 3600});
        check(p + "off_delay_s", a.off_delay_s, {0, 3600});
        for (size_t i = 0; i < row.keys.size(); ++i) {
            const alarm::Key& k = row.keys[i];
            if (!k.name) continue;
            const std::string key = p + k.name;
            const double v = a.value[i];
            check(key, v, {k.min, k.max, k.min_open});
            if (!k.below) continue;
            for (size_t o = 0; o < row.keys.size(); ++o)
                if (row.keys[o].name && std::string(row.keys[o].name) == k.below && !(v < a.value[o]))
                    fail(key, fmt(v) + " is not below " + k.below + " " + fmt(a.value[o]));
        }
    }

    // Every number in its documented range (config.hpp, the shipped YAML's comments,
    // host/README.md): what an arm, a tank and a bus can physically be, with margin.
    void arm() const
    {
        joints("links.radius_m", c_.links.radius_m, {0, 1, true});
        joints("links.volume_m3", c_.links.volume_m3, {0, 1});
        if (c_.links.mass_kg) joints("links.mass_kg", *c_.links.mass_kg, {0, 1000, true});
        joints("actuators.ratio", c_.actuators.ratio, {0, 10000, true});
        joints("actuators.efficiency", c_.actuators.efficiency, {0, 1, true});
        joints("actuators.motor_peak_torque_nm", c_.actuators.motor_peak_torque_nm, {0, 1000, true});
        joints("actuators.rated_speed_rad_s", c_.actuators.rated_speed_rad_s, {0, 100, true});
        joints("actuators.c_v_m3", c_.actuators.c_v_m3, {0, 10});
        joints("actuators.torque_constant_nm_a", c_.actuators.torque_constant_nm_a, {0, 100, true});
        check("actuators.no_load_factor", c_.actuators.no_load_factor, {1, 10});
        joints("friction.coulomb_nm", c_.friction.coulomb_nm, {0, 10000});
        check("hydrodynamics.rho_w_kg_m3", c_.hydrodynamics.rho_w_kg_m3, {0, 2000});
        check("hydrodynamics.g_m_s2", c_.hydrodynamics.g_m_s2, {0, 20});
        check("hydrodynamics.c_r", c_.hydrodynamics.c_r, {0, 10});
        check("hydrodynamics.c_m", c_.hydrodynamics.c_m, {0, 10});
        integer("hydrodynamics.quadrature_points", c_.hydrodynamics.quadrature_points, 1, kMaxQuadraturePoints);
        check("payload.mass_kg", c_.payload.mass_kg, {0, 1000});
        check("payload.volume_m3", c_.payload.volume_m3, {0, 1});
    }

    // The measured viscous torque's settings (estimate/viscous.hpp).
    void estimation() const
    {
        const EstimationConfig& e = c_.estimation;
        check("estimation.time_constant_s", e.time_constant_s, {0, 3600, true});
        check("estimation.min_speed_rad_s", e.min_speed_rad_s, {0, 10, true});
        check("estimation.max_accel_rad_s2", e.max_accel_rad_s2, {0, 1000, true});
        integer("estimation.min_samples", e.min_samples, 1, 1000000);
        integer("estimation.min_joints", e.min_joints, 1, kJoints);
        check("estimation.max_rel_se", e.max_rel_se, {0, 1, true});
        check("estimation.max_rel_se_friction", e.max_rel_se_friction, {0, 10, true});
    }

    void bus_and_publish() const
    {
        check("oil_temperature.t_ref_c", c_.oil_temperature.t_ref_c, {-40, 150});
        check("depth.mpa_per_m", c_.depth.mpa_per_m, {0, 1, true});
        joints("encoders.offset_rad", c_.encoders.offset_rad, {-2 * M_PI, 2 * M_PI});
        for (int j = 0; j < kJoints; ++j)
            if (c_.encoders.sign[j] != 1 && c_.encoders.sign[j] != -1) {
                const std::string k = "encoders.sign[" + std::to_string(j) + "]";
                fail(k, k + " (joint " + std::to_string(j + 1) + ")",
                     std::to_string(c_.encoders.sign[j]) + " is not +1 or -1");
            }
        check("bus.sync_period_s", c_.bus.sync_period_s, {1e-4, 1});
        check("bus.joint_stale_periods", c_.bus.joint_stale_periods, {0, 1000, true});
        check("bus.pressure_stale_s", c_.bus.pressure_stale_s, {0, 3600, true});
        check("bus.node_lost_s", c_.bus.node_lost_s, {0, 3600, true});
        check("bus.partial_after_periods", c_.bus.partial_after_periods, {0, 1000, true});
        for (char ch : c_.publish.channel_prefix)
            if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-' || ch == '.'))
                fail("publish.channel_prefix",
                     "'" + c_.publish.channel_prefix + "' has a character outside [A-Za-z0-9_.-]");
        integer("publish.dexterity_decimation", c_.publish.dexterity_decimation, 1, kMaxDecimation);
        check("publish.status_period_s", c_.publish.status_period_s, {0, 3600, true});
        check("record.split_mb", c_.record.split_mb, {0, 1e6});
        if (c_.record.split_mb > 0 && c_.record.rotate == 0)
            fail("record.split_mb",
                 fmt(c_.record.split_mb) + " needs record.rotate > 0 (the files PATH.0, PATH.1, ...)");
    }

    void run() const
    {
        if (c_.urdf_path.empty()) fail("urdf", "is empty");
        if (c_.tool_link.empty()) fail("tool_link", "is empty");
        arm();
        if (c_.oils.empty()) fail("oils", "is empty");
        for (const auto& kv : c_.oils) oil(kv.second);
        if (!c_.oils.count(c_.oil)) {
            std::string names;
            for (const auto& kv : c_.oils) names += (names.empty() ? "" : ", ") + kv.first;
            fail("oil", "'" + c_.oil + "' is not one of the oils (" + names + ")");
        }
        estimation();
        bus_and_publish();
        for (const alarm::Descriptor& row : alarm::table()) {
            if (row.fixed) continue;
            const auto it = c_.alarms.find(row.name);
            if (it == c_.alarms.end()) fail(std::string("alarms.") + row.name, "missing field");
            alarm(row, it->second);
        }
        operations();
    }

    void operations() const
    {
        check("journal.retention_days", c_.journal.retention_days, {0, 36500, true});
        check("commands.window_s", c_.commands.window_s, {0, 3600, true});
        check("commands.shelve_max_s", c_.commands.shelve_max_s, {0, 7 * 86400, true});
        const SuppressionConfig& s = c_.suppression;
        check("suppression.launch_recovery_mpa", s.launch_recovery_min_mpa, {0, 200});
        check("suppression.launch_recovery_mpa", s.launch_recovery_max_mpa, {0, 200});
        check("suppression.launch_recovery_hold_s", s.launch_recovery_hold_s, {0, 3600});
        if (c_.field_lines.count("suppression.launch_recovery_mpa") &&
            s.launch_recovery_max_mpa < s.launch_recovery_min_mpa)
            fail("suppression.launch_recovery_mpa",
                 "max " + fmt(s.launch_recovery_max_mpa) + " is below min " + fmt(s.launch_recovery_min_mpa));
    }

private:
    const Config& c_;
};

} // namespace

namespace {

// Where each YAML document of a text starts, and its first node: the parser's events, no nodes.
struct DocumentMarks : YAML::EventHandler {
    struct Doc {
        YAML::Mark start, node;
        bool has_node = false;
    };
    std::vector<Doc> docs;
    void OnDocumentStart(const YAML::Mark& m) override { docs.push_back({m, m, false}); }
    void OnDocumentEnd() override {}
    void OnNull(const YAML::Mark& m, YAML::anchor_t) override { node(m); }
    void OnAlias(const YAML::Mark& m, YAML::anchor_t) override { node(m); }
    void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t, const std::string&) override { node(m); }
    void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override
    {
        node(m);
    }
    void OnSequenceEnd() override {}
    void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override
    {
        node(m);
    }
    void OnMapEnd() override {}

private:
    void node(const YAML::Mark& m)
    {
        if (!docs.empty() && !docs.back().has_node) docs.back().node = m, docs.back().has_node = true;
    }
};

// The text holds at most one document. The documents are counted with the parser, two at most:
// yaml-cpp 0.7's LoadAll repeats forever when a token starts no node (a stray ',' or ']' at the
// top), for its parser then returns the same empty document at the same place on every call
// (jbeder/yaml-cpp#1319). Here a second document where the first began is that syntax error.
void check_one_document(const std::string& path, const std::string& text)
{
    std::istringstream in(text);
    YAML::Parser parser(in);
    DocumentMarks marks;
    if (!parser.HandleNextDocument(marks) || !parser.HandleNextDocument(marks)) return;
    const DocumentMarks::Doc& first = marks.docs.front();
    const DocumentMarks::Doc& second = marks.docs.back();
    if (second.start.pos == first.start.pos) {
        const size_t at = size_t(std::max(0, second.start.pos));
        const std::string what = at < text.size() ? "'" + text.substr(at, 1) + "'" : "end of text";
        throw ConfigError(path + ":" + std::to_string(second.start.line + 1) + ": YAML syntax: " + what +
                          " at column " + std::to_string(second.start.column + 1) + " starts no value");
    }
    const int line = second.node.line >= 0 ? second.node.line + 1 : 0;
    throw ConfigError(path + (line ? ":" + std::to_string(line) : std::string()) +
                      ": a second YAML document (after '---'): the configuration is one document");
}

// One YAML document, read whole and bounded first (a regular file of at most 1 MiB:
// YAML::LoadFile reads any stream to its end, /dev/zero forever), its keys unique.
YAML::Node load_document(const std::string& path, Config& cfg)
{
    const std::string text = util::read_regular<ConfigError>(path, util::kYaml);
    YAML::Node root;
    try {
        check_one_document(path, text);
        root = YAML::Load(text);
    } catch (const YAML::DeepRecursion& e) { // yaml-cpp's own guard, whose message is "bad file"
        throw ConfigError(path + ":" + std::to_string(e.mark.line + 1) +
                          ": YAML syntax: nesting reaches the parser's limit of " + std::to_string(e.depth()) +
                          " levels");
    } catch (const YAML::Exception& e) {
        throw ConfigError(path + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax: " + e.msg);
    }
    try {
        Parser(path, cfg).unique_keys(root, "");
    } catch (const YAML::Exception& e) {
        throw ConfigError(path + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
    }
    return root;
}

// Parse `root` of `path` with one of the Parser's readers, YAML's errors named like ours.
template <class F> void parse_with(const std::string& path, Config& cfg, F read)
{
    try {
        Parser p(path, cfg);
        read(p);
    } catch (const YAML::Exception& e) {
        throw ConfigError(path + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
    }
}

} // namespace

Config load_config(const std::string& yaml_path)
{
    Config cfg;
    cfg.source_path = yaml_path;
    const YAML::Node root = load_document(yaml_path, cfg);
    parse_with(yaml_path, cfg, [&](Parser& p) { p.parse(root); });
    if (root["calibration"]) { // dexmon calibrate's fragment, relative to this file
        const std::string name = root["calibration"].Scalar();
        const std::string path = !name.empty() && name[0] == '/' ? name : dir_of(yaml_path) + name;
        const YAML::Node cal = load_document(path, cfg);
        parse_with(path, cfg, [&](Parser& p) { p.calibration(cal); });
    }
    validate(cfg);
    return cfg;
}

void validate(const Config& cfg) { Checker(cfg).run(); }

const OilConfig& selected_oil(const Config& cfg)
{
    const auto it = cfg.oils.find(cfg.oil);
    if (it == cfg.oils.end())
        throw ConfigError((cfg.source_path.empty() ? std::string("(config)") : cfg.source_path) + ": oil: '" + cfg.oil +
                          "' is not one of the oils");
    return it->second;
}

const char* to_string(SpeedMode m) { return m == SpeedMode::limit ? "limit" : "measured"; }
const char* to_string(ViscositySource s) { return s == ViscositySource::table ? "table" : "measured"; }

const char* to_string(Severity s)
{
    switch (s) {
    case Severity::info: return "info";
    case Severity::warning: return "warning";
    case Severity::critical: return "critical";
    }
    return "?";
}

} // namespace dexmon
