// Strict YAML loader of dexmon's Config: parse (types, missing/unknown keys) then validate
// (ranges, cross-field rules). Every error names file, line (where known) and field path.
#include "dexmon/config/config.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <set>
#include <sstream>

namespace dexmon {
namespace {

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(12);
  s << v;
  return s.str();
}

std::string dir_of(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}

// Parsing: yaml-cpp nodes -> Config fields, recording the line of every field read.
class Parser {
 public:
  Parser(const std::string& file, Config& cfg) : file_(file), cfg_(cfg) {}

  [[noreturn]] void fail(const YAML::Node& at, const std::string& path, const std::string& msg) {
    std::string where = file_;
    if (at.IsDefined() && at.Mark().line >= 0) where += ":" + std::to_string(at.Mark().line + 1);
    throw ConfigError(where + ": " + path + ": " + msg);
  }

  // A mapping whose keys are exactly `required` plus any of `optional`.
  void keys(const YAML::Node& map, const std::string& path, std::initializer_list<const char*> required,
            std::initializer_list<const char*> optional = {}) {
    if (!map.IsMap()) fail(map, path.empty() ? "(top level)" : path, "must be a mapping");
    std::set<std::string> allowed;
    for (const char* k : required) allowed.insert(k);
    for (const char* k : optional) allowed.insert(k);
    for (const auto& kv : map) {
      const std::string k = kv.first.as<std::string>();
      if (!allowed.count(k)) fail(kv.first, join(path, k), "unknown field");
    }
    for (const char* k : required)
      if (!map[k]) fail(map, join(path, k), "missing field");
  }

  static std::string join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }

  void mark(const YAML::Node& n, const std::string& path) {
    if (n.Mark().line >= 0) cfg_.field_lines[path] = n.Mark().line + 1;
  }

  double number(const YAML::Node& n, const std::string& path) {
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

  int integer(const YAML::Node& n, const std::string& path) {
    mark(n, path);
    if (!n.IsScalar()) fail(n, path, "must be an integer");
    try {
      return n.as<int>();
    } catch (const YAML::Exception&) {
      fail(n, path, "'" + n.Scalar() + "' is not an integer");
    }
  }

  bool boolean(const YAML::Node& n, const std::string& path) {
    mark(n, path);
    if (!n.IsScalar()) fail(n, path, "must be true or false");
    try {
      return n.as<bool>();
    } catch (const YAML::Exception&) {
      fail(n, path, "'" + n.Scalar() + "' is not true or false");
    }
  }

  std::string string(const YAML::Node& n, const std::string& path) {
    mark(n, path);
    if (!n.IsScalar() || n.Scalar().empty()) fail(n, path, "must be a non-empty string");
    return n.Scalar();
  }

  std::vector<double> list(const YAML::Node& n, const std::string& path) {
    mark(n, path);
    if (!n.IsSequence()) fail(n, path, "must be a list of numbers");
    std::vector<double> out;
    for (size_t i = 0; i < n.size(); ++i)
      out.push_back(number(n[i], path + "[" + std::to_string(i) + "]"));
    return out;
  }

  Arr6 arr6(const YAML::Node& n, const std::string& path) {
    const std::vector<double> v = list(n, path);
    if (v.size() != kJoints)
      fail(n, path, "has " + std::to_string(v.size()) + " values, needs 6 (one per joint)");
    Arr6 a{};
    std::copy(v.begin(), v.end(), a.begin());
    return a;
  }

  Severity severity(const YAML::Node& n, const std::string& path) {
    const std::string s = string(n, path);
    if (s == "info") return Severity::info;
    if (s == "warning") return Severity::warning;
    if (s == "critical") return Severity::critical;
    fail(n, path, "'" + s + "' is not info, warning or critical");
  }

  void parse(const YAML::Node& root);

 private:
  void alarm(const YAML::Node& alarms, const char* name, AlarmConfig& a, const char* threshold_key,
             const char* critical_key, const char* deadband_key, bool has_severity,
             const char* condition_key = nullptr);

  std::string file_;
  Config& cfg_;
};

void Parser::alarm(const YAML::Node& alarms, const char* name, AlarmConfig& a,
                   const char* threshold_key, const char* critical_key, const char* deadband_key,
                   bool has_severity, const char* condition_key) {
  const std::string path = std::string("alarms.") + name;
  const YAML::Node n = alarms[name];
  std::vector<const char*> req = {"enabled", "on_delay_s", "off_delay_s"};
  if (has_severity) req.push_back("severity");
  for (const char* k : {threshold_key, critical_key, deadband_key, condition_key})
    if (k) req.push_back(k);
  if (!n.IsMap()) fail(n.IsDefined() ? n : alarms, path, "must be a mapping");
  std::set<std::string> allowed(req.begin(), req.end());
  for (const auto& kv : n) {
    const std::string k = kv.first.as<std::string>();
    if (!allowed.count(k)) fail(kv.first, join(path, k), "unknown field");
  }
  for (const char* k : req)
    if (!n[k]) fail(n, join(path, k), "missing field");
  a.enabled = boolean(n["enabled"], join(path, "enabled"));
  a.severity = has_severity ? severity(n["severity"], join(path, "severity")) : Severity::warning;
  if (threshold_key) a.threshold = number(n[threshold_key], join(path, threshold_key));
  if (critical_key) a.critical = number(n[critical_key], join(path, critical_key));
  if (condition_key) a.condition_max = number(n[condition_key], join(path, condition_key));
  if (deadband_key) a.deadband = number(n[deadband_key], join(path, deadband_key));
  a.on_delay_s = number(n["on_delay_s"], join(path, "on_delay_s"));
  a.off_delay_s = number(n["off_delay_s"], join(path, "off_delay_s"));
}

void Parser::parse(const YAML::Node& root) {
  keys(root, "",
       {"urdf", "tool_link", "links", "actuators", "friction", "hydrodynamics", "payload", "oils",
        "oil", "oil_temperature", "depth", "speed_mode", "encoders", "bus", "publish", "alarms"});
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
       {"ratio", "efficiency", "motor_peak_torque_nm", "rated_speed_rad_s", "c_v_m3",
        "no_load_factor"});
  c.actuators.ratio = arr6(act["ratio"], "actuators.ratio");
  c.actuators.efficiency = arr6(act["efficiency"], "actuators.efficiency");
  c.actuators.motor_peak_torque_nm = arr6(act["motor_peak_torque_nm"], "actuators.motor_peak_torque_nm");
  c.actuators.rated_speed_rad_s = arr6(act["rated_speed_rad_s"], "actuators.rated_speed_rad_s");
  c.actuators.c_v_m3 = arr6(act["c_v_m3"], "actuators.c_v_m3");
  c.actuators.no_load_factor = number(act["no_load_factor"], "actuators.no_load_factor");

