// SYNC grouping of accepted JOINT_STATE frames into sample sets (doc/PROTOCOL.md), staleness,
// encoder offset/sign, q-double-dot by filtered differentiation, pressure and oil temperature.
#pragma once
#include <array>
#include <cstdint>

#include "dexmon/adapter/input.hpp"
#include "dexmon/config/config.hpp"
#include "dexmon_dexterity_t.h"
#include "dexmon_joint_state_t.h"
#include "dxm_frames.h"

namespace dexmon::state {

// Bits of dexterity_t.invalid_reasons (daemon/validity.hpp decides them).
enum : uint32_t {
    kInvalidJointStale = DEXMON_DEXTERITY_T_INVALID_JOINT_STALE,
    kInvalidEncoderFault = DEXMON_DEXTERITY_T_INVALID_ENCODER_FAULT,
    kInvalidPressureStale = DEXMON_DEXTERITY_T_INVALID_PRESSURE_STALE,
    kInvalidPressureFault = DEXMON_DEXTERITY_T_INVALID_PRESSURE_FAULT,
    kInvalidPartialSet = DEXMON_DEXTERITY_T_INVALID_PARTIAL_SET,
    kInvalidOutOfLimits = DEXMON_DEXTERITY_T_INVALID_OUT_OF_LIMITS,
    kInvalidNodeLost = DEXMON_DEXTERITY_T_INVALID_NODE_LOST,
    kInvalidNoData = DEXMON_DEXTERITY_T_INVALID_NO_DATA,
    kInvalidNumeric = DEXMON_DEXTERITY_T_INVALID_NUMERIC,
};
// Bits of JointSample::flags: joint_state_t.FLAG_*.
enum : uint16_t {
    kFlagEncoderFault = DEXMON_JOINT_STATE_T_FLAG_ENCODER_FAULT,
    kFlagMotorEnabled = DEXMON_JOINT_STATE_T_FLAG_MOTOR_ENABLED,
    kFlagOverTemperature = DEXMON_JOINT_STATE_T_FLAG_OVER_TEMPERATURE,
    kFlagLimitSwitch = DEXMON_JOINT_STATE_T_FLAG_LIMIT_SWITCH,
    kFlagOvercurrent = DEXMON_JOINT_STATE_T_FLAG_OVERCURRENT,
    kFlagDriverFault = DEXMON_JOINT_STATE_T_FLAG_DRIVER_FAULT,
    kFlagStale = DEXMON_JOINT_STATE_T_FLAG_STALE,
    kFlagMotorStale = DEXMON_JOINT_STATE_T_FLAG_MOTOR_STALE,
    kFlagOutOfLimits = DEXMON_JOINT_STATE_T_FLAG_OUT_OF_LIMITS,
};

struct AssemblerParams {
    int64_t sync_period_us = 2000;
    int64_t joint_stale_us = 6000; // joint_stale_periods * sync_period
    int64_t pressure_stale_us = 100000;
    int64_t partial_after_us = 3000; // partial_after_periods * sync_period
    int64_t motor_stale_us = 60000;  // 3 JOINT_MOTOR periods (10 SYNC each)
    int64_t no_sync_after_us = 6000; // no SYNC this long while JOINT_STATE arrives -> arrival grouping
    double qdd_cutoff_hz = 20.0;     // low-pass cut-off of the q-double-dot estimate
    Arr6 offset_rad{};               // q_rad = sign * (encoder_rad - offset_rad)
    std::array<int, kJoints> sign{{1, 1, 1, 1, 1, 1}};
};
AssemblerParams assembler_params(const Config& cfg);

struct JointSample {
    double q_rad = 0;         // after offset and sign
    double qd_rad_s = 0;      // node estimate, after sign
    double qdd_rad_s2 = 0;    // filtered differentiation of qd (see SampleAssembler)
    uint16_t flags = 0;       // kFlag*
    bool drive_fault = false; // its drive reports FAULT (CiA 402), as of its latest JOINT reading
    bool present = false;     // its JOINT_STATE is in this set
    bool seen = false;        // a valid JOINT_STATE was ever received
    bool stale = false;       // none for joint_stale_us
    int64_t rx_us = 0;        // rx time of the frame the values come from
    double motor_current_a = 0, motor_speed_rad_s = 0, winding_temp_c = 0; // latest JOINT_MOTOR
    bool motor_seen = false;
    int64_t motor_rx_us = 0; // rx time of that JOINT_MOTOR
};

struct SampleSet {
    int64_t t_us = 0;          // SYNC rx time (arrival grouping: the set's first frame)
    int64_t closed_us = 0;     // when it was closed: last frame's rx or the partial deadline
    int64_t trigger_rx_us = 0; // rx time of the frame that completed it (0 if closed by time)
    int32_t sync_counter = -1; // 1..240, -1 when grouped by arrival
    bool partial = false;
    uint8_t present_mask = 0; // bit j: joint j+1 in the set
    std::array<JointSample, kJoints> joints{};
    double pressure_pa = 0, oil_temp_c = 0;
    bool pressure_seen = false, pressure_stale = true, pressure_fault = false;
};

// Grouping (exact rules; tests/unit/test_sample_sets.cpp):
// SYNC mode (a SYNC seen within no_sync_after_us):
//   - an accepted SYNC opens a set at its rx time; a set still open is closed first (partial);
//   - each accepted JOINT_STATE joins the open set (a second one of the same joint replaces
//     the first); the sixth distinct joint closes it complete;
//   - at SYNC rx + partial_after_us an open set is closed partial;
//   - a JOINT_STATE with no open set (after the set closed, before the first SYNC) only
//     updates that joint's latest value (counted in orphan_frames()).
// Arrival mode, entered when a JOINT_STATE arrives more than no_sync_after_us after the last
// SYNC (or, with no SYNC ever, after the first JOINT_STATE); a silent bus changes nothing:
//   - the first JOINT_STATE opens a set at its rx time; a joint already in the set, or a
//     frame sync_period_us/2 or more after the set's first one (the next period's burst),
//     closes it (partial) and opens the next; six distinct joints close it complete; first
//     rx + partial_after_us closes it partial. sync_counter = -1.
// A closed set carries, for joints not in it, their latest values (present = false).
// Staleness at the close time: a joint is stale when closed_us - its last accepted rx >
//   joint_stale_us (or never seen); the pressure when closed_us - last PRESSURE rx >
//   pressure_stale_us (or never seen); JOINT_MOTOR fields are flagged kFlagMotorStale after
//   motor_stale_us. pressure_fault: the PRESSURE's sensor_fault or over_range. (Whether a set
//   is valid is decided from these facts in one place: daemon/validity.hpp.)
// q-double-dot: for a joint present in consecutive sets, with sample times t (the set's
//   t_us: the nodes sample at the SYNC instant) and dt = t - t_prev in (0, joint_stale_us]
//   (between SYNC sets the counter's steps times sync_period_us, its wraps counted from the
//   rx times: the nodes sample on the master's clock, and the rx times carry the bus's and
//   the host's jitter, which a loaded host turns into q-double-dot noise):
//   raw = (qd - qd_prev) / dt, then a first-order low pass y += a (raw - y) with
//   a = dt / (dt + 1 / (2 pi qdd_cutoff_hz)) (20 Hz: -3 dB at 20 Hz, group delay ~8 ms).
//   After a gap (dt outside that range) or at the first sample the filter restarts at 0.
//   A joint not present keeps its last estimate.
class SampleAssembler {
public:
    explicit SampleAssembler(const AssemblerParams& p = {}) : p_(p) {}
    void set_params(const AssemblerParams& p)
    {
        p_ = p;
        gain_dt_us_ = -1;
    }
    const AssemblerParams& params() const { return p_; }

