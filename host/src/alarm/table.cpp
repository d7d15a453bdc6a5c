// dexmond's alarm table and rules (see table.hpp); the order of the rows is the order of the
// alarm slots (their events within one update, and their repeats with each STATUS).
#include "dexmon/alarm/table.hpp"

#include <algorithm>
#include <cmath>

namespace dexmon::alarm {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double state(bool b) { return b ? 1.0 : 0.0; }

double rule_i_mean(const Inputs& in, int, const std::array<double, 2>&) { return in.set_valid ? in.i_mean_m : kNaN; }

double rule_torque_fraction(const Inputs& in, int j, const std::array<double, 2>&)
{
    return in.set_valid ? in.torque_fraction[size_t(j)] : kNaN;
}

// r = max(manipulability_min / manipulability, condition / condition_max): above 1 when
// either bound is crossed (k = {manipulability_min_m3, condition_max}).
double rule_near_singular(const Inputs& in, int, const std::array<double, 2>& k)
{
    if (!in.set_valid) return kNaN;
    double r_m = k[0] > 0 ? (in.manipulability_m3 > 0 ? k[0] / in.manipulability_m3 : kInf) : 0.0;
    return std::max(r_m, in.condition_number / k[1]);
}

double rule_viscosity_deviation(const Inputs& in, int, const std::array<double, 2>&)
{
    return in.viscosity_confident ? std::fabs(in.viscosity_ratio - 1.0) : kNaN;
}

double rule_seal_friction(const Inputs& in, int j, const std::array<double, 2>&)
{
    return in.friction_identified[size_t(j)] ? in.friction_factor[size_t(j)] : kNaN;
}

// A joint's drive in FAULT (CiA 402 statusword); unavailable until the joint's first reading.
double rule_drive_fault(const Inputs& in, int j, const std::array<double, 2>&)
{
    return in.joint_seen[size_t(j)] ? state(in.drive_fault[size_t(j)]) : kNaN;
}

double rule_pressure(const Inputs& in, int, const std::array<double, 2>&)
{
    return in.pressure_ok ? in.pressure_mpa : kNaN;
}

// Instances 1..6 are the joints' JOINT_STATE, 16 the PRESSURE input; unavailable until the
// node's first frame.
double rule_input_stale(const Inputs& in, int i, const std::array<double, 2>&)
{
    if (in.node_awaited[size_t(i)]) return kNaN;
    return state(i < kJoints ? in.joint_stale[size_t(i)] : in.pressure_stale);
}

double rule_node_lost(const Inputs& in, int i, const std::array<double, 2>&)
{
    return in.node_awaited[size_t(i)] ? kNaN : state(in.node_lost[size_t(i)]);
}

// Seconds since any node was heard; unavailable before the first frame and while the bus is
// off or the interface down (those alarms are the first out then).
double rule_bus_silent(const Inputs& in, int, const std::array<double, 2>&)
{
    return in.bus_off || !in.interface_up ? kNaN : in.bus_silence_s;
}

double rule_journal_failed(const Inputs& in, int, const std::array<double, 2>&) { return state(in.journal_failed); }
double rule_e2e(const Inputs& in, int, const std::array<double, 2>&) { return in.e2e_errors_per_s; }
double rule_bus_off(const Inputs& in, int, const std::array<double, 2>&) { return state(in.bus_off); }
double rule_error_passive(const Inputs& in, int, const std::array<double, 2>&) { return state(in.error_passive); }
double rule_monitor_lagging(const Inputs& in, int, const std::array<double, 2>&) { return state(in.monitor_lagging); }
double rule_interface_down(const Inputs& in, int, const std::array<double, 2>&) { return state(!in.interface_up); }

Setting setting_near_singular(const AlarmConfig& c, int)
{
    Setting s;
    s.threshold = 1.0;
    s.deadband = c.value[2];
    s.severity = c.severity;
    s.k = {c.value[0], c.value[1]};
    return s;
}

const AlarmConfig kInterfaceDown{true, Severity::CRITICAL, 0, 0, {}};
const AlarmConfig kJournalFailed{true, Severity::WARNING, 0, 0, {}};

// One row per alarm: code, name, unit, instances, direction, clock, severity from the YAML,
// the YAML's numeric fields (name, min, max, min excluded, below), setup, rule, fixed settings,
// the first-out row that stands for this one while its condition holds.
// clang-format off
const Descriptor kRows[] = {
    {DEXMON_ALARM_T_CODE_DEXTERITY_LOW, "DEXTERITY_LOW", "m", kTwoLevels, Direction::LOW, kOnSet, false,
     {{{"warning_m", 0, kInf, false, nullptr, "I_mean below: WARNING"},
       {"critical_m", 0, kInf, false, "warning_m", "I_mean below: CRITICAL"},
       {"deadband_m", 0, kInf, false, nullptr, "back above a level by"}}},
     setting_levels, rule_i_mean},
    {DEXMON_ALARM_T_CODE_TORQUE_BOUND_EXHAUSTED, "TORQUE_BOUND_EXHAUSTED", "1", kEachJoint, Direction::LOW, kOnSet, true,
     {{{"threshold_fraction", 0, 1, false, nullptr, "a joint's tau_mod / tau_mod_dry below"},
       {"deadband_fraction", 0, kInf, false, nullptr, "back above by"}}},
     setting_threshold, rule_torque_fraction},
     {DEXMON_ALARM_T_CODE_BUS_SILENT, "BUS_SILENT", "s", kSingle, Direction::HIGH, kOnTick, true,
      {{{"timeout_s", 0, kInf, true, nullptr, "no frame from any node this long"}}},
      setting_timeout, rule_bus_silent, nullptr, nullptr, false, true},
     {DEXMON_ALARM_T_CODE_SENSOR_STALE, "SENSOR_STALE", "1", kEachNode, Direction::HIGH, kOnTick, true,
      {},
      setting_state, rule_input_stale, nullptr, "BUS_SILENT", false, true},
     {DEXMON_ALARM_T_CODE_NODE_LOST, "NODE_LOST", "1", kEachNode, Direction::HIGH, kOnTick, true,
      {},
      setting_state, rule_node_lost, nullptr, "BUS_SILENT", false, true},
     {DEXMON_ALARM_T_CODE_E2E_ERRORS, "E2E_ERRORS", "1/s", kSingle, Direction::HIGH, kOnTick, true,
     {{{"threshold_per_s", 0, kInf, false, nullptr, "frames dropped or lost per second above"},
      {"deadband_per_s", 0, kInf, false, nullptr, "back below by"}}},
     setting_threshold, rule_e2e, nullptr, nullptr, false, true},
    {DEXMON_ALARM_T_CODE_CAN_BUS_OFF, "CAN_BUS_OFF", "1", kSingle, Direction::HIGH, kOnTick | kOnBusChange, true,
     {},
     setting_state, rule_bus_off},
    {DEXMON_ALARM_T_CODE_CAN_ERROR_PASSIVE, "CAN_ERROR_PASSIVE", "1", kSingle, Direction::HIGH, kOnTick | kOnBusChange, true,
     {},
     setting_state, rule_error_passive},
    {DEXMON_ALARM_T_CODE_DEPTH_RATING, "DEPTH_RATING", "MPa", kSingle, Direction::HIGH, kOnSet, true,
     {{{"threshold_mpa", 0, kInf, true, nullptr, "pressure above"},
      {"deadband_mpa", 0, kInf, false, nullptr, "back below by"}}},
     setting_threshold, rule_pressure},
    {DEXMON_ALARM_T_CODE_NEAR_SINGULAR, "NEAR_SINGULAR", "1", kSingle, Direction::HIGH, kOnSet, true,
     {{{"manipulability_min_m3", 0, kInf, false, nullptr, "manipulability below (0: not judged)"},
      {"condition_max", 1, kInf, false, nullptr, "or the condition number of J_v above"},
      {"deadband_fraction", 0, kInf, false, nullptr, "back by this fraction of both"}}},
     setting_near_singular, rule_near_singular},
    {DEXMON_ALARM_T_CODE_CAN_INTERFACE_DOWN, "CAN_INTERFACE_DOWN", "1", kSingle, Direction::HIGH, kOnTick, false,
     {},
     setting_state, rule_interface_down, &kInterfaceDown},
     {DEXMON_ALARM_T_CODE_OIL_VISCOSITY_DEVIATION, "OIL_VISCOSITY_DEVIATION", "1", kSingle, Direction::HIGH, kOnSet, true,
      {{{"band_fraction", 0, kInf, false, nullptr, "|measured / table - 1| above, while the estimate is confident"},
       {"deadband_fraction", 0, kInf, false, nullptr, "back below by"}}},
      setting_threshold, rule_viscosity_deviation},
     {DEXMON_ALARM_T_CODE_SEAL_FRICTION_HIGH, "SEAL_FRICTION_HIGH", "1", kEachJoint, Direction::HIGH, kOnSet, true,
      {{{"threshold_factor", 1, kInf, false, nullptr, "a joint's measured / configured seal friction above"},
       {"deadband_factor", 0, kInf, false, nullptr, "back below by"}}},
      setting_threshold, rule_seal_friction},
     {DEXMON_ALARM_T_CODE_JOURNAL_FAILED, "JOURNAL_FAILED", "1", kSingle, Direction::HIGH, kOnTick, false,
      {},
      setting_state, rule_journal_failed, &kJournalFailed},
     {DEXMON_ALARM_T_CODE_DRIVE_FAULT, "DRIVE_FAULT", "1", kEachJoint, Direction::HIGH, kOnSet, true,
      {},
      setting_state, rule_drive_fault, nullptr, nullptr, true},
     {DEXMON_ALARM_T_CODE_MONITOR_LAGGING, "MONITOR_LAGGING", "1", kSingle, Direction::HIGH, kOnTick, true,
      {},
      setting_state, rule_monitor_lagging},
};
// clang-format on

const Table kTable{kRows, int(sizeof kRows / sizeof kRows[0])};

} // namespace

Setting setting_threshold(const AlarmConfig& c, int)
{
    Setting s;
    s.threshold = c.value[0];
    s.deadband = c.value[1];
    s.severity = c.severity;
    return s;
}

Setting setting_timeout(const AlarmConfig& c, int)
{
    Setting s;
    s.threshold = c.value[0];
    s.severity = c.severity;
    return s;
}

Setting setting_levels(const AlarmConfig& c, int index)
{
    Setting s;
    s.threshold = c.value[size_t(index)];
    s.deadband = c.value[2];
    s.severity = index == 0 ? Severity::WARNING : Severity::CRITICAL;
    return s;
}

Setting setting_state(const AlarmConfig& c, int)
{
    Setting s;
    s.severity = c.severity;
    return s;
}

const Table& table() { return kTable; }

} // namespace dexmon::alarm
