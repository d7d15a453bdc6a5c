// dexmond's pure core: frames in (with their rx times), sample sets, model evaluation, alarms
// and LCM messages out through a Sink. No sockets, no clock reads, no heap per frame.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "dexmon/adapter/make_adapter.hpp"
#include "dexmon/alarm/bank.hpp"
#include "dexmon/can/frame_source.hpp"
#include "dexmon/command/command.hpp"
#include "dexmon/config/config.hpp"
#include "dexmon/daemon/health.hpp"
#include "dexmon/journal/journal.hpp"
#include "dexmon/daemon/messages.hpp"
#include "dexmon/daemon/ports.hpp"
#include "dexmon/daemon/timeline.hpp"
#include "dexmon/daemon/verdicts.hpp"
#include "dexmon/daemon/windows.hpp"
#include "dexmon/publish/sink.hpp"
#include "dexmon/state/bus_monitor.hpp"
#include "dexmon/state/sample_sets.hpp"
#include "dexmon/util/log_throttle.hpp"

namespace dexmon::daemon {

// Time: the core's clock is the data: each frame's rx_us, and advance(now_us) from the
// source (log time in a replay, the wall clock live). Every deadline (timeline.hpp) fires at
// its own time stamp, in order, before any frame received at or after it, so a replay run as
// fast as possible gives the same messages, alarms and staleness as in real time.
//
// Per sample set: evaluate the model on (q, qd, qdd, pressure, oil temperature) with the
// table's viscosity, and again with the measured one (health.hpp) where the YAML says
// viscosity_source: measured and that estimate is confident; decide its validity
// (validity.hpp); feed the set's JOINT_MOTOR pairing to the estimator and publish ACTUATOR when
// it moved; publish JOINT_STATE every set and DEXTERITY every
// dexterity_decimation-th set and whenever its validity changes; run the alarm rows clocked
// kOnSet at the set's sample instant (t_us). While no sample set forms for 100 ms (a silent
// bus, no SYNC, startup), a snapshot of the latest values (SampleAssembler::snapshot) is
// evaluated and published every 100 ms, invalid: never silence, never stale-valid.
// Per alarm tick: the rows clocked kOnTick (staleness, nodes, bus, interface, E2E errors over
// the last second); the bus-state rows also at the rx time of a frame that changes the bus
// state (a short bus-off is not missed). Which alarms there are: the alarm table.
// Every alarm change is written to the journal (if one is attached) and then published on
// ALARM and written to the LogPort; every non-NORMAL alarm is published again (same seq,
// utime, value and text) after each STATUS.
// Operator commands (ALARM_COMMAND, command.hpp): verified (keys, MAC, arm, window, seq),
// checked against the signer's role, journaled with their verdict and, only once the journal
// has them, applied to the alarm bank at their time on the core's time line (a command the
// journal cannot record is refused). Every command whose MAC verified is answered on
// ALARM_RESULT, signed with its operator's key (verdicts.hpp); rejections are counted in
// STATUS, journaled, logged and answered at most 10 a second (a flood of forgeries fills
// neither the disk nor the log nor the bus), the rest summarised when their second is over.
// Acks (ALARM_ACK, unauthenticated): applied only with
// commands.legacy_ack, else ignored, counted and journaled; code -1 = every code, instance
// -1 = every instance. Nodes are awaited until their first frame (their alarms unavailable,
// STATUS node_awaited); a silent bus is one BUS_SILENT alarm (the per-node ones wait).
class Core final : private alarm::Listener {
public:
    using MonoClockNs = int64_t (*)(); // timing of evaluate() only (eval_time_us); may be null
    static constexpr int64_t kSnapshotUs = 100000;
    static constexpr int64_t kShedKeepUs = 100000;

    Core(const Config& cfg, ModelPort& model, publish::Sink& sink, LogPort& log, const std::string& source_name,
         publish::LatencyWindow* latency = nullptr, MonoClockNs clock = nullptr,
         const alarm::Table& alarms = alarm::table());

