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

State Machine::state() const noexcept
{
    if (oos_) return State::OUT_OF_SERVICE;
    if (suppressed_) return State::SUPPRESSED;
    if (until_us_ != 0) return State::SHELVED;
    return base_;
}

template <class F> bool Machine::change(Cause c, int64_t now_us, F f) noexcept
{
    const State before = state();
    const int64_t until = until_us_;
    f();
    if (state() == before && until_us_ == until) return false;
    changed_us_ = now_us;
    cause_ = c;
    return true;
}

void Machine::reveal() noexcept { base_ = active_ ? State::UNACKED : State::NORMAL; }

bool Machine::condition_step(double value, int64_t now_us) noexcept
{
    const bool want = active_ ? clear_cond(value) : set_cond(value);
    if (!want) {
        pending_ = false;
        return false;
    }
    if (!pending_) {
        pending_ = true;
        pending_since_us_ = now_us;
    }
    const int64_t delay = active_ ? p_.off_delay_us : p_.on_delay_us;
    if (now_us - pending_since_us_ < delay) return false;
    pending_ = false;
    active_ = !active_;
    return true;
}

bool Machine::update(double value, int64_t now_us) noexcept
{
    now_us = clamp(now_us);
    last_us_ = now_us;
    value_ = value;
    valid_ = seen_ = true;
    if (!p_.enabled) return update_invalid(now_us);
    if (!condition_step(value, now_us)) return false; // the usual case: nothing toggles
    return change(Cause::CONDITION, now_us, [&] {
        if (!visible()) return;
        if (active_)
            base_ = State::UNACKED; // from NORMAL, RTN_UNACKED or LATCHED
        else if (base_ == State::UNACKED)
            base_ = p_.latching ? State::LATCHED : State::RTN_UNACKED;
        else if (base_ == State::ACKED)
            base_ = p_.latching ? State::LATCHED : State::NORMAL;
    });
}

bool Machine::update_invalid(int64_t now_us) noexcept
{
    now_us = clamp(now_us);
    last_us_ = now_us;
    if (p_.enabled) {
        valid_ = false;
        return false;
    }
    return change(Cause::DISABLED, now_us, [&] {
        pending_ = false;
        active_ = false;
        oos_ = suppressed_ = false;
        until_us_ = 0;
        base_ = State::NORMAL;
    });
}

bool Machine::ack(int64_t now_us) noexcept
{
    if (!visible()) return false;
    return change(Cause::ACK, clamp(now_us), [&] {
        if (base_ == State::UNACKED)
            base_ = State::ACKED;
        else if (base_ == State::RTN_UNACKED || base_ == State::LATCHED)
            base_ = State::NORMAL;
    });
}

bool Machine::shelve(int64_t until_us, int64_t now_us) noexcept
{
    now_us = clamp(now_us);
    if (!p_.enabled || oos_ || suppressed_ || until_us <= now_us) return false;
    return change(Cause::SHELVE, now_us, [&] { until_us_ = until_us; });
}

bool Machine::unshelve(int64_t now_us) noexcept
{
    return change(Cause::UNSHELVE, clamp(now_us), [&] {
        if (until_us_ == 0) return;
        until_us_ = 0;
        if (visible()) reveal();
    });
}

bool Machine::tick(int64_t now_us) noexcept
{
    now_us = clamp(now_us);
    if (until_us_ == 0 || now_us < until_us_) return false;
    return change(Cause::SHELVE_EXPIRED, now_us, [&] {
        until_us_ = 0;
        if (visible()) reveal();
    });
}

bool Machine::out_of_service(int64_t now_us) noexcept
{
    if (!p_.enabled || oos_) return false;
    return change(Cause::OUT_OF_SERVICE, clamp(now_us), [&] {
        oos_ = true;
        until_us_ = 0;
    });
}

bool Machine::return_to_service(int64_t now_us) noexcept
{
    if (!oos_) return false;
    return change(Cause::RETURN_TO_SERVICE, clamp(now_us), [&] {
        oos_ = false;
        if (visible()) reveal();
    });
}

bool Machine::set_suppressed(bool s, int64_t now_us) noexcept
{
    if (s == suppressed_ || (s && !p_.enabled)) return false;
    return change(s ? Cause::SUPPRESSED : Cause::UNSUPPRESSED, clamp(now_us), [&] {
        suppressed_ = s;
        if (!s && visible()) reveal();
    });
}

void Machine::set_params(const Params& p) noexcept
{
    p_ = p;
    pending_ = false;
}

Snapshot Machine::snapshot() const noexcept
{
    Snapshot s;
    s.base = base_;
    s.active = active_;
    s.out_of_service = oos_;
    s.suppressed = suppressed_;
    s.shelved_until_us = until_us_;
    s.changed_us = changed_us_;
    s.value = value_;
    return s;
}

void Machine::restore(const Snapshot& s) noexcept
{
    const bool base_ok = s.base == State::NORMAL || s.base == State::UNACKED || s.base == State::ACKED ||
                         s.base == State::RTN_UNACKED || s.base == State::LATCHED;
    base_ = base_ok ? s.base : State::NORMAL;
    active_ = s.active;
    oos_ = s.out_of_service;
    suppressed_ = s.suppressed;
    until_us_ = s.shelved_until_us > 0 ? s.shelved_until_us : 0;
    changed_us_ = s.changed_us;
    value_ = s.value;
    pending_ = false;
    valid_ = false;
    seen_ = true;
    last_us_ = 0;
}

const char* state_name(State s) noexcept
{
    switch (s) {
    case State::NORMAL: return "NORMAL";
    case State::UNACKED: return "UNACKED";
    case State::ACKED: return "ACKED";
    case State::RTN_UNACKED: return "RTN_UNACKED";
    case State::LATCHED: return "LATCHED";
    case State::SHELVED: return "SHELVED";
    case State::SUPPRESSED: return "SUPPRESSED";
    case State::OUT_OF_SERVICE: return "OUT_OF_SERVICE";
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

const char* cause_name(Cause c) noexcept
{
    switch (c) {
    case Cause::CONDITION: return "condition";
    case Cause::ACK: return "ack";
    case Cause::SHELVE: return "shelve";
    case Cause::UNSHELVE: return "unshelve";
    case Cause::SHELVE_EXPIRED: return "shelve expired";
    case Cause::OUT_OF_SERVICE: return "out of service";
    case Cause::RETURN_TO_SERVICE: return "return to service";
    case Cause::SUPPRESSED: return "suppressed";
    case Cause::UNSUPPRESSED: return "unsuppressed";
    case Cause::DISABLED: return "disabled";
    }
    return "?";
}

} // namespace dexmon::alarm
