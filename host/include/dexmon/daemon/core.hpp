// dexmond's pure core: frames in (with their rx times), sample sets, model evaluation,
// alarms and LCM messages out through a Sink. No sockets, no clock reads, no heap per frame.
#pragma once
#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "dexmon/alarm/alarm.hpp"
#include "dexmon/can/frame_source.hpp"
#include "dexmon/config/config.hpp"
#include "dexmon/dexterity/evaluator.hpp"
#include "dexmon/model/arm_model.hpp"
#include "dexmon/publish/sink.hpp"
#include "dexmon/state/bus_monitor.hpp"
#include "dexmon/state/sample_sets.hpp"

namespace dexmon::daemon {

// Time: the core's clock is the data: each frame's rx_us, and advance(now_us) from the
// source (log time in a replay, the wall clock live). Every deadline fires at its own time
// stamp, in order (sample-set deadlines, then alarm ticks, then status), before any frame
// received at or after it, so a replay run as fast as possible gives the same messages,
// alarms and staleness as in real time.
//
// While no sample set forms for 100 ms (a silent bus, no SYNC, startup), a snapshot of the
// latest values (SampleAssembler::snapshot) is evaluated and published every 100 ms, invalid
// (PARTIAL_SET, and JOINT_STALE / NO_DATA as they apply): never silence, never stale-valid.
// Per sample set: evaluate the model on (q, qd, qdd, pressure, oil temperature); publish
// JOINT_STATE every set and DEXTERITY every dexterity_decimation-th set and whenever its
// validity changes. DEXTERITY.valid is false, with invalid_reasons set, while any input is
// stale or faulted: a joint stale or never seen, encoder fault, pressure stale / faulted /
// never seen, partial set, joint outside its URDF limits, any node lost at the set's
// sample instant (its SYNC rx time, t_us).
//
// Alarms (instance: joint 1..6, node id 1..6 / 16, or as given; values in the unit given).
// The value alarms below (DEXTERITY_LOW to DEPTH_RATING) run on each set's sample instant
// (t_us), not its close time: a set completed late by a busy bus or a lagging process does
// not move when a condition began; the rest run on the alarm tick's time.
//   DEXTERITY_LOW [1] warning (< warning_m), [2] critical (< critical_m): I_mean, m, LOW,
//       deadband/delays of the YAML; updated on every sample set with valid dexterity;
//       an invalid set calls update_invalid (delays restart, state held; see alarm.hpp).
//   TORQUE_BOUND_EXHAUSTED [1..6]: tau_mod / tau_mod_dry of the joint (fraction), LOW;
//       0 when tau_mod_dry is 0; valid sets only, like DEXTERITY_LOW.
//   NEAR_SINGULAR [-1]: r = max(manipulability_min / manipulability, cond / condition_max),
//       dimensionless, HIGH above 1, deadband = deadband_fraction; valid sets only.
//   DEPTH_RATING [-1]: pressure, MPa, HIGH; on every set whose pressure is fresh, seen and
//       unfaulted (else update_invalid).
//   SENSOR_STALE [1..6, 16], NODE_LOST [1..6, 16], CAN_BUS_OFF, CAN_ERROR_PASSIVE,
//       CAN_INTERFACE_DOWN [-1]: 0/1, HIGH above 0.5, evaluated on the alarm tick (every
//       10 ms of data time on a grid from the start); CAN_BUS_OFF / CAN_ERROR_PASSIVE also at
//       the rx time of each frame that changes the bus state (a short bus-off is not missed).
//       CAN_INTERFACE_DOWN is not in the YAML: enabled, critical, no delays.
//   E2E_ERRORS [-1]: dropped frames (WRONG_CRC + REPEATED + INVALID) + inferred lost frames
//       over the last 1 s (the first second: since the start), 1/s, HIGH; on the alarm tick.
// Every state change is published on ALARM (seq + 1) and logged on stderr; every
// non-NORMAL alarm is published again (same seq, utime, value and text) with each STATUS.
// Acks (ALARM_ACK): code -1 = every code, instance -1 = every instance.
class Core {
public:
    using MonoClockNs = int64_t (*)(); // timing of evaluate() only (eval_time_us); may be null

    Core(const Config& cfg, const ArmModel& model, publish::Sink& sink, const std::string& source_name,
         publish::LatencyWindow* latency = nullptr, MonoClockNs clock = nullptr);

    void on_frame(const can::Frame& f) noexcept;
    void advance(int64_t now_us) noexcept;
    // Source counters for STATUS and CAN_INTERFACE_DOWN; call before advance().
    void set_source_stats(const can::SourceStats& s) noexcept { src_ = s; }
    // Returns how many alarms changed state.
    int ack(int32_t code, int32_t instance, int64_t now_us) noexcept;
    // SIGHUP: cfg already validated, model loaded from it. Allocates (not on the hot path).
    void reload(const Config& cfg, const ArmModel& model);
    // Publish STATUS now (e.g. the final one at shutdown).
    void publish_status(int64_t now_us) noexcept;
    int64_t next_deadline_us() const noexcept;
    int64_t now_us() const noexcept { return now_us_; } // the latest time seen (frames, advance)