    // Each returns true when a set was closed (then `out` holds it). Call advance(t)
    // before feeding a frame received at t so deadlines fire in time order.
    // The readings of an input adapter (adapter/input.hpp): a SYNC with its counter (-1: none),
    // a joint's position and speed, its motor's current, speed and temperature, the pressure.
    bool on_sync(int32_t counter, int64_t rx_us, SampleSet& out) noexcept;
    bool on_joint(const adapter::Reading& r, int64_t rx_us, SampleSet& out) noexcept;
    void on_motor(const adapter::Reading& r, int64_t rx_us) noexcept;
    void on_pressure(const adapter::Reading& r, int64_t rx_us) noexcept;
    // Closes the open set (partial) when its deadline <= now; true if it did.
    bool advance(int64_t now_us, SampleSet& out) noexcept;
    // The latest values as a set "closed" at now_us with no joint present (partial,
    // sync_counter -1, t_us = now_us), staleness as of now_us; not counted in sets(). What
    // the core publishes, invalid, while no sample sets form (a silent bus).
    void snapshot(int64_t now_us, SampleSet& out) const noexcept;
    // Time of the next deadline (the open set's partial close), INT64_MAX if none.
    int64_t next_deadline_us() const noexcept;

    bool sync_present() const noexcept { return mode_ == Mode::SYNC; } // grouping by SYNC
    bool sync_seen(int64_t now_us) const noexcept;                     // a SYNC within no_sync_after_us of now
    int64_t sets() const noexcept { return sets_; }
    int64_t partial_sets() const noexcept { return partial_sets_; }
    int64_t orphan_frames() const noexcept { return orphans_; }
    // Start of the staleness clock (a joint or the pressure never seen is stale only
    // joint_stale_us / pressure_stale_us after it); the first call of any method sets it.
    void start(int64_t now_us) noexcept;
    // Latest state without closing a set (e.g. for status): staleness at now_us.
    bool joint_stale(int j, int64_t now_us) const noexcept;
    bool pressure_stale(int64_t now_us) const noexcept;
    int64_t joint_stale_at_us(int j) const noexcept; // when joint j is (or will be) stale
    int64_t pressure_stale_at_us() const noexcept;

private:
    enum class Mode { UNKNOWN, SYNC, ARRIVAL };
    void open(int64_t t_us, int32_t counter) noexcept;
    void close(int64_t closed_us, int64_t trigger_rx_us, SampleSet& out) noexcept;
    void fill(int64_t t_us, int32_t counter, uint8_t mask, int64_t closed_us, int64_t trigger_rx_us,
              SampleSet& out) const noexcept;
    void store_joint(const adapter::Reading& r, int64_t rx_us) noexcept;
    int64_t sync_dt_us(int32_t prev_counter, int32_t counter, int64_t rx_dt_us) const noexcept;

