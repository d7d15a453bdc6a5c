// dexmon configuration (deepsea_arm.yaml): actuators, oils, hydrodynamics, encoders, bus, alarms.
// Parsed strictly by yaml-cpp: a missing, unknown, repeated or out-of-range field throws ConfigError.
//
// Example message: "deepsea_arm.yaml:23: actuators.efficiency[2]: 1.3 is above 1".
// Units are in the field names (SI inside; cSt and MPa only where the name says so). The range
// after each field below is what validate() accepts: what an arm, a tank and a bus can
// physically be, with margin (host/README.md "Configuration ranges"); integers are read the
// same way everywhere (a number beyond any integer type is "outside LO..HI" like any other).
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "dexmon/model/joints.hpp"

// The configuration the programs read when none is given: the shipped YAML, by absolute path
// (the build passes -DDEXMON_CONFIG_DEFAULT, host/build.mk), else relative to the checkout.
#ifndef DEXMON_CONFIG_DEFAULT
#define DEXMON_CONFIG_DEFAULT "host/config/deepsea_arm.yaml"
#endif

namespace dexmon {

constexpr int kMaxQuadraturePoints = 16;
constexpr int kMaxDecimation = 1000000;
constexpr int kMaxRotate = 1000; // record.rotate: the most files PATH.0 .. PATH.N-1 kept

// Every configuration, URDF or command-line input error. what() names the file, the
// field path (and the line where yaml-cpp knows it) and what is wrong.
class ConfigError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

struct LinksConfig {
    std::optional<Arr6> mass_kg; // optional override of the URDF masses (inertia scaled), (0, 1000]
    Arr6 radius_m{};             // Morison cylinder radius, (0, 1]
    Arr6 volume_m3{};            // displaced volume, buoyancy at the link's centre of mass, [0, 1]
};

struct ActuatorsConfig {
    Arr6 ratio{};                 // reduction ratio I, (0, 10000]
    Arr6 efficiency{};            // eta, (0, 1]
    Arr6 motor_peak_torque_nm{};  // tau_mot_max at the motor shaft, (0, 1000]
    Arr6 rated_speed_rad_s{};     // joint-side rated speed, (0, 100]
    Arr6 c_v_m3{};                // Couette coefficient: b = c_v * mu (N m s / rad, motor side), [0, 10]
    Arr6 torque_constant_nm_a{};  // K_t: motor torque per ampere of current (doc/MODEL.md §9), (0, 100]
    double no_load_factor = 1.15; // omega_0 = no_load_factor * I * qd_rated, [1, 10]
};

struct FrictionConfig {
    Arr6 coulomb_nm{}; // f_c, seal friction f_j = f_c,j * sign(qd_j), [0, 10000]
};

struct HydrodynamicsConfig {
    double rho_w_kg_m3 = 1025; // [0, 2000]
    double g_m_s2 = 9.81;      // [0, 20]
    double c_r = 1.1;          // drag coefficient of Eq. 3, [0, 10]
    double c_m = 1.0;          // added-mass coefficient of Eq. 3, [0, 10]
    int quadrature_points = 8; // Gauss-Legendre points per link, 1..kMaxQuadraturePoints
};

struct PayloadConfig {
    double mass_kg = 0;   // point mass at the tool frame, [0, 1000]
    double volume_m3 = 0; // its displaced volume, [0, 1]
};

constexpr int kMaxOilKnots = 16;

struct OilConfig {
    std::string name;
    double density_kg_m3 = 0;   // (0, 2000]; unused (may be 0) when every nu is 0 ("none": dry joint)
    std::vector<double> p_mpa;  // strictly increasing in [0, 1000], at most kMaxOilKnots
    std::vector<double> nu_cst; // all in (0, 1e7], or all == 0 for a dry joint
    double beta_per_k = 0;      // temperature coefficient of nu, [0, 1]
};

struct OilTemperatureConfig {
    double t_ref_c = 2.0;    // temperature at which the oil tables hold, [-40, 150]
    bool correction = false; // apply nu(p,T) = nu(p,T_ref) exp(-beta (T - T_ref))
};

struct DepthConfig {
    double mpa_per_m = 0.01; // depth_m = p_mpa / mpa_per_m, (0, 1]
};

enum class SpeedMode { limit, measured };

// Which viscosity the dexterity uses: the oil table's, or the one measured from the motor
// currents (estimate/viscous.hpp) once that estimate is confident (the table's before).
enum class ViscositySource { table, measured };

// The measured viscous torque (doc/MODEL.md §9, estimate/viscous.hpp).
struct EstimationConfig {
    ViscositySource viscosity_source = ViscositySource::table;
    double time_constant_s = 3.0;      // memory of the least squares, seconds of motion
    double min_speed_rad_s = 0.02;     // a joint's samples are used from this speed on
    double max_accel_rad_s2 = 0.5;     // ... and up to this acceleration
    int min_samples = 100;             // used samples before a joint can be identified
    int min_joints = 2;                // identified joints before the pooled estimate is confident
    double max_rel_se = 0.03;          // relative standard error at most, for the viscosity
    double max_rel_se_friction = 0.15; // ... for the seal friction (against the configured one)
};

struct EncodersConfig {
    Arr6 offset_rad{};               // model angle q_rad = sign * (encoder_rad - offset_rad), [-2 pi, 2 pi]
    std::array<int, kJoints> sign{}; // +1 or -1
};

struct BusConfig {
    double sync_period_s = 0.002;       // [1e-4, 1]
    double joint_stale_periods = 3;     // (0, 1000]
    double pressure_stale_s = 0.1;      // (0, 3600]
    double node_lost_s = 3.0;           // (0, 3600]
    double partial_after_periods = 1.5; // (0, 1000]
};

struct PublishConfig {
    std::string channel_prefix = "DEXMON_";
    int dexterity_decimation = 1; // publish every Nth sample set, 1..kMaxDecimation
    double status_period_s = 1.0; // (0, 3600]
};

// Optional section `record:` (dexmond's own log of what it publishes, host/README.md).
struct RecordConfig {
    std::string path;    // resolved: relative to the YAML's directory; "" = no section, no record
    double split_mb = 0; // > 0: a new file once the current one exceeds it (MiB); needs rotate > 0
    int rotate = 0;      // files kept, PATH.0 (newest) .. PATH.(rotate-1), as lcm-logger --rotate
};

enum class Severity { info, warning, critical };

// Plant states in which an alarm means nothing (ISA-18.2 "suppressed by design"), the names
// of alarms.<NAME>.suppressed_when: bits of AlarmConfig::suppressed_when. For an alarm with
// one instance per joint or node the state of that joint or node counts, else of any.
enum SuppressWhen : uint8_t {
    kMotorsDisabled = 1,     // "motors_disabled": the joint's MOTOR_ENABLED flag is clear
    kLaunchRecovery = 2,     // "launch_recovery": pressure within suppression.launch_recovery_mpa
    kNodePreoperational = 4, // "node_preoperational": the node's HEARTBEAT says PRE-OPERATIONAL
};

// One alarm's YAML section (alarms.<NAME>, NAME as in alarm_t.name) after ISA-18.2: raise when
// the value crosses its threshold for on_delay_s, clear when it is back by the deadband for
// off_delay_s. value[k] is the section's k-th numeric field as the alarm's row in the alarm
// table names it (host/include/dexmon/alarm/table.hpp: e.g. DEXTERITY_LOW's warning_m,
// critical_m, deadband_m); NaN where the row has no such field. Optional: latching (false),
// suppressed_when (a list of SuppressWhen names, none).
struct AlarmConfig {
    bool enabled = true;
    Severity severity = Severity::warning;
    double on_delay_s = 0;  // [0, 3600]
    double off_delay_s = 0; // [0, 3600]
    std::array<double, 3> value{{std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN(),
                                 std::numeric_limits<double>::quiet_NaN()}};
    bool latching = false;
    uint8_t suppressed_when = 0; // SuppressWhen bits
};

// Every configurable alarm's section, by name.
using AlarmsConfig = std::map<std::string, AlarmConfig>;

// The sections below are optional; absent, they have these defaults.
// journal: the alarm journal (SQLite, WAL): host/include/dexmon/journal/journal.hpp.
struct JournalConfig {
    std::string path;              // resolved like urdf (relative to the YAML); "" = no journal
    double retention_days = 90;    // older transitions, commands and events are deleted, > 0
    bool synchronous_full = false; // "full": an fsync per write (a power cut loses nothing); "normal"
};
// commands: authenticated operator commands on <prefix>ALARM_COMMAND (dexmon/command/command.hpp).
struct CommandsConfig {
    std::string keys_file;       // resolved like urdf; "" = no operator keys: every command is rejected
    double window_s = 30;        // a command's utime within +- this of dexmond's clock, > 0
    double shelve_max_s = 28800; // the longest shelve, > 0
    bool legacy_ack = false;     // apply the unauthenticated <prefix>ALARM_ACK
};
// suppression: the plant states of SuppressWhen. launch_recovery starts once the pressure has
// stayed inside the band for launch_recovery_hold_s and ends once it has stayed outside (or
// unknown) as long: a noisy reading at the band's edge does not flap the suppression.
struct SuppressionConfig {
    double launch_recovery_min_mpa = 0, launch_recovery_max_mpa = -1; // inclusive band; max < min: none
    double launch_recovery_hold_s = 5;                                // >= 0
};

struct Config {
    std::string source_path; // the YAML file it came from ("" if built in code)
    std::string urdf_path;   // resolved: relative to the YAML's directory
    std::string tool_link = "tool";
    LinksConfig links;
    ActuatorsConfig actuators;
    FrictionConfig friction;
    HydrodynamicsConfig hydrodynamics;
    PayloadConfig payload;
    std::map<std::string, OilConfig> oils;
    std::string oil = "hydraulic_22"; // selected oil (a key of oils)
    OilTemperatureConfig oil_temperature;
    DepthConfig depth;
    SpeedMode speed_mode = SpeedMode::limit;
    EstimationConfig estimation;
    EncodersConfig encoders;
    BusConfig bus;
    PublishConfig publish;
    RecordConfig record;
    AlarmsConfig alarms;
    JournalConfig journal;
    CommandsConfig commands;
    SuppressionConfig suppression;
    std::map<std::string, int> field_lines; // field path -> 1-based YAML line, for messages
};

// Parse and validate a YAML file: a regular file of at most 1 MiB (util/file_read.hpp), one
// YAML document, no key twice in a mapping. Throws ConfigError naming file, line and field.
Config load_config(const std::string& yaml_path);

// Check every range and cross-field rule of an already parsed (or edited) Config;
// throws ConfigError like load_config. load_config calls it; call it again after edits
// (e.g. a --oil override) and on SIGHUP before swapping in a new file.
void validate(const Config& cfg);

// The selected oil; throws ConfigError if cfg.oil names no oil.
const OilConfig& selected_oil(const Config& cfg);

const char* to_string(SpeedMode m);
const char* to_string(ViscositySource s);
const char* to_string(Severity s);

} // namespace dexmon
