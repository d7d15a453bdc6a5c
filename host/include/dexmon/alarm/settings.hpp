// The alarms' settings as the YAML gives them (alarms.<NAME>, suppression), and their part of
// the configuration schema, made from the alarm table's rows (alarm/table.hpp).
//
// alarms.<NAME> has enabled, severity (where the row reads it), on_delay_s, off_delay_s, the
// row's numeric fields with their ranges, and optionally latching and suppressed_when.
#pragma once
#include <array>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "dexmon/alarm/alarm.hpp"
#include "dexmon/config/schema.hpp"

namespace dexmon::alarm {

// Plant states in which an alarm means nothing (ISA-18.2 "suppressed by design"), the names
// of alarms.<NAME>.suppressed_when: bits of AlarmConfig::suppressed_when. For an alarm with
// one instance per joint or node the state of that joint or node counts, else of any.
enum SuppressWhen : uint8_t {
    kMotorsDisabled = 1,     // "motors_disabled": the joint's MOTOR_ENABLED flag is clear
    kLaunchRecovery = 2,     // "launch_recovery": pressure within suppression.launch_recovery_mpa
    kNodePreoperational = 4, // "node_preoperational": the node's HEARTBEAT says PRE-OPERATIONAL
};

// One alarm's section (alarms.<NAME>, NAME as in alarm_t.name) after ISA-18.2: raise when the
// value crosses its threshold for on_delay_s, clear when it is back by the deadband for
// off_delay_s. value[k] is the section's k-th numeric field as the alarm's row in the alarm
// table names it (DEXTERITY_LOW's warning_m, critical_m, deadband_m); NaN where the row has
// no such field.
struct AlarmConfig {
    bool enabled = true;
    Severity severity = Severity::WARNING; // the YAML's info (ADVISORY), warning, critical
    double on_delay_s = 0;
    double off_delay_s = 0;
    std::array<double, 3> value{{std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN(),
                                 std::numeric_limits<double>::quiet_NaN()}};
    bool latching = false;
    uint8_t suppressed_when = 0; // SuppressWhen bits
};

// Every configurable alarm's section, by name.
using AlarmsConfig = std::map<std::string, AlarmConfig>;

// suppression: the plant states of SuppressWhen. launch_recovery starts once the pressure has
// stayed inside the band for launch_recovery_hold_s and ends once it has stayed outside (or
// unknown) as long: a noisy reading at the band's edge does not flap the suppression.
struct SuppressionConfig {
    std::array<double, 2> launch_recovery_mpa{{0, -1}}; // inclusive band [min, max]; max < min: none
    double launch_recovery_hold_s = 5;
};

// The sections alarms.<NAME> of every row of the table that is not fixed, in table order
// (their parent struct is an AlarmsConfig).
std::vector<config::Section> alarm_sections();
// The section suppression (its struct a SuppressionConfig).
config::Section suppression_section();

} // namespace dexmon::alarm
