// dexmon configuration (the YAML, dexmon.yaml(5)): the model's settings (model/model_config.hpp),
// the bus, the publishing, the record, the alarms (alarm/settings.hpp), the journal and commands.
//
// Loaded strictly after the schema (config/sections.cpp: one row per key with its type, range,
// unit, default and doc; `dexmon config --describe` prints it): a missing, unknown, repeated
// or out-of-range field throws ConfigError naming the file, the line and the field, e.g.
// "deepsea_arm.yaml:23: actuators.efficiency[2] (joint 3): 1.3 is above 1".
#pragma once

#include <cstdint>
#include <map>
#include <string>

#include "dexmon/alarm/settings.hpp"
#include "dexmon/config/schema.hpp"
#include "dexmon/model/model_config.hpp"

namespace dexmon {

constexpr int kMaxDecimation = 1000000;
constexpr int kMaxRotate = 1000; // record.rotate: the most files PATH.0 .. PATH.N-1 kept

// Which viscosity the dexterity uses: the oil table's, or the one measured from the motor
// currents (estimate/viscous.hpp) once that estimate is confident (the table's before).
enum class ViscositySource : int { table, measured };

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
    Arr6 offset_rad{};               // model angle q_rad = sign * (encoder_rad - offset_rad)
    std::array<int, kJoints> sign{}; // +1 or -1
};

// What the arm's bus speaks (bus.protocol): this project's own frames, CANopen CiA 402 drives
// and a CiA 404 sensor (adapter/canopen_adapter.hpp), or a vendor protocol given by a DBC.
enum class BusProtocol : int { dexmon, canopen, dbc };

// bus.canopen.joints.NAME and bus.canopen.pressure: one CANopen node, its DCF (or EDS) with
// the PDO mapping and the scaling objects a listener cannot read by SDO.
struct CanopenNodeConfig {
    std::string file;               // resolved like urdf
    int joint = 0;                  // joints only: 1..6
    int node_id = 0;                // 0: the DCF's [DeviceComissioning] NodeID
    double heartbeat_timeout_s = 0; // lost this long after its last heartbeat; 0: bus.node_lost_s
};
struct CanopenConfig {
    std::map<std::string, CanopenNodeConfig> joints; // by name (ros2_canopen bus.yml's nodes)
    CanopenNodeConfig pressure;
};

// The bus's timing as the receiver judges it (doc/PROTOCOL.md "Timing and timeouts").
struct BusConfig {
    BusProtocol protocol = BusProtocol::dexmon;
    double sync_period_s = 0.002;
    double joint_stale_periods = 3;
    double pressure_stale_s = 0.1;
    double node_lost_s = 3.0;
    double partial_after_periods = 1.5;
    CanopenConfig canopen;       // protocol canopen
    std::string dbc_path;        // protocol dbc: the vendor's DBC (resolved like urdf)
    std::string signal_map_path; // protocol dbc: which DBC signal is which input (adapter/dbc_map.hpp)
};

struct PublishConfig {
    std::string channel_prefix = "DEXMON_";
    int dexterity_decimation = 1; // publish every Nth sample set
    double status_period_s = 1.0;
};

// Optional section `live:`: dexmond on a live bus (host/README.md "Live options"). The
// settings other than lag_bound_s apply at start (a SIGHUP keeps the running ones).
struct LiveConfig {
    double lag_bound_s = 0.5;  // behind the bus by more than this: sets are shed, MONITOR_LAGGING
    double rcvbuf_mb = 8;      // the CAN socket's receive buffer, MiB (SO_RCVBUFFORCE, else SO_RCVBUF)
    int realtime_priority = 0; // SCHED_FIFO priority of the main thread, 1..99; 0: the default scheduler
    bool mlockall = false;     // lock every page of dexmond in memory (mlockall MCL_CURRENT | MCL_FUTURE)
};

// Optional section `record:` (dexmond's own log of what it publishes, host/README.md).
struct RecordConfig {
    std::string path;    // resolved: relative to the YAML's directory; "" = no section, no record
    double split_mb = 0; // > 0: a new file once the current one exceeds it (MiB); needs rotate > 0
    int rotate = 0;      // files kept, PATH.0 (newest) .. PATH.(rotate-1), as lcm-logger --rotate
};

// journal: the alarm journal (SQLite, WAL): host/include/dexmon/journal/journal.hpp.
// normal: a crash of dexmond loses nothing; full: an fsync per write, a power cut neither.
enum class Synchronous : int { normal, full };
struct JournalConfig {
    std::string path;           // resolved like urdf (relative to the YAML); "" = no journal
    double retention_days = 90; // older transitions, commands and events are deleted
    Synchronous synchronous = Synchronous::normal;
};
// commands: authenticated operator commands on <prefix>ALARM_COMMAND (dexmon/command/command.hpp).
struct CommandsConfig {
    std::string keys_file;                 // resolved like urdf; "" = no operator keys: every command is rejected
    double window_s = 30;                  // a command's utime within +- this of dexmond's clock
    double shelve_max_s = 28800;           // the longest shelve of an operator
    double engineer_shelve_max_s = 604800; // the longest shelve of an engineer
    bool legacy_ack = false;               // apply the unauthenticated <prefix>ALARM_ACK
    std::string arm_id;                    // in every signed command; absent ("") = this machine's id (/etc/machine-id)
};

struct Config : ModelConfig {
    std::string source_path;      // the YAML file it came from ("" if built in code)
    std::string calibration_path; // calibration: a `dexmon calibrate` file (resolved), "" for none
    EstimationConfig estimation;
    EncodersConfig encoders;
    BusConfig bus;
    PublishConfig publish;
    RecordConfig record;
    LiveConfig live;
    alarm::AlarmsConfig alarms;
    JournalConfig journal;
    CommandsConfig commands;
    alarm::SuppressionConfig suppression;
    std::map<std::string, int> field_lines; // field path -> 1-based YAML line, for messages
};

// Parse and validate a YAML file: a regular file of at most 1 MiB (util/file_read.hpp), one
// YAML document, no key twice in a mapping. Throws ConfigError naming file, line and field.
Config load_config(const std::string& yaml_path);

// Check every range and cross-field rule of an already parsed (or edited) Config;
// throws ConfigError like load_config. load_config calls it; call it again after edits
// (e.g. a --oil override) and on SIGHUP before swapping in a new file.
void validate(const Config& cfg);

// The YAML's schema (its root's struct is a Config), and --describe of it.
const config::Section& schema();
std::string describe(config::Format f);

const char* to_string(ViscositySource s);

} // namespace dexmon