    void on_frame(const can::Frame& f) noexcept;
    void advance(int64_t now_us) noexcept;
    // Source counters for STATUS and CAN_INTERFACE_DOWN, and the source's lag; call once a
    // turn, before the turn's frames and advance(). From a turn whose lag is above
    // live.lag_bound_s until a turn that finds the socket drained (lag 0), dexmond lags: of its
    // sample sets one per kShedKeepUs of data time is evaluated and published, the others are
    // shed whole (counted in STATUS sets_shed, no JOINT_STATE, DEXTERITY or per-set alarm
    // update of their own), and MONITOR_LAGGING is active.
    void set_source_stats(const can::SourceStats& s) noexcept;
    // Returns how many alarms changed state (no check of commands.legacy_ack: tests, tools).
    int ack(int32_t code, int32_t instance, int64_t now_us) noexcept;
    // An unauthenticated ALARM_ACK received at recv_us (wall clock), applied at now_us when
    // commands.legacy_ack is true; returns how many alarms changed, -1 when ignored.
    int legacy_ack(int32_t code, int32_t instance, const char* operator_name, int64_t recv_us, int64_t now_us) noexcept;
    // An encoded alarm_command_t received on `channel` at recv_us (wall clock: the time window),
    // applied at apply_us on the core's time line; its verdict (OK: it was applied or refused).
    command::Verdict command(const uint8_t* data, size_t n, const char* channel, int64_t recv_us,
                             int64_t apply_us) noexcept;
    // The operators' keys (SIGHUP: the new file's); the accepted seqs are kept.
    void set_keys(const command::KeySet& keys) noexcept { verifier_.set_keys(keys); }
    // ALARM_COMMANDs the LCM edge received and dropped (its queue was full), for STATUS.
    void set_commands_dropped(int64_t n) noexcept { commands_.dropped = n; }
    command::Verifier& verifier() noexcept { return verifier_; }
    // The journal (null: none): alarm changes, commands, events; its health feeds
    // JOURNAL_FAILED and STATUS.
    void attach_journal(journal::Port* j) noexcept { journal_ = j; }
    void journal_event(int64_t t_us, const char* kind, const char* text) noexcept;
    // An event journaled at the core's start (its first frame or advance: the data's time).
    void journal_at_start(const std::string& kind, const std::string& text);
    // Puts the journaled alarm states back (at start, before any frame) and publishes every
    // restored non-NORMAL one as it was (same seq and utime); returns how many were restored.
    int restore(const std::vector<journal::AlarmState>& states) noexcept;
    // SIGHUP: cfg already validated (the caller swaps the model behind the ModelPort).
    void reload(const Config& cfg);
    // Every JOINT_MOTOR sample the estimator uses also goes to `sink` (may be null).
    void observe_motor_samples(MotorSampleSink* sink) noexcept { health_.observe(sink); }
    // Publish STATUS now (e.g. the final one at shutdown).
    void publish_status(int64_t now_us) noexcept;
    int64_t next_deadline_us() const noexcept;
    int64_t now_us() const noexcept { return now_us_; } // the latest time seen (frames, advance)