  keys(root["friction"], "friction", {"coulomb_nm"});
  c.friction.coulomb_nm = arr6(root["friction"]["coulomb_nm"], "friction.coulomb_nm");

  const YAML::Node hy = root["hydrodynamics"];
  keys(hy, "hydrodynamics", {"rho_w_kg_m3", "g_m_s2", "c_r", "c_m", "quadrature_points"});
  c.hydrodynamics.rho_w_kg_m3 = number(hy["rho_w_kg_m3"], "hydrodynamics.rho_w_kg_m3");
  c.hydrodynamics.g_m_s2 = number(hy["g_m_s2"], "hydrodynamics.g_m_s2");
  c.hydrodynamics.c_r = number(hy["c_r"], "hydrodynamics.c_r");
  c.hydrodynamics.c_m = number(hy["c_m"], "hydrodynamics.c_m");
  c.hydrodynamics.quadrature_points = integer(hy["quadrature_points"], "hydrodynamics.quadrature_points");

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
  if (sm == "limit") c.speed_mode = SpeedMode::limit;
  else if (sm == "measured") c.speed_mode = SpeedMode::measured;
  else fail(root["speed_mode"], "speed_mode", "'" + sm + "' is not limit or measured");

  const YAML::Node enc = root["encoders"];
  keys(enc, "encoders", {"offset_rad", "sign"});
  c.encoders.offset_rad = arr6(enc["offset_rad"], "encoders.offset_rad");
  {
    const YAML::Node s = enc["sign"];
    mark(s, "encoders.sign");
    if (!s.IsSequence() || s.size() != kJoints)
      fail(s, "encoders.sign", "needs a list of 6 values (+1 or -1)");
    for (int j = 0; j < kJoints; ++j)
      c.encoders.sign[j] = integer(s[j], "encoders.sign[" + std::to_string(j) + "]");
  }

