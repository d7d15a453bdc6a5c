// Alarm state machine after ISA-18.2 / IEC 62682: threshold with deadband, on-delay,
// off-delay, severity, states NORMAL / UNACKED / ACKED / RTN_UNACKED. Pure: time passed in.
#pragma once
#include <cstdint>

namespace dexmon::alarm {

enum class State : int8_t { NORMAL = 0, UNACKED = 1, ACKED = 2, RTN_UNACKED = 3 }; // = alarm_t.STATE_*
enum class Severity : int8_t { NONE = 0, ADVISORY = 1, WARNING = 2, CRITICAL = 3 }; // = alarm_t.SEVERITY_*
enum class Direction : int8_t { LOW, HIGH }; // LOW: alarm below the threshold; HIGH: above it

struct Params {
    bool enabled = true;
    Direction direction = Direction::HIGH;
    double threshold = 0.5;   // in the alarm's unit
    double deadband = 0.0;    // >= 0, same unit
    int64_t on_delay_us = 0;  // condition must hold this long before the alarm goes active
    int64_t off_delay_us = 0; // return condition must hold this long before it clears
    Severity severity = Severity::WARNING;
};

// Semantics (exact; tests/unit/test_alarm.cpp walks every row):
// Condition, for direction LOW (HIGH mirrors it with > and threshold - deadband):
//   "set"   : value <  threshold
//   "clear" : value >  threshold + deadband     (between the two: neither, the deadband)
// Activation: while inactive, the first update at which "set" has held on every update
//   since t0 and now - t0 >= on_delay_us makes the alarm active (on_delay 0: at once).
//   Any update without "set" restarts the on-delay.
// Deactivation: while active, the first update at which "clear" has held on every update
//   since t1 and now - t1 >= off_delay_us makes it inactive. Any update without "clear"
//   (in the deadband or set again) restarts the off-delay.
// States (ISA-18.2 figure 5, without shelving/suppression):
//   NORMAL      --active-->  UNACKED      --ack-->    ACKED
//   UNACKED     --clear-->   RTN_UNACKED  --ack-->    NORMAL
//   ACKED       --clear-->   NORMAL
//   RTN_UNACKED --active-->  UNACKED
//   An ack in NORMAL or ACKED changes nothing (returns false).
// update_invalid(): the monitored value is unavailable (stale/faulted input): both delays
//   restart, the state and the active flag are held (the alarm neither raises nor clears
//   on data it cannot trust; the SENSOR_STALE / NODE_LOST alarms say why).
// Disabled (params.enabled false): every update forces NORMAL, inactive, no delays running;
//   the change to NORMAL is reported once, as a transition.
// Time going backwards (now < last update) is treated as no time passing.
class Machine {
public:
    Machine() = default;
    explicit Machine(const Params& p) : p_(p) {}

    // Returns true when the state changed (publish an event then).
    bool update(double value, int64_t now_us) noexcept;
    bool update_invalid(int64_t now_us) noexcept;
    bool ack(int64_t now_us) noexcept;
    // New parameters (SIGHUP reload); state and active flag are kept, delays restart.
    void set_params(const Params& p) noexcept;

    State state() const noexcept { return state_; }
    bool active() const noexcept { return active_; }
    const Params& params() const noexcept { return p_; }
    double last_value() const noexcept { return value_; }
    int64_t changed_us() const noexcept { return changed_us_; } // time of the last state change

private:
    bool set_cond(double v) const noexcept;
    bool clear_cond(double v) const noexcept;
    bool transition(State s, int64_t now_us) noexcept;

    Params p_;
    State state_ = State::NORMAL;
    bool active_ = false;
    bool pending_ = false;      // on-delay (inactive) or off-delay (active) running
    int64_t pending_since_us_ = 0;
    int64_t last_us_ = 0;
    int64_t changed_us_ = 0;
    double value_ = 0.0;
};

const char* state_name(State s) noexcept;    // "NORMAL", "UNACKED", "ACKED", "RTN_UNACKED"
const char* severity_name(Severity s) noexcept;

} // namespace dexmon::alarm
