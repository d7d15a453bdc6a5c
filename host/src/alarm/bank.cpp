// Alarm bank: slots from the table, parameters from the YAML, rules and commands to machines
// (bank.hpp).
#include "dexmon/alarm/bank.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace dexmon::alarm {

Bank::Bank(const Table& table, Listener& listener) : listener_(listener)
{
    for (const Descriptor& row : table)
        for (int i = 0; i < row.instances.n; ++i) {
            if (n_ == kMaxSlots) throw std::length_error("alarm table: more than 64 alarm instances");
            Slot& s = slots_[size_t(n_)];
            s.row = &row;
            s.index = i;
            s.instance = row.instances.id[size_t(i)];
            for (unsigned clock = 0; clock < by_clock_.size(); ++clock)
                if (row.clock & clock) by_clock_[clock][size_t(n_by_clock_[clock]++)] = uint8_t(n_);
            ++n_;
        }
    for (int i = 0; i < n_; ++i) {
        Slot& s = slots_[size_t(i)];
        if (!s.row->first_out) continue;
        for (int j = 0; j < i && s.first_out < 0; ++j)
            if (std::strcmp(slots_[size_t(j)].row->name, s.row->first_out) == 0) s.first_out = j;
    }
}

void Bank::configure(const AlarmsConfig& cfg) noexcept
{
    for (int i = 0; i < n_; ++i) {
        Slot& s = slots_[size_t(i)];
        const Descriptor& row = *s.row;
        const auto it = cfg.find(row.name);
        AlarmConfig off;
        off.enabled = false;
        const AlarmConfig& c = row.fixed ? *row.fixed : it != cfg.end() ? it->second : off;
        const Setting set = row.setup(c, s.index);
        Params p;
        p.enabled = c.enabled;
        p.direction = row.direction;
        p.threshold = set.threshold;
        p.deadband = set.deadband;
        p.on_delay_us = std::llround(c.on_delay_s * 1e6);
        p.off_delay_us = std::llround(c.off_delay_s * 1e6);
        p.severity = set.severity;
        p.latching = c.latching;
        s.m.set_params(p);
        s.k = set.k;
        s.threshold = set.threshold;
        s.suppress = c.suppressed_when;
    }
}

bool Bank::suppressed(const Slot& s, const Inputs& in) const noexcept
{
    if (s.suppress == 0) return false;
    if ((s.suppress & kLaunchRecovery) && in.launch_recovery) return true;
    auto own_or_any = [&](const std::array<bool, kInputNodes>& a) {
        if (s.row->instances.per_node) return a[size_t(s.index)];
        for (bool b : a)
            if (b) return true;
        return false;
    };
    if ((s.suppress & kMotorsDisabled) && own_or_any(in.motor_disabled)) return true;
    return (s.suppress & kNodePreoperational) && own_or_any(in.node_preoperational);
}

void Bank::update(uint8_t clock, const Inputs& in, int64_t t_us) noexcept
{
    if (clock & kOnTick)
        for (int i = 0; i < n_; ++i)
            if (slots_[size_t(i)].m.tick(t_us)) changed(slots_[size_t(i)], t_us);
    const unsigned c = clock & (by_clock_.size() - 1);
    for (int k = 0; k < n_by_clock_[c]; ++k) {
        Slot& s = slots_[by_clock_[c][size_t(k)]];
        if (s.m.set_suppressed(suppressed(s, in), t_us)) changed(s, t_us);
        double v = s.row->rule(in, s.index, s.k);
        if (s.first_out >= 0 && slots_[size_t(s.first_out)].m.condition()) v = std::nan("");
        if (std::isnan(v) ? s.m.update_invalid(t_us) : s.m.update(v, t_us)) changed(s, t_us);
    }
}

bool Bank::matches(const Slot& s, int32_t code, int32_t instance) const noexcept
{
    return (code == -1 || s.row->code == code) && (instance == -1 || s.instance == instance);
}

