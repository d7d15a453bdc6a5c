// What the alarm rules read: the facts of one sample set and of the bus at one alarm tick,
// filled by the daemon core from its sources. Plain data, so rules are tested on made-up values.
#pragma once
#include <array>
#include <cstdint>

#include "dexmon/model/joints.hpp"

namespace dexmon::alarm {

constexpr int kInputNodes = kJoints + 1; // the joints' nodes 1..6 and the pressure node 16, in that order

struct Inputs {
    // The sample set (rows clocked kOnSet); meaningful only while set_valid.
    bool set_valid = false;
    double i_mean_m = 0;
    std::array<double, kJoints> torque_fraction{}; // tau_mod / tau_mod_dry (0 when dry is 0)
    double manipulability_m3 = 0;
    double condition_number = 0;
    bool pressure_ok = false; // the set's pressure is seen, fresh and unfaulted
    double pressure_mpa = 0;
    // The measured viscous drag (estimate/viscous.hpp), as of the set.
    bool viscosity_confident = false;
    double viscosity_ratio = 1; // measured / table
    std::array<bool, kJoints> friction_identified{};
    std::array<double, kJoints> friction_factor{}; // measured / configured seal friction
    std::array<bool, kJoints> joint_seen{};        // a JOINT reading of the joint came
    std::array<bool, kJoints> drive_fault{};       // its drive reports FAULT (CiA 402), as of the set

    // The bus at the tick (rows clocked kOnTick / kOnBusChange).
    std::array<bool, kJoints> joint_stale{};
    bool pressure_stale = false;
    std::array<bool, kInputNodes> node_lost{};
    // No accepted frame from the node since start: its alarms are unavailable (CiA 301: a
    // heartbeat consumer starts with the node's first message).
    std::array<bool, kInputNodes> node_awaited{{true, true, true, true, true, true, true}};
    double bus_silence_s = 0; // since the last accepted frame of any node; NaN before the first
    bool bus_off = false, error_passive = false;
    bool interface_up = true;
    double e2e_errors_per_s = 0;
    bool journal_failed = false;  // the journal cannot be written (JOURNAL_FAILED)
    bool monitor_lagging = false; // dexmond behind the bus past live.lag_bound_s, shedding sets (MONITOR_LAGGING)

    // Plant states for suppression by design (config.hpp SuppressWhen), per node slot (the
    // pressure node has no motor); unknown counts as false: never suppress on missing data.
    std::array<bool, kInputNodes> motor_disabled{};
    std::array<bool, kInputNodes> node_preoperational{};
    bool launch_recovery = false;
};

} // namespace dexmon::alarm