    // Introspection (tests, logs).
    const dexmon_dexterity_t& last_dexterity() const noexcept { return msg_.last_dexterity(); }
    const dexmon_joint_state_t& last_joint_state() const noexcept { return msg_.last_joint_state(); }
    const EvalInput& last_input() const noexcept { return in_; }
    const EvalResult& last_result() const noexcept { return res_; }
    const state::BusMonitor& bus() const noexcept { return bus_; }
    const state::SampleAssembler& assembler() const noexcept { return asm_; }
    const alarm::Bank& alarms() const noexcept { return alarms_; }
    int64_t evaluations() const noexcept { return evaluations_; }
    // Frames whose rx time was already behind the core's clock when they came in (a live
    // source's clock guard overtaken: the kernel queued them late); each is used as if it
    // came at the core's time (it may miss the set it belonged to).
    int64_t late_frames() const noexcept { return late_frames_; }
    bool lagging() const noexcept { return lagging_; }
    int64_t sets_shed() const noexcept { return sets_shed_; }
    bool alarm_known(int32_t code, int32_t instance) const noexcept { return alarms_.find(code, instance) >= 0; }
    alarm::State alarm_state(int32_t code, int32_t instance) const noexcept;
    bool alarm_active(int32_t code, int32_t instance) const noexcept;
    int64_t alarm_changed_us(int32_t code, int32_t instance) const noexcept;

private:
    void start(int64_t t) noexcept;
    void configure(const Config& cfg);
    void process_set(const state::SampleSet& s, bool snapshot) noexcept;
    double evaluate(const state::SampleSet& s) noexcept; // returns the evaluation time, us
    void health(const state::SampleSet& s, const Validity& v) noexcept;
    bool dexterity_due(bool snapshot, bool valid) noexcept;
    bool shed(const state::SampleSet& s) noexcept;
    void set_inputs(const state::SampleSet& s, const Validity& v) noexcept;
    void alarm_tick(int64_t t) noexcept;
    void bus_inputs() noexcept;
    void alarm_changed(const alarm::Slot& s, int64_t t_us) noexcept override;
    void log_sync_mode(int64_t t, bool changed = true) noexcept;
    void node_inputs(int64_t t) noexcept;
    void emcy(const adapter::Reading& r, int64_t t) noexcept;
    void apply_command(const command::Command& c, int64_t recv_us, int64_t apply_us, const command::Key& key) noexcept;
    const char* refusal(const command::Command& c) const noexcept;
    void reject(command::Verdict v, const command::Command& c, size_t n, int64_t recv_us) noexcept;
    void send_result(int8_t outcome, const char* text, const command::Key& key, int64_t t_us) noexcept;
    bool journal_budget() noexcept;            // one more rejection may be journaled and logged
    void flush_rejections(int64_t t) noexcept; // the summary of those that were not

    ModelPort& model_;
    publish::Sink& sink_;
    LogPort& log_;
    publish::LatencyWindow* latency_;
    MonoClockNs clock_;
    std::unique_ptr<adapter::Adapter> adapter_; // the bus's protocol (bus.protocol)
    state::BusMonitor bus_;
    state::SampleAssembler asm_;
    state::SampleSet set_; // the set the assembler closes into (a member: ~500 bytes)
    can::SourceStats src_;
    Timeline timeline_;
    alarm::Bank alarms_;
    alarm::Inputs inputs_;
    E2ERate e2e_;
    EvalTimes eval_times_;
    DropWindow drops_;
    std::vector<int64_t> slot_drops_; // per alarm slot: the kernel's recent drops at its last change
    Messages msg_;
    ActuatorHealth health_;
    ViscosityFacts visc_;
    EvalInput in_;
    EvalResult res_;
    journal::Port* journal_ = nullptr;
    command::Verifier verifier_;
    CommandCounts commands_;
    Verdicts verdicts_;
    char result_channel_[320] = "";
    bool legacy_ack_ = false;
    int64_t shelve_max_us_ = 0, engineer_shelve_max_us_ = 0;
    alarm::SuppressionConfig suppression_;
    Debounce launch_recovery_;
    util::LogThrottle rejections_{10, 1000000}; // journaled and logged rejections: 10 a second
    bool first_frame_journaled_ = false;
    std::vector<std::pair<std::string, std::string>> start_events_;

    bool started_ = false;
    int64_t start_us_ = 0, now_us_ = 0, status_period_us_ = 1000000;
    int decimation_ = 1;
    int64_t sets_seen_ = 0, evaluations_ = 0, late_frames_ = 0;
    int64_t last_set_us_ = 0, last_snapshot_us_ = 0;
    int64_t lag_bound_us_ = 500000, lag_max_us_ = 0, sets_shed_ = 0, last_kept_us_ = 0;
    bool lagging_ = false;
    bool last_pub_valid_ = false, have_pub_ = false;
    bool sync_logged_ = false, sync_state_ = false;
    util::LogThrottle mode_log_{1, 1000000}; // grouping-mode lines: one a second of data time
};

} // namespace dexmon::daemon
