// dexmond core: operator commands, their verdicts, legacy acks, journal events and restore (core.hpp).
#include <cinttypes>
#include <cstdio>
#include <cstring>

#include "dexmon/daemon/core.hpp"
#include "dexmon/util/escape.hpp"

namespace dexmon::daemon {

void Core::journal_event(int64_t t_us, const char* kind, const char* text) noexcept
{
    if (journal_) journal_->event(t_us, kind, text);
}

void Core::journal_at_start(const std::string& kind, const std::string& text)
{
    if (started_)
        journal_event(now_us_, kind.c_str(), text.c_str());
    else
        start_events_.emplace_back(kind, text);
}

// At most 10 rejections a second (dexmond's clock) are journaled and logged; the summary of the
// rest is journaled and logged once their second is over (flush_rejections, on the alarm tick).
bool Core::journal_budget() noexcept { return rejections_.admit(now_us_); }

void Core::flush_rejections(int64_t t_us) noexcept
{
    const int64_t n = rejections_.flush(t_us);
    if (n == 0) return;
    char text[128];
    std::snprintf(text, sizeof text, "%" PRId64 " more rejected commands or acks not journaled (more than 10 a second)",
                  n);
    journal_event(t_us, "commands", text);
    log_.event(t_us, text);
}

int Core::legacy_ack(int32_t code, int32_t instance, const char* operator_name, int64_t recv_us,
                     int64_t now_us) noexcept
{
    journal::CommandRecord r;
    r.recv_us = recv_us;
    r.operator_id = operator_name;
    r.code = code;
    r.instance = instance;
    if (!legacy_ack_) {
        ++commands_.legacy_ignored;
        if (!journal_budget()) return -1;
        r.verdict = "ignored: unauthenticated ALARM_ACK (commands.legacy_ack is false)";
        if (journal_) journal_->command(r);
        char text[200], who[96];
        util::escape(operator_name, who, sizeof who);
        std::snprintf(text, sizeof text, "ALARM_ACK code %d instance %d by '%s' ignored (commands.legacy_ack is false)",
                      int(code), int(instance), who);
        log_.event(now_us_, text);
        return -1;
    }
    const int64_t t = now_us < now_us_ ? now_us_ : now_us;
    ++commands_.legacy_applied;
    r.apply_us = t;
    r.changed = alarms_.preview(alarm::Action::ACK, code, instance, 0, t);
    r.verdict = "applied: unauthenticated ALARM_ACK";
    if (journal_) journal_->command(r);
    return alarms_.ack(code, instance, t, operator_name);
}

command::Verdict Core::command(const uint8_t* data, size_t n, const char* channel, int64_t recv_us,
                               int64_t apply_us) noexcept
{
    command::Command c;
    const command::Verdict v = verifier_.verify(data, n, channel, recv_us, c);
    const command::Key* signer = verifier_.signer();
    if (signer) {
        verdicts_.begin(c, data, n);
        std::snprintf(result_channel_, sizeof result_channel_, "%.*sALARM_RESULT",
                      int(std::strlen(channel) > 13 ? std::strlen(channel) - 13 : 0), channel); // "ALARM_COMMAND"
    }
    if (v == command::Verdict::OK)
        apply_command(c, recv_us, apply_us < now_us_ ? now_us_ : apply_us, *signer);
    else
        reject(v, c, n, recv_us);
    return v;
}

void Core::send_result(int8_t outcome, const char* text, const command::Key& key, int64_t t_us) noexcept
{
    static uint8_t wire[Verdicts::kMaxResult]; // the core's thread only
    const int n = verdicts_.finish(outcome, text, verifier_.arm(), key, result_channel_, t_us, wire, sizeof wire);
    if (n > 0) sink_.result(wire, size_t(n));
}

namespace {

// The journal's record of a decoded command, received at recv_us (its verdict still to set).
journal::CommandRecord command_record(const command::Command& c, int64_t recv_us) noexcept
{
    journal::CommandRecord r;
    r.recv_us = recv_us;
    r.operator_id = c.operator_id;
    r.seq = c.seq;
    r.utime_us = c.utime_us;
    r.action = c.action;
    r.code = c.code;
    r.instance = c.instance;
    r.duration_us = c.duration_us;
    r.comment = c.comment;
    return r;
}

} // namespace

// A rejection is counted always; journaled, logged and (signed ones) answered within the budget.
void Core::reject(command::Verdict v, const command::Command& c, size_t n, int64_t recv_us) noexcept
{
    ++commands_.rejected[size_t(v)];
    if (!journal_budget()) return;
    const bool decoded = v != command::Verdict::MALFORMED;
    char verdict[192], text[320]; // verdict: two arm ids of up to 63 characters and the words
    if (v == command::Verdict::OTHER_ARM)
        std::snprintf(verdict, sizeof verdict, "rejected: for arm '%s', this is arm '%s'", c.arm_id, verifier_.arm());
    else
        std::snprintf(verdict, sizeof verdict, "rejected: %s", command::verdict_name(v));
    journal::CommandRecord r = decoded ? command_record(c, recv_us) : journal::CommandRecord{};
    r.recv_us = recv_us;
    r.verdict = verdict;
    if (journal_) journal_->command(r);
    std::snprintf(text, sizeof text, "ALARM_COMMAND (%zu bytes) %s%s%s", n, verdict, decoded ? ": operator " : "",
                  decoded ? c.operator_id : "");
    log_.event(now_us_, text);
    if (const command::Key* k = verifier_.signer())
        send_result(DEXMON_ALARM_RESULT_T_OUTCOME_REJECTED, verdict, *k, now_us_);
}

// Why c may not be applied, or null: the signer's role, the journal's own alarm, the bank.
const char* Core::refusal(const command::Command& c) const noexcept
{
    const auto a = alarm::Action(c.action);
    const bool engineer = c.role == command::Role::ENGINEER;
    if (!engineer && (a == alarm::Action::OUT_OF_SERVICE || a == alarm::Action::RETURN_TO_SERVICE))
        return "role operator: out of service and return to service need the engineer role";
    if ((a == alarm::Action::SHELVE || a == alarm::Action::OUT_OF_SERVICE) &&
        c.code == DEXMON_ALARM_T_CODE_JOURNAL_FAILED)
        return "JOURNAL_FAILED stays in service: it says that commands are not being recorded";
    if (a == alarm::Action::SHELVE && !engineer && c.duration_us > shelve_max_us_ &&
        c.duration_us <= engineer_shelve_max_us_)
        return "role operator: shelves longer than commands.shelve_max_s need the engineer role";
    return alarms_.check(a, c.code, c.instance, c.duration_us, engineer ? engineer_shelve_max_us_ : shelve_max_us_);
}

// Journaled with what it does, then applied: a command the journal cannot record is refused
// (its seq is kept in memory: the same bytes are REPLAYED until a restart, EXPIRED after).
void Core::apply_command(const command::Command& c, int64_t recv_us, int64_t t, const command::Key& key) noexcept
{
    const auto a = alarm::Action(c.action);
    const int64_t until = a == alarm::Action::SHELVE ? t + c.duration_us : 0;
    const char* why = refusal(c);
    char verdict[320], text[448];
    journal::CommandRecord r = command_record(c, recv_us);
    r.authenticated = true;
    if (why) {
        std::snprintf(verdict, sizeof verdict, "refused: %s", why);
    } else {
        r.apply_us = t;
        r.changed = alarms_.preview(a, c.code, c.instance, until, t);
        std::snprintf(verdict, sizeof verdict, "applied");
    }
    r.verdict = verdict;
    if (journal_ && !journal_->command(r) && !why) {
        why = "the journal cannot record it";
        std::snprintf(verdict, sizeof verdict, "refused: the journal cannot record it (JOURNAL_FAILED: %s)",
                      journal_->error());
        r.changed = 0;
    }
    why ? ++commands_.refused : ++commands_.applied;
    std::snprintf(text, sizeof text, "ALARM_COMMAND %s code %d instance %d by '%s' (%s): %s, %d alarm(s) changed",
                  command::action_name(c.action), int(c.code), int(c.instance), c.operator_id,
                  command::role_name(c.role), verdict, why ? 0 : r.changed);
    log_.event(t, text);
    if (!why) alarms_.apply(a, c.code, c.instance, until, t, c.operator_id, c.seq);
    send_result(why ? DEXMON_ALARM_RESULT_T_OUTCOME_REFUSED : DEXMON_ALARM_RESULT_T_OUTCOME_APPLIED, verdict, key, t);
}

int Core::restore(const std::vector<journal::AlarmState>& states) noexcept
{
    int n = 0;
    for (const journal::AlarmState& a : states) {
        const int i = alarms_.find(a.code, a.instance);
        if (i < 0) continue;
        alarms_.restore(i, a.snap, a.seq, a.operator_id.c_str());
        ++n;
    }
    for (int i = 0; i < alarms_.size(); ++i)
        if (alarms_.slot(i).m.state() != alarm::State::NORMAL) sink_.alarm(msg_.alarm(alarms_.slot(i)));
    return n;
}

} // namespace dexmon::daemon