  const YAML::Node bus = root["bus"];
  keys(bus, "bus", {"sync_period_s", "joint_stale_periods", "pressure_stale_s", "node_lost_s",
                    "partial_after_periods"});
  c.bus.sync_period_s = number(bus["sync_period_s"], "bus.sync_period_s");
  c.bus.joint_stale_periods = number(bus["joint_stale_periods"], "bus.joint_stale_periods");
  c.bus.pressure_stale_s = number(bus["pressure_stale_s"], "bus.pressure_stale_s");
  c.bus.node_lost_s = number(bus["node_lost_s"], "bus.node_lost_s");
  c.bus.partial_after_periods = number(bus["partial_after_periods"], "bus.partial_after_periods");

  const YAML::Node pub = root["publish"];
  keys(pub, "publish", {"channel_prefix", "dexterity_decimation", "status_period_s"});
  c.publish.channel_prefix = string(pub["channel_prefix"], "publish.channel_prefix");
  c.publish.dexterity_decimation = integer(pub["dexterity_decimation"], "publish.dexterity_decimation");
  c.publish.status_period_s = number(pub["status_period_s"], "publish.status_period_s");

  const YAML::Node al = root["alarms"];
  keys(al, "alarms",
       {"DEXTERITY_LOW", "TORQUE_BOUND_EXHAUSTED", "SENSOR_STALE", "NODE_LOST", "E2E_ERRORS",
        "CAN_BUS_OFF", "CAN_ERROR_PASSIVE", "DEPTH_RATING", "NEAR_SINGULAR"});
  AlarmsConfig& a = c.alarms;
  alarm(al, "DEXTERITY_LOW", a.dexterity_low, "warning_m", "critical_m", "deadband_m", false);
  a.dexterity_low.severity = Severity::warning;
  alarm(al, "TORQUE_BOUND_EXHAUSTED", a.torque_bound_exhausted, "threshold_fraction", nullptr,
        "deadband_fraction", true);
  alarm(al, "SENSOR_STALE", a.sensor_stale, nullptr, nullptr, nullptr, true);
  alarm(al, "NODE_LOST", a.node_lost, nullptr, nullptr, nullptr, true);
  alarm(al, "E2E_ERRORS", a.e2e_errors, "threshold_per_s", nullptr, "deadband_per_s", true);
  alarm(al, "CAN_BUS_OFF", a.can_bus_off, nullptr, nullptr, nullptr, true);
  alarm(al, "CAN_ERROR_PASSIVE", a.can_error_passive, nullptr, nullptr, nullptr, true);
  alarm(al, "DEPTH_RATING", a.depth_rating, "threshold_mpa", nullptr, "deadband_mpa", true);
  alarm(al, "NEAR_SINGULAR", a.near_singular, "manipulability_min_m3", nullptr, "deadband_fraction",
        true, "condition_max");
}

// Validation over the parsed struct; field_lines gives the line where the field came from.
class Checker {
 public:
  explicit Checker(const Config& c) : c_(c) {}

