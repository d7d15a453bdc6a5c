// The alarms' part of the configuration schema (settings.hpp): one section alarms.<NAME> per
// row of the alarm table, its numeric fields and their ranges from the row, and suppression.
#include "dexmon/alarm/settings.hpp"

#include "dexmon/alarm/table.hpp"

namespace dexmon::alarm {
namespace {

using config::Check;
using config::Field;
using config::member;
using config::Section;

const Descriptor* row_named(const std::string& name)
{
    for (const Descriptor& d : table())
        if (name == d.name) return &d;
    return nullptr;
}

// A field `below` another of the same section (DEXTERITY_LOW's critical_m below warning_m).
void alarm_rules(const Section& s, const void* p, const Check& c)
{
    const AlarmConfig& a = *static_cast<const AlarmConfig*>(p);
    const Descriptor* d = row_named(s.name);
    if (!d) return;
    for (size_t i = 0; i < d->keys.size(); ++i) {
        const Key& k = d->keys[i];
        if (!k.name || !k.below) continue;
        for (size_t o = 0; o < d->keys.size(); ++o)
            if (d->keys[o].name && std::string(d->keys[o].name) == k.below && !(a.value[i] < a.value[o]))
                c.reject(c.key(k.name),
                         config::fmt(a.value[i]) + " is not below " + k.below + " " + config::fmt(a.value[o]));
    }
}

config::Member value_member(size_t i)
{
    switch (i) {
    case 0: return config::element<&AlarmConfig::value, 0>();
    case 1: return config::element<&AlarmConfig::value, 1>();
    default: return config::element<&AlarmConfig::value, 2>();
    }
}

Section alarm_section(const Descriptor& d)
{
    static_assert(std::tuple_size<decltype(Descriptor::keys)>::value == 3, "value_member covers every key");
    Section s;
    s.name = d.name;
    s.doc =
        std::string("unit ") + d.unit + ", " + (d.direction == Direction::LOW ? "below" : "above") + " its threshold";
    if (d.yaml_optional) s.presence = Section::Presence::optional;
    s.at = [](void* parent, const std::string& name) -> void* { return &(*static_cast<AlarmsConfig*>(parent))[name]; };
    s.fields.push_back(config::flag("enabled", member<&AlarmConfig::enabled>(), "false: never raised"));
    if (d.yaml_severity)
        s.fields.push_back(config::choice("severity", member<&AlarmConfig::severity>(),
                                          {{"info", int(Severity::ADVISORY)},
                                           {"warning", int(Severity::WARNING)},
                                           {"critical", int(Severity::CRITICAL)}},
                                          "its priority (info is ISA-18.2's advisory)"));
    for (size_t i = 0; i < d.keys.size(); ++i) {
        const Key& k = d.keys[i];
        if (!k.name) continue;
        s.fields.push_back(config::row(k.name, value_member(i), {k.min, k.max, k.min_open}, d.unit, k.doc));
        if (k.below) s.rules = alarm_rules;
    }
    s.fields.push_back(config::row("on_delay_s", member<&AlarmConfig::on_delay_s>(), {0, 3600}, "s",
                                   "the condition holds this long before the alarm is raised"));
    s.fields.push_back(config::row("off_delay_s", member<&AlarmConfig::off_delay_s>(), {0, 3600}, "s",
                                   "it is clear this long before the alarm returns"));
    s.fields.push_back(config::flag("latching", member<&AlarmConfig::latching>(),
                                    "back to normal it waits in LATCHED for a reset (an ack)")
                           .opt());
    s.fields.push_back(config::flags("suppressed_when", member<&AlarmConfig::suppressed_when>(),
                                     {{"motors_disabled", kMotorsDisabled},
                                      {"launch_recovery", kLaunchRecovery},
                                      {"node_preoperational", kNodePreoperational}},
                                     "plant states in which it means nothing (ISA-18.2 suppressed by design)")
                           .opt());
    if (s.rules) s.rules_doc = "a field below another stays below it";
    return s;
}

void suppression_rules(const Section&, const void* p, const Check& c)
{
    const SuppressionConfig& s = *static_cast<const SuppressionConfig*>(p);
    if (c.has_line(c.key("launch_recovery_mpa")) && s.launch_recovery_mpa[1] < s.launch_recovery_mpa[0])
        c.reject(c.key("launch_recovery_mpa"), "max " + config::fmt(s.launch_recovery_mpa[1]) + " is below min " +
                                                   config::fmt(s.launch_recovery_mpa[0]));
}

} // namespace

std::vector<Section> alarm_sections()
{
    std::vector<Section> out;
    for (const Descriptor& d : table())
        if (!d.fixed) out.push_back(alarm_section(d));
    return out;
}

Section suppression_section()
{
    using S = SuppressionConfig;
    Section s;
    s.name = "suppression";
    s.doc = "the plant states of suppressed_when (ISA-18.2 suppressed by design)";
    s.fields = {config::row("launch_recovery_mpa", member<&S::launch_recovery_mpa>(), {0, 200}, "MPa",
                            "the pressure band of launch and recovery (on deck and in the splash zone)"),
                config::row("launch_recovery_hold_s", member<&S::launch_recovery_hold_s>(), {0, 3600}, "s",
                            "inside (outside) the band this long before launch_recovery starts (ends)")};
    s.rules = suppression_rules;
    s.rules_doc = "launch_recovery_mpa's max not below its min";
    return s;
}

} // namespace dexmon::alarm
