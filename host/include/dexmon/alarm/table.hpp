// The alarm table: one descriptor row per alarm (code, name, unit, instances, direction,
// clock, YAML fields with their ranges, settings and the rule that computes its value).
//
// A new alarm is one row here and its rule in table.cpp: the YAML's schema (settings.hpp), the
// alarm bank (bank.hpp) and the ALARM messages take everything from the row. Example row:
//   {DEXMON_ALARM_T_CODE_DEPTH_RATING, "DEPTH_RATING", "MPa", kSingle, Direction::HIGH, kOnSet,
//    true, {{{"threshold_mpa", 0, kInf, true, nullptr, "pressure above"},
//            {"deadband_mpa", 0, kInf, false, nullptr, "back below by"}}}, setting_threshold, rule_pressure}
// -> alarms.DEPTH_RATING in the YAML has enabled, severity, on_delay_s, off_delay_s,
//    threshold_mpa (> 0) and deadband_mpa (>= 0); on every sample set the bank feeds the
//    set's pressure (MPa, or "unavailable" while it is stale) to one ISA-18.2 machine.
#pragma once
#include <array>
#include <cstdint>
#include <limits>
#include <string>

#include "dexmon/alarm/alarm.hpp"
#include "dexmon/alarm/inputs.hpp"
#include "dexmon/alarm/settings.hpp"
#include "dexmon_alarm_t.h"

namespace dexmon::alarm {

constexpr double kInf = std::numeric_limits<double>::infinity();

// When a row's rule runs (a bit set): on each sample set at its sample instant (the SYNC rx
// time: a set completed late does not move when a condition began), on the alarm tick (every
// 10 ms of data time), and at the rx time of a frame that changes the bus state.
enum Clock : uint8_t { kOnSet = 1, kOnTick = 2, kOnBusChange = 4 };
constexpr int kClocks = 3;

// The instances of a row (alarm_t.instance), in order; a rule gets the index into `id`.
// per_node: instance index i is node slot i (Inputs' per-node arrays: joints 1..6, then 16).
struct Instances {
    int n;
    std::array<int32_t, 8> id;
    bool per_node = false;
};
inline constexpr Instances kSingle{1, {{-1}}};
inline constexpr Instances kEachJoint{6, {{1, 2, 3, 4, 5, 6}}, true};
inline constexpr Instances kEachNode{7, {{1, 2, 3, 4, 5, 6, 16}}, true}; // joints 1..6, pressure node 16
static_assert(kEachJoint.n == kJoints && kEachNode.n == kInputNodes, "one instance per joint, per node");
inline constexpr Instances kTwoLevels{2, {{1, 2}}}; // 1 warning, 2 critical

// Codes of alarm_t.lcm still to come (one constant there each).

// A numeric field of the row's YAML section, its unit in its name: the value must lie in
// [min, max] (min excluded when min_open) and, when `below` names another field of the
// section, be below that one; doc is its line in dexmon.yaml(5).
struct Key {
    const char* name = nullptr;
    double min = 0, max = kInf;
    bool min_open = false;
    const char* below = nullptr;
    const char* doc = "";
};

// What one instance runs with, from its section: the threshold and deadband of its machine,
// its severity and up to two constants its rule reads.
struct Setting {
    double threshold = 0.5, deadband = 0;
    Severity severity = Severity::WARNING;
    std::array<double, 2> k{};
};
using Setup = Setting (*)(const AlarmConfig& c, int index);
// The monitored value of instance `index` (in the row's unit), NaN while it is unavailable
// (the machine then neither raises nor clears: Machine::update_invalid).
using Rule = double (*)(const Inputs& in, int index, const std::array<double, 2>& k);

struct Descriptor {
    int32_t code;            // alarm_t.CODE_*
    const char* name;        // alarm_t.name, and the section alarms.<name> of the YAML
    const char* unit;        // of value and threshold ("1": dimensionless)
    Instances instances;     // one machine each
    Direction direction;     // LOW: alarm below the threshold; HIGH: above it
    uint8_t clock;           // Clock bits
    bool yaml_severity;      // severity from the section (else from setup)
    std::array<Key, 3> keys; // the section's numeric fields (AlarmConfig::value); none: a state alarm
    Setup setup;
    Rule rule;
    const AlarmConfig* fixed = nullptr; // not in the YAML: always these settings
    // First-out: while the (single-instance) row of this name has its condition (its value past
    // its threshold, before any delay), this row's value is unavailable: one alarm stands for
    // one cause. That row comes earlier in the table (it is judged first on a shared clock).
    const char* first_out = nullptr;
    bool yaml_optional = false; // its section may be left out of the YAML (the alarm is then off)
    // Judged from frames that must arrive: frames the kernel dropped from dexmond's socket
    // may be the cause, and the ALARM text says how many it dropped in the last 10 s.
    bool needs_frames = false;
    bool value_alarm() const { return keys[0].name != nullptr; } // text "v unit below t unit", else "active"
};

// Stock setups: threshold keys[0], deadband keys[1]; a timeout (threshold keys[0], no
// deadband); two levels (index 0 keys[0] warning, index 1 keys[1] critical, deadband keys[2]);
// a state (0/1 above 0.5).
Setting setting_threshold(const AlarmConfig& c, int index);
Setting setting_timeout(const AlarmConfig& c, int index);
Setting setting_levels(const AlarmConfig& c, int index);
Setting setting_state(const AlarmConfig& c, int index);

struct Table {
    const Descriptor* rows;
    int n;
    const Descriptor* begin() const { return rows; }
    const Descriptor* end() const { return rows + n; }
};

// dexmond's alarms (table.cpp).
const Table& table();

} // namespace dexmon::alarm