  [[noreturn]] void fail(const std::string& key, const std::string& label, const std::string& msg) const {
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

  enum Rule { kPositive, kNonNegative, kUnit01, kAtLeast1, kFinite };

  void check(const std::string& key, const std::string& label, double v, Rule r) const {
    const std::string s = fmt(v);
    if (!std::isfinite(v)) fail(key, label, s + " is not finite");
    switch (r) {
      case kPositive:
        if (!(v > 0)) fail(key, label, s + (v < 0 ? " is negative" : " is zero") + ", must be > 0");
        break;
      case kNonNegative:
        if (v < 0) fail(key, label, s + " is negative, must be >= 0");
        break;
      case kUnit01:
        if (v > 1) fail(key, label, s + " is above 1");
        if (!(v > 0)) fail(key, label, s + " is not above 0");
        break;
      case kAtLeast1:
        if (v < 1) fail(key, label, s + " is below 1");
        break;
      case kFinite:
        break;
    }
  }
  void check(const std::string& key, double v, Rule r) const { check(key, key, v, r); }

  void joints(const std::string& key, const Arr6& a, Rule r) const {
    for (int j = 0; j < kJoints; ++j) {
      const std::string k = key + "[" + std::to_string(j) + "]";
      check(k, k + " (joint " + std::to_string(j + 1) + ")", a[j], r);
    }
  }

  void oil(const OilConfig& o) const {
    const std::string p = "oils." + o.name;
    if (o.p_mpa.empty()) fail(p + ".p_mpa", "is empty");
    if (o.p_mpa.size() > static_cast<size_t>(kMaxOilKnots))
      fail(p + ".p_mpa", "has " + std::to_string(o.p_mpa.size()) + " points, at most " +
                             std::to_string(kMaxOilKnots));
    if (o.nu_cst.size() != o.p_mpa.size())
      fail(p + ".nu_cst", "has " + std::to_string(o.nu_cst.size()) + " values but p_mpa has " +
                              std::to_string(o.p_mpa.size()));
    check(p + ".p_mpa[0]", o.p_mpa[0], kNonNegative);
    for (size_t i = 1; i < o.p_mpa.size(); ++i)
      if (!(o.p_mpa[i] > o.p_mpa[i - 1]))
        fail(p + ".p_mpa[" + std::to_string(i) + "]",
             fmt(o.p_mpa[i]) + " is not above the previous pressure " + fmt(o.p_mpa[i - 1]) +
                 " (pressures must increase)");
    bool any_zero = false, any_positive = false;
    for (size_t i = 0; i < o.nu_cst.size(); ++i) {
      const std::string k = p + ".nu_cst[" + std::to_string(i) + "]";
      if (o.nu_cst[i] < 0) fail(k, fmt(o.nu_cst[i]) + " is a negative viscosity");
      (o.nu_cst[i] == 0 ? any_zero : any_positive) = true;
    }
    if (any_zero && any_positive)
      fail(p + ".nu_cst", "mixes zero and positive viscosities (all 0 means a dry joint)");
    if (any_positive) check(p + ".density_kg_m3", o.density_kg_m3, kPositive);
    else check(p + ".density_kg_m3", o.density_kg_m3, kNonNegative);
    check(p + ".beta_per_k", o.beta_per_k, kNonNegative);
  }

  void alarm(const std::string& name, const AlarmConfig& a, const char* thr, const char* db) const {
    const std::string p = "alarms." + name + ".";
    check(p + "on_delay_s", a.on_delay_s, kNonNegative);
    check(p + "off_delay_s", a.off_delay_s, kNonNegative);
    if (thr) check(p + thr, a.threshold, kNonNegative);
    if (db) check(p + db, a.deadband, kNonNegative);
  }

  void run() const {
    if (c_.urdf_path.empty()) fail("urdf", "is empty");
    if (c_.tool_link.empty()) fail("tool_link", "is empty");
    joints("links.radius_m", c_.links.radius_m, kPositive);
    joints("links.volume_m3", c_.links.volume_m3, kNonNegative);
    if (c_.links.mass_kg) joints("links.mass_kg", *c_.links.mass_kg, kPositive);
    joints("actuators.ratio", c_.actuators.ratio, kPositive);
    joints("actuators.efficiency", c_.actuators.efficiency, kUnit01);
    joints("actuators.motor_peak_torque_nm", c_.actuators.motor_peak_torque_nm, kPositive);
    joints("actuators.rated_speed_rad_s", c_.actuators.rated_speed_rad_s, kPositive);
    joints("actuators.c_v_m3", c_.actuators.c_v_m3, kNonNegative);
    check("actuators.no_load_factor", c_.actuators.no_load_factor, kAtLeast1);
    joints("friction.coulomb_nm", c_.friction.coulomb_nm, kNonNegative);
    check("hydrodynamics.rho_w_kg_m3", c_.hydrodynamics.rho_w_kg_m3, kNonNegative);
    check("hydrodynamics.g_m_s2", c_.hydrodynamics.g_m_s2, kNonNegative);
    check("hydrodynamics.c_r", c_.hydrodynamics.c_r, kNonNegative);
    check("hydrodynamics.c_m", c_.hydrodynamics.c_m, kNonNegative);
    const int qp = c_.hydrodynamics.quadrature_points;
    if (qp < 1 || qp > 16)
      fail("hydrodynamics.quadrature_points", std::to_string(qp) + " is outside 1..16");
    check("payload.mass_kg", c_.payload.mass_kg, kNonNegative);
    check("payload.volume_m3", c_.payload.volume_m3, kNonNegative);
    if (c_.oils.empty()) fail("oils", "is empty");
    for (const auto& kv : c_.oils) oil(kv.second);
    if (!c_.oils.count(c_.oil)) {
      std::string names;
      for (const auto& kv : c_.oils) names += (names.empty() ? "" : ", ") + kv.first;
      fail("oil", "'" + c_.oil + "' is not one of the oils (" + names + ")");
    }
    check("oil_temperature.t_ref_c", c_.oil_temperature.t_ref_c, kFinite);
    check("depth.mpa_per_m", c_.depth.mpa_per_m, kPositive);
    joints("encoders.offset_rad", c_.encoders.offset_rad, kFinite);
    for (int j = 0; j < kJoints; ++j)
      if (c_.encoders.sign[j] != 1 && c_.encoders.sign[j] != -1) {
        const std::string k = "encoders.sign[" + std::to_string(j) + "]";
        fail(k, k + " (joint " + std::to_string(j + 1) + ")",
             std::to_string(c_.encoders.sign[j]) + " is not +1 or -1");
      }
    check("bus.sync_period_s", c_.bus.sync_period_s, kPositive);
    check("bus.joint_stale_periods", c_.bus.joint_stale_periods, kPositive);
    check("bus.pressure_stale_s", c_.bus.pressure_stale_s, kPositive);
    check("bus.node_lost_s", c_.bus.node_lost_s, kPositive);
    check("bus.partial_after_periods", c_.bus.partial_after_periods, kPositive);
    for (char ch : c_.publish.channel_prefix)
      if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-' || ch == '.'))
        fail("publish.channel_prefix", "'" + c_.publish.channel_prefix +
                                           "' has a character outside [A-Za-z0-9_.-]");
    if (c_.publish.dexterity_decimation < 1)
      fail("publish.dexterity_decimation",
           std::to_string(c_.publish.dexterity_decimation) + " is below 1");
    check("publish.status_period_s", c_.publish.status_period_s, kPositive);

    const AlarmsConfig& a = c_.alarms;
    alarm("DEXTERITY_LOW", a.dexterity_low, "warning_m", "deadband_m");
    check("alarms.DEXTERITY_LOW.critical_m", a.dexterity_low.critical, kNonNegative);
    if (!(a.dexterity_low.critical < a.dexterity_low.threshold))
      fail("alarms.DEXTERITY_LOW.critical_m", fmt(a.dexterity_low.critical) +
                                                  " is not below warning_m " +
                                                  fmt(a.dexterity_low.threshold));
    alarm("TORQUE_BOUND_EXHAUSTED", a.torque_bound_exhausted, "threshold_fraction", "deadband_fraction");
    if (a.torque_bound_exhausted.threshold > 1)
      fail("alarms.TORQUE_BOUND_EXHAUSTED.threshold_fraction",
           fmt(a.torque_bound_exhausted.threshold) + " is above 1");
    alarm("SENSOR_STALE", a.sensor_stale, nullptr, nullptr);
    alarm("NODE_LOST", a.node_lost, nullptr, nullptr);
    alarm("E2E_ERRORS", a.e2e_errors, "threshold_per_s", "deadband_per_s");
    alarm("CAN_BUS_OFF", a.can_bus_off, nullptr, nullptr);
    alarm("CAN_ERROR_PASSIVE", a.can_error_passive, nullptr, nullptr);
    alarm("DEPTH_RATING", a.depth_rating, "threshold_mpa", "deadband_mpa");
    check("alarms.DEPTH_RATING.threshold_mpa", a.depth_rating.threshold, kPositive);
    alarm("NEAR_SINGULAR", a.near_singular, "manipulability_min_m3", "deadband_fraction");
    check("alarms.NEAR_SINGULAR.condition_max", a.near_singular.condition_max, kAtLeast1);
  }

 private:
  const Config& c_;
};

}  // namespace