int Bank::ack(int32_t code, int32_t instance, int64_t t_us, const char* operator_id, int64_t command_seq) noexcept
{
    int n = 0;
    for (int i = 0; i < n_; ++i) {
        Slot& s = slots_[size_t(i)];
        if (!matches(s, code, instance) || !s.m.ack(t_us)) continue;
        changed(s, t_us, operator_id, command_seq);
        ++n;
    }
    return n;
}

const char* Bank::check(Action a, int32_t code, int32_t instance, int64_t duration_us,
                        int64_t max_duration_us) const noexcept
{
    if (code == -1 && a != Action::ACK) return "only an acknowledgement may name every alarm (code -1)";
    int known = 0, takes = 0;
    for (int i = 0; i < n_; ++i) {
        const Slot& s = slots_[size_t(i)];
        if (!matches(s, code, instance)) continue;
        ++known;
        const Machine& m = s.m;
        if (a == Action::SHELVE) takes += m.params().enabled && !m.out_of_service() && !m.suppressed();
        if (a == Action::OUT_OF_SERVICE) takes += m.params().enabled;
    }
    if (known == 0) {
        for (int i = 0; i < n_; ++i)
            if (slots_[size_t(i)].row->code == code) return "no such alarm instance";
        return "no such alarm code";
    }
    if (a == Action::SHELVE && (duration_us <= 0 || duration_us > max_duration_us))
        return "shelve duration outside (0, commands.shelve_max_s]";
    if ((a == Action::SHELVE || a == Action::OUT_OF_SERVICE) && takes == 0)
        return a == Action::SHELVE ? "not shelvable now (disabled, suppressed or out of service)" : "disabled";
    return nullptr;
}

bool Bank::run(Action a, Machine& m, int64_t until_us, int64_t t_us) noexcept
{
    switch (a) {
    case Action::ACK: return m.ack(t_us);
    case Action::SHELVE: return m.shelve(until_us, t_us);
    case Action::UNSHELVE: return m.unshelve(t_us);
    case Action::OUT_OF_SERVICE: return m.out_of_service(t_us);
    case Action::RETURN_TO_SERVICE: return m.return_to_service(t_us);
    }
    return false;
}

int Bank::preview(Action a, int32_t code, int32_t instance, int64_t until_us, int64_t t_us) const noexcept
{
    int n = 0;
    for (int i = 0; i < n_; ++i) {
        const Slot& s = slots_[size_t(i)];
        Machine m = s.m;
        if (matches(s, code, instance) && run(a, m, until_us, t_us)) ++n;
    }
    return n;
}

int Bank::apply(Action a, int32_t code, int32_t instance, int64_t until_us, int64_t t_us, const char* operator_id,
                int64_t command_seq) noexcept
{
    int n = 0;
    for (int i = 0; i < n_; ++i) {
        Slot& s = slots_[size_t(i)];
        if (!matches(s, code, instance) || !run(a, s.m, until_us, t_us)) continue;
        changed(s, t_us, operator_id, command_seq);
        ++n;
    }
    return n;
}

void Bank::restore(int i, const Snapshot& snap, int64_t seq, const char* operator_id) noexcept
{
    Slot& s = slots_[size_t(i)];
    s.m.restore(snap);
    s.seq = seq;
    s.change_value = snap.value;
    s.change_active = snap.active;
    s.command_seq = 0;
    std::snprintf(s.operator_id, sizeof s.operator_id, "%s", operator_id ? operator_id : "");
    if (seq > seq_) seq_ = seq;
}

int Bank::find(int32_t code, int32_t instance) const noexcept
{
    for (int i = 0; i < n_; ++i)
        if (slots_[size_t(i)].row->code == code && slots_[size_t(i)].instance == instance) return i;
    return -1;
}

void Bank::changed(Slot& s, int64_t t_us, const char* operator_id, int64_t command_seq) noexcept
{
    s.seq = ++seq_;
    s.command_seq = command_seq;
    s.change_value = s.m.last_value();
    s.change_active = s.m.active();
    std::snprintf(s.operator_id, sizeof s.operator_id, "%s", operator_id ? operator_id : "");
    listener_.alarm_changed(s, t_us);
}

} // namespace dexmon::alarm
