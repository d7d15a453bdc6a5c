// Alarm state machine (ISA-18.2): see alarm.hpp for the exact semantics.
#include "dexmon/alarm/alarm.hpp"

namespace dexmon::alarm {

bool Machine::set_cond(double v) const noexcept
{
    return p_.direction == Direction::LOW ? v < p_.threshold : v > p_.threshold;
}

bool Machine::clear_cond(double v) const noexcept
{
    return p_.direction == Direction::LOW ? v > p_.threshold + p_.deadband : v < p_.threshold - p_.deadband;
}

bool Machine::transition(State s, int64_t now_us) noexcept
{
    if (s == state_) return false;
    state_ = s;
    changed_us_ = now_us;
    return true;
}

bool Machine::update(double value, int64_t now_us) noexcept
{
    if (now_us < last_us_) now_us = last_us_;
    last_us_ = now_us;
    value_ = value;
    if (!p_.enabled) {
        active_ = false;
        pending_ = false;
        return transition(State::NORMAL, now_us);
    }
    bool want = active_ ? clear_cond(value) : set_cond(value);
    if (!want) {
        pending_ = false;
        return false;
    }
    if (!pending_) {
        pending_ = true;
        pending_since_us_ = now_us;
    }
    int64_t delay = active_ ? p_.off_delay_us : p_.on_delay_us;
    if (now_us - pending_since_us_ < delay) return false;
    pending_ = false;
    active_ = !active_;
    if (active_) return transition(State::UNACKED, now_us); // from NORMAL or RTN_UNACKED
    return transition(state_ == State::ACKED ? State::NORMAL : State::RTN_UNACKED, now_us);
}

bool Machine::update_invalid(int64_t now_us) noexcept
{
    if (now_us < last_us_) now_us = last_us_;
    last_us_ = now_us;
    pending_ = false;
    if (!p_.enabled) {
        active_ = false;
        return transition(State::NORMAL, now_us);
    }
    return false;
}

bool Machine::ack(int64_t now_us) noexcept
{
    if (now_us < last_us_) now_us = last_us_;
    if (state_ == State::UNACKED) return transition(State::ACKED, now_us);
    if (state_ == State::RTN_UNACKED) return transition(State::NORMAL, now_us);
    return false;
}

void Machine::set_params(const Params& p) noexcept
{
    p_ = p;
    pending_ = false;
}

const char* state_name(State s) noexcept
{
    switch (s) {
    case State::NORMAL: return "NORMAL";
    case State::UNACKED: return "UNACKED";
    case State::ACKED: return "ACKED";
    case State::RTN_UNACKED: return "RTN_UNACKED";
    }
    return "?";
}

const char* severity_name(Severity s) noexcept
{
    switch (s) {
    case Severity::NONE: return "NONE";
    case Severity::ADVISORY: return "ADVISORY";
    case Severity::WARNING: return "WARNING";
    case Severity::CRITICAL: return "CRITICAL";
    }
    return "?";
}

} // namespace dexmon::alarm