    // Introspection (tests, logs).
    const dexmon_dexterity_t& last_dexterity() const noexcept { return dex_; }
    const dexmon_joint_state_t& last_joint_state() const noexcept { return js_; }
    const EvalInput& last_input() const noexcept { return in_; }
    const EvalResult& last_result() const noexcept { return res_; }
    const state::BusMonitor& bus() const noexcept { return bus_; }
    const state::SampleAssembler& assembler() const noexcept { return asm_; }
    int64_t evaluations() const noexcept { return evaluations_; }
    // Frames whose rx time was already behind the core's clock when they came in (a live
    // source's clock guard overtaken: the kernel queued them late); each is used as if it
    // came at the core's time (it may miss the set it belonged to).
    int64_t late_frames() const noexcept { return late_frames_; }
    bool alarm_known(int32_t code, int32_t instance) const noexcept { return find(code, instance) >= 0; }
    alarm::State alarm_state(int32_t code, int32_t instance) const noexcept;
    bool alarm_active(int32_t code, int32_t instance) const noexcept;
    int64_t alarm_changed_us(int32_t code, int32_t instance) const noexcept;

    static constexpr int kMaxAlarms = 32;
    static constexpr int64_t kTickUs = 10000;
    static constexpr int64_t kSnapshotUs = 100000;

private:
    struct Slot {
        int32_t code = 0, instance = -1;
        const char* name = "";
        const char* unit = "";
        alarm::Machine m;
        int64_t seq = 0;          // seq of its last event
        double change_value = 0;  // the monitored value at that change
        double threshold = 0;     // for the message
    };
    void start(int64_t t) noexcept;
    void configure(const Config& cfg);
    void process_set(const state::SampleSet& s, bool snapshot = false) noexcept;
    void alarm_tick(int64_t t) noexcept;
    void bus_alarms(int64_t t) noexcept;
    void emit_alarm(int i, int64_t t) noexcept;
    void fill_alarm(int i) noexcept;
    void update(int i, double v, int64_t t) noexcept;
    void update_invalid(int i, int64_t t) noexcept;
    int find(int32_t code, int32_t instance) const noexcept;
    int add_slot(int32_t code, int32_t instance, const char* name, const char* unit);
    void log_sync_mode(int64_t t) noexcept;

    publish::Sink& sink_;
    publish::LatencyWindow* latency_;
    MonoClockNs clock_;
    std::unique_ptr<Evaluator> eval_;
    state::BusMonitor bus_;
    state::SampleAssembler asm_;
    // the set the assembler closes into (every field written when it closes one): a member, as
    // a local it was ~500 bytes zeroed per frame (~2 % of a replay's CPU)
    state::SampleSet set_;
    can::SourceStats src_;

    bool started_ = false;
    int64_t start_us_ = 0, now_us_ = 0;
    int64_t next_tick_us_ = 0, next_status_us_ = 0, status_period_us_ = 1000000;
    int decimation_ = 1;
    int64_t sets_seen_ = 0, evaluations_ = 0, late_frames_ = 0;
    int64_t last_set_us_ = 0, last_snapshot_us_ = 0;
    bool last_pub_valid_ = false, have_pub_ = false;
    bool sync_logged_ = false, sync_state_ = false;
    int64_t mode_log_us_ = 0, mode_suppressed_ = 0;

    // alarms
    std::array<Slot, kMaxAlarms> slots_{};
    int n_slots_ = 0;
    int i_dex_warn_ = -1, i_dex_crit_ = -1, i_torque_ = -1, i_singular_ = -1, i_depth_ = -1;
    int i_stale_ = -1, i_lost_ = -1, i_bus_off_ = -1, i_passive_ = -1, i_iface_ = -1, i_e2e_ = -1;
    double manip_min_ = 0, cond_max_ = 1;
    int64_t alarm_seq_ = 0;
    std::array<int64_t, 101> e2e_ring_{}; // cumulative E2E error count at the last 101 ticks
    int64_t e2e_ticks_ = 0;

    // evaluation state and preallocated messages
    EvalInput in_;
    EvalResult res_;
    std::array<double, 128> eval_ns_{};  // eval times of the current status period (ring)
    int64_t eval_n_ = 0;
    dexmon_joint_state_t js_{};
    dexmon_dexterity_t dex_{};
    dexmon_monitor_status_t st_{};
    dexmon_alarm_t al_{};
    struct JsArrays {
        double q[kJoints], qd[kJoints], qdd[kJoints], cur[kJoints], spd[kJoints], temp[kJoints];
        int16_t flags[kJoints];
        int8_t valid[kJoints];
    } jsa_{};
    struct DexArrays {
        double tau_v[kJoints], tau_vref[kJoints], qd_lim[kJoints], tau_mod[kJoints];
    } dxa_{};
    struct StArrays {
        int16_t can_id[state::kNumIds];
        int64_t ok[state::kNumIds], ok_some_lost[state::kNumIds], lost[state::kNumIds], repeated[state::kNumIds],
            wrong_crc[state::kNumIds], invalid[state::kNumIds];
        int8_t node_id[state::kNumNodes], nmt[state::kNumNodes];
        int8_t lost_flag[state::kNumNodes];
    } sta_{};
    char oil_[64] = {};
    char source_[256] = {};
    char text_[256] = {};
    std::array<double, 128> scratch_{};
};

} // namespace dexmon::daemon