    AssemblerParams p_;
    bool started_ = false;
    int64_t start_us_ = 0;
    Mode mode_ = Mode::UNKNOWN;
    bool open_ = false;
    int64_t open_t_us_ = 0;
    int32_t open_counter_ = -1;
    uint8_t open_mask_ = 0;
    int64_t last_sync_us_ = 0;
    bool any_sync_ = false;
    int64_t first_js_us_ = -1; // first JOINT_STATE in UNKNOWN mode

    std::array<JointSample, kJoints> latest_{};
    // q-double-dot filter per joint
    std::array<double, kJoints> prev_qd_{};
    std::array<int64_t, kJoints> prev_t_us_{};
    std::array<int32_t, kJoints> prev_counter_{}; // SYNC counter of that sample, -1 arrival mode
    std::array<bool, kJoints> have_prev_{};
    std::array<double, kJoints> qdd_{};
    int64_t gain_dt_us_ = -1;                    // the dt the gain a below was computed for (the
    double gain_ = 0;                            // period repeats: two divisions a frame saved)
    std::array<int64_t, kJoints> sample_t_us_{}; // sample time of the latest value

    bool pressure_seen_ = false, pressure_fault_ = false;
    double pressure_pa_ = 0, oil_temp_c_ = 0;
    int64_t pressure_rx_us_ = 0;

    int64_t sets_ = 0, partial_sets_ = 0, orphans_ = 0;
};

} // namespace dexmon::state
