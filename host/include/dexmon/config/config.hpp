// dexmon configuration (deepsea_arm.yaml): actuators, oils, hydrodynamics, encoders, bus, alarms.
// Parsed strictly by yaml-cpp: a missing, unknown or out-of-range field throws ConfigError.
//
// Example message: "deepsea_arm.yaml:23: actuators.efficiency[2]: 1.3 is above 1".
// Units are in the field names (SI inside; cSt and MPa only where the name says so).
#pragma once

#include <array>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace dexmon {

constexpr int kJoints = 6;
using Arr6 = std::array<double, kJoints>;

// Every configuration, URDF or command-line input error. what() names the file, the
// field path (and the line where yaml-cpp knows it) and what is wrong.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct LinksConfig {
  std::optional<Arr6> mass_kg;  // optional override of the URDF masses (inertia scaled with it)
  Arr6 radius_m{};              // Morison cylinder radius
  Arr6 volume_m3{};             // displaced volume, buoyancy at the link's centre of mass
};

struct ActuatorsConfig {
  Arr6 ratio{};                 // reduction ratio I (> 0)
  Arr6 efficiency{};            // eta, in (0, 1]
  Arr6 motor_peak_torque_nm{};  // tau_mot_max at the motor shaft
  Arr6 rated_speed_rad_s{};     // joint-side rated speed
  Arr6 c_v_m3{};                // Couette coefficient: b = c_v * mu (N m s / rad, motor side)
  double no_load_factor = 1.15; // omega_0 = no_load_factor * I * qd_rated (>= 1)
};

struct FrictionConfig {
  Arr6 coulomb_nm{};  // f_c, seal friction f_j = f_c,j * sign(qd_j)
};

struct HydrodynamicsConfig {
  double rho_w_kg_m3 = 1025;
  double g_m_s2 = 9.81;
  double c_r = 1.1;            // drag coefficient of Eq. 3
  double c_m = 1.0;            // added-mass coefficient of Eq. 3
  int quadrature_points = 8;   // Gauss-Legendre points per link, 1..16
};

struct PayloadConfig {
  double mass_kg = 0;    // point mass at the tool frame
  double volume_m3 = 0;  // its displaced volume
};

constexpr int kMaxOilKnots = 16;

struct OilConfig {
  std::string name;
  double density_kg_m3 = 0;      // unused (may be 0) when every nu is 0 ("none": dry joint)
  std::vector<double> p_mpa;     // strictly increasing, first >= 0, at most kMaxOilKnots
  std::vector<double> nu_cst;    // all > 0, or all == 0 for a dry joint
  double beta_per_k = 0;         // temperature coefficient of nu, >= 0
};

struct OilTemperatureConfig {
  double t_ref_c = 2.0;      // temperature at which the oil tables hold
  bool correction = false;   // apply nu(p,T) = nu(p,T_ref) exp(-beta (T - T_ref))
};

struct DepthConfig {
  double mpa_per_m = 0.01;   // depth_m = p_mpa / mpa_per_m
};

enum class SpeedMode { limit, measured };

struct EncodersConfig {
  Arr6 offset_rad{};                // model angle q_rad = sign * (encoder_rad - offset_rad)
  std::array<int, kJoints> sign{};  // +1 or -1
};

struct BusConfig {
  double sync_period_s = 0.002;
  double joint_stale_periods = 3;
  double pressure_stale_s = 0.1;
  double node_lost_s = 3.0;
  double partial_after_periods = 1.5;
};

struct PublishConfig {
  std::string channel_prefix = "DEXMON_";
  int dexterity_decimation = 1;   // publish every Nth sample set, >= 1
  double status_period_s = 1.0;
};

enum class Severity { info, warning, critical };

// One alarm after ISA-18.2: raise when the value crosses `threshold` (direction per alarm,
// see deepsea_arm.yaml), clear when it is back by `deadband`; delays in seconds.
// DEXTERITY_LOW has two levels: threshold = warning level, critical = critical level.
// NEAR_SINGULAR: threshold = manipulability minimum (m^3), condition_max = J_v condition maximum,
// deadband relative (a fraction of each threshold). YAML keys carry units: warning_m, threshold_mpa...
// Boolean alarms (SENSOR_STALE, NODE_LOST, CAN_BUS_OFF, CAN_ERROR_PASSIVE) have no threshold (NaN).
struct AlarmConfig {
  bool enabled = true;
  Severity severity = Severity::warning;
  double threshold = std::numeric_limits<double>::quiet_NaN();
  double critical = std::numeric_limits<double>::quiet_NaN();
  double condition_max = std::numeric_limits<double>::quiet_NaN();
  double deadband = 0;
  double on_delay_s = 0;
  double off_delay_s = 0;
};

struct AlarmsConfig {
  AlarmConfig dexterity_low;           // I_mean below (m): warning, critical
  AlarmConfig torque_bound_exhausted;  // tau_mod / tau_mod_dry below fraction, per joint
  AlarmConfig sensor_stale;            // any joint or the pressure stale
  AlarmConfig node_lost;               // heartbeat lost
  AlarmConfig e2e_errors;              // dropped frames (E2E verdicts) per second above
  AlarmConfig can_bus_off;
  AlarmConfig can_error_passive;
  AlarmConfig depth_rating;            // pressure above (MPa)
  AlarmConfig near_singular;           // manipulability below (m^3) or condition number above
};

struct Config {
  std::string source_path;   // the YAML file it came from ("" if built in code)
  std::string urdf_path;     // resolved: relative to the YAML's directory
  std::string tool_link = "tool";
  LinksConfig links;
  ActuatorsConfig actuators;
  FrictionConfig friction;
  HydrodynamicsConfig hydrodynamics;
  PayloadConfig payload;
  std::map<std::string, OilConfig> oils;
  std::string oil = "hydraulic_22";  // selected oil (a key of oils)
  OilTemperatureConfig oil_temperature;
  DepthConfig depth;
  SpeedMode speed_mode = SpeedMode::limit;
  EncodersConfig encoders;
  BusConfig bus;
  PublishConfig publish;
  AlarmsConfig alarms;
  std::map<std::string, int> field_lines;  // field path -> 1-based YAML line, for messages
};

// Parse and validate a YAML file. Throws ConfigError naming file, line and field.
Config load_config(const std::string& yaml_path);

// Check every range and cross-field rule of an already parsed (or edited) Config;
// throws ConfigError like load_config. load_config calls it; call it again after edits
// (e.g. a --oil override) and on SIGHUP before swapping in a new file.
void validate(const Config& cfg);

// The selected oil; throws ConfigError if cfg.oil names no oil.
const OilConfig& selected_oil(const Config& cfg);

const char* to_string(SpeedMode m);
const char* to_string(Severity s);

}  // namespace dexmon
