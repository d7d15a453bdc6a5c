// dexmond's outgoing LCM messages, built from plain inputs into storage allocated once:
// JOINT_STATE and DEXTERITY of a sample set, STATUS of the monitor, ALARM of an alarm slot.
//
// The messages' arrays point into this object and are overwritten by the next build; a Sink
// copies what it keeps. Units follow lcm_types/dexmon/*.lcm (MPa, degC at the edge).
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "dexmon/alarm/bank.hpp"
#include "dexmon/can/frame_source.hpp"
#include "dexmon/command/command.hpp"
#include "dexmon/daemon/health.hpp"
#include "dexmon/daemon/validity.hpp"
#include "dexmon/dexterity/evaluator.hpp"
#include "dexmon/publish/message_arrays.hpp"
#include "dexmon/publish/sink.hpp"
#include "dexmon/state/bus_monitor.hpp"
#include "dexmon/state/sample_sets.hpp"

namespace dexmon::daemon {

// Operator commands and legacy acks seen since start, for STATUS.
struct CommandCounts {
    int64_t applied = 0, refused = 0;
    std::array<int64_t, command::kVerdicts> rejected{}; // by command::Verdict (MALFORMED..SEQ_AHEAD)
    int64_t dropped = 0;                                // by the LCM edge, its queue full
    int64_t legacy_applied = 0, legacy_ignored = 0;
};

// What a STATUS reports, as of utime_us.
struct StatusFacts {
    int64_t utime_us = 0, start_us = 0;
    const state::BusMonitor* bus = nullptr;
    const state::SampleAssembler* assembler = nullptr;
    const can::SourceStats* source = nullptr;
    int64_t evaluations = 0;
    const publish::LatencyWindow::Figures* latency = nullptr; // null: not measured (replay)
    double eval_time_p50_us = 0;
    int64_t lag_max_us = 0; // the source's largest lag since the previous STATUS (its current: source)
    int64_t sets_shed = 0;
    const CommandCounts* commands = nullptr;
    int8_t journal_state = 0; // journal::Health
    const char* journal_error = "";
    int64_t journal_writes = 0, journal_failures = 0;
};

// Whose viscosity a DEXTERITY's bounds and I_mean used (the evaluator's result holds the rest).
struct ViscosityFacts {
    bool measured = false;     // the measured one (viscosity_source: measured, confident)
    double ratio = 1;          // measured / table
    bool confident = false;    // the measured estimate is confident
    double i_mean_table_m = 0; // I_mean with the table's viscosity
};

class Messages {
public:
    // STATUS lists the adapter's messages and nodes.
    Messages(const std::string& source_name, const adapter::Adapter& bus);
    Messages(const Messages&) = delete;
    Messages& operator=(const Messages&) = delete;

    void set_oil(const std::string& oil);
    // The DEXTERITY_LOW and TORQUE_BOUND_EXHAUSTED settings every DEXTERITY carries, from the
    // bank's slots (their thresholds and deadband; 0 for a disabled one). Call after
    // Bank::configure.
    void set_alarm_settings(const alarm::Bank& bank) noexcept;
    const dexmon_joint_state_t& joint_state(const state::SampleSet& s, const Validity& v) noexcept;
    const dexmon_dexterity_t& dexterity(const state::SampleSet& s, const Validity& v, const EvalResult& r,
                                        const ViscosityFacts& visc, double eval_time_us) noexcept;
    const dexmon_actuator_health_t& actuator(const ActuatorHealth& h) noexcept;
    const dexmon_monitor_status_t& status(const StatusFacts& f) noexcept;
    // Text: "NAME #i: 0.2898 m below 0.3 m" (value alarms; "back from" once inactive; for a
    // change that is not the condition's, e.g. an ack, the value against the threshold) or
    // "NAME #i: active" / "cleared" (state alarms), "NAME #i: no value yet"; no "#i" for a
    // single-instance alarm; then
    // for LATCHED "; latched: an ack resets it", SHELVED "; shelved until 2025-12-06 10:00:00
    // UTC by alice", SUPPRESSED "; suppressed by design", OUT_OF_SERVICE "; out of service
    // (alice)"; for a row that needs frames (Descriptor::needs_frames) after kernel drops, then
    // "; 1234 frames dropped by the kernel from dexmond's socket in the last 10 s: the lost
    // frames may be dexmond's, not the bus's".
    const dexmon_alarm_t& alarm(const alarm::Slot& s, int64_t kernel_drops = 0) noexcept;

    const dexmon_joint_state_t& last_joint_state() const noexcept { return js_; }
    const dexmon_dexterity_t& last_dexterity() const noexcept { return dex_; }

private:
    void status_bus(const StatusFacts& f) noexcept;
    void status_operations(const StatusFacts& f) noexcept;
    // The constructor's part per message: its counts, and its arrays in this object's storage.
    void wire_joint_state_and_dexterity();
    void wire_status(const adapter::Adapter& bus);
    void wire_actuator();

    dexmon_joint_state_t js_{};
    dexmon_dexterity_t dex_{};
    dexmon_monitor_status_t st_{};
    dexmon_alarm_t al_{};
    dexmon_actuator_health_t ah_{};
    // Storage of the messages' arrays (publish/message_arrays.hpp wires them into it).
    std::array<uint64_t, 8 * kJoints> js_store_{};
    std::array<uint64_t, 5 * kJoints> dex_store_{};
    std::array<uint64_t, 10 * kJoints> ah_store_{};
    std::vector<uint64_t> st_store_; // sized by the adapter's messages

    char journal_error_[256] = {};
    char oil_[64] = {};
    char source_[256] = {};
    char text_[384] = {};
};

} // namespace dexmon::daemon