Config load_config(const std::string& yaml_path) {
  Config cfg;
  cfg.source_path = yaml_path;
  YAML::Node root;
  try {
    root = YAML::LoadFile(yaml_path);
  } catch (const YAML::BadFile&) {
    throw ConfigError(yaml_path + ": cannot open the file");
  } catch (const YAML::Exception& e) {
    throw ConfigError(yaml_path + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax: " + e.msg);
  }
  try {
    Parser(yaml_path, cfg).parse(root);
  } catch (const YAML::Exception& e) {
    throw ConfigError(yaml_path + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  validate(cfg);
  return cfg;
}

void validate(const Config& cfg) { Checker(cfg).run(); }

const OilConfig& selected_oil(const Config& cfg) {
  const auto it = cfg.oils.find(cfg.oil);
  if (it == cfg.oils.end())
    throw ConfigError((cfg.source_path.empty() ? std::string("(config)") : cfg.source_path) +
                      ": oil: '" + cfg.oil + "' is not one of the oils");
  return it->second;
}

const char* to_string(SpeedMode m) { return m == SpeedMode::limit ? "limit" : "measured"; }

const char* to_string(Severity s) {
  switch (s) {
    case Severity::info: return "info";
    case Severity::warning: return "warning";
    case Severity::critical: return "critical";
  }
  return "?";
}

}  // namespace dexmon
