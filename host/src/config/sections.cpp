// The YAML's schema (config.hpp schema()): one table per section, each row a key with its
// type, range, unit and doc; the alarm sections come from the alarm table (alarm/settings.cpp).
// Ranges are what an arm, a tank and a bus can physically be, with margin.
#include <cctype>
#include <cmath>

#include "dexmon/config/config.hpp"

namespace dexmon {
namespace {

using config::Check;
using config::Field;
using config::member;
using config::member_in;
using config::Range;
using config::Section;

constexpr double kInf = std::numeric_limits<double>::infinity();

template <class T> T& self(const void* p) { return *static_cast<T*>(const_cast<void*>(p)); }

// A section whose struct is a member of its parent's: S P::*M.
template <auto M> Section section(const char* name, const char* doc, std::vector<Field> fields)
{
    Section s;
    s.name = name;
    s.doc = doc;
    s.fields = std::move(fields);
    s.at = [](void* parent, const std::string&) -> void* { return config::detail::locate<Config, M>(parent); };
    return s;
}

Section links()
{
    using L = LinksConfig;
    return section<&Config::links>(
        "links", "the links' geometry in the water (masses and inertias come from the URDF)",
        {row("radius_m", member<&L::radius_m>(), {0, 1, true}, "m", "Morison cylinder radius"),
         row("volume_m3", member<&L::volume_m3>(), {0, 1}, "m^3",
             "displaced volume, buoyancy at the link's centre of mass"),
         row("mass_kg", member<&L::mass_kg>(), {0, 1000, true}, "kg",
             "override of the URDF masses (inertias scaled with them)")});
}

Section actuators()
{
    using A = ActuatorsConfig;
    return section<&Config::actuators>(
        "actuators", "the joints' motors and gears (doc/MODEL.md §5)",
        {row("ratio", member<&A::ratio>(), {0, 10000, true}, "1", "reduction ratio I"),
         row("efficiency", member<&A::efficiency>(), {0, 1, true}, "1", "gear efficiency eta"),
         row("motor_peak_torque_nm", member<&A::motor_peak_torque_nm>(), {0, 1000, true}, "N m",
             "peak torque at the motor shaft, tau_mot_max"),
         row("rated_speed_rad_s", member<&A::rated_speed_rad_s>(), {0, 100, true}, "rad/s", "joint-side rated speed"),
         row("c_v_m3", member<&A::c_v_m3>(), {0, 10}, "m^3",
             "Couette coefficient: viscous coefficient b = c_v mu at the motor shaft"),
         row("torque_constant_nm_a", member<&A::torque_constant_nm_a>(), {0, 100, true}, "N m/A",
             "K_t, motor torque per ampere (doc/MODEL.md §9)"),
         row("no_load_factor", member<&A::no_load_factor>(), {1, 10}, "1",
             "no-load speed omega_0 = no_load_factor ratio rated_speed")});
}

Section hydrodynamics()
{
    using H = HydrodynamicsConfig;
    return section<&Config::hydrodynamics>(
        "hydrodynamics", "the water's loads, paper Eq. 3",
        {row("rho_w_kg_m3", member<&H::rho_w_kg_m3>(), {0, 2000}, "kg/m^3", "density of the water"),
         row("g_m_s2", member<&H::g_m_s2>(), {0, 20}, "m/s^2", "gravity"),
         row("c_r", member<&H::c_r>(), {0, 10}, "1", "Morison drag coefficient C_R"),
         row("c_m", member<&H::c_m>(), {0, 10}, "1", "Morison added-mass coefficient C_M"),
         row("quadrature_points", member<&H::quadrature_points>(), {1, kMaxQuadraturePoints}, "",
             "Gauss-Legendre points per link of the drag integral")});
}

Section live()
{
    using L = LiveConfig;
    Section s = section<&Config::live>(
        "live", "dexmond on a live bus: how far behind it may fall, its socket, its scheduling",
        {row("lag_bound_s", member<&L::lag_bound_s>(), {0, 60, true}, "s",
             "behind the bus by more than this: whole sample sets are shed (one evaluated per 0.1 s) "
             "and MONITOR_LAGGING is raised, until the socket is drained")
             .opt(),
         row("rcvbuf_mb", member<&L::rcvbuf_mb>(), {0.0625, 1024}, "MiB",
             "the CAN socket's receive buffer (beyond net.core.rmem_max only with CAP_NET_ADMIN)")
             .opt(),
         row("realtime_priority", member<&L::realtime_priority>(), {0, 99}, "",
             "SCHED_FIFO priority of the main thread (needs CAP_SYS_NICE), 0: the default scheduler")
             .opt(),
         config::flag("mlockall", member<&L::mlockall>(),
                      "lock dexmond's memory (needs CAP_IPC_LOCK or LimitMEMLOCK=infinity)")
             .opt()});
    s.presence = Section::Presence::optional;
    return s;
}

// oils.NAME: the table's shape, increasing pressures, a dry oil all zero, its density.
void oil_rules(const Section&, const void* p, const Check& c)
{
    const OilConfig& o = self<OilConfig>(p);
    if (o.p_mpa.empty()) c.reject(c.key("p_mpa"), "is empty");
    if (o.p_mpa.size() > size_t(kMaxOilKnots))
        c.reject(c.key("p_mpa"),
                 "has " + std::to_string(o.p_mpa.size()) + " points, at most " + std::to_string(kMaxOilKnots));
    if (o.nu_cst.size() != o.p_mpa.size())
        c.reject(c.key("nu_cst"),
                 "has " + std::to_string(o.nu_cst.size()) + " values but p_mpa has " + std::to_string(o.p_mpa.size()));
    for (size_t i = 1; i < o.p_mpa.size(); ++i)
        if (!(o.p_mpa[i] > o.p_mpa[i - 1]))
            c.reject(c.key("p_mpa[" + std::to_string(i) + "]"),
                     config::fmt(o.p_mpa[i]) + " is not above the previous pressure " + config::fmt(o.p_mpa[i - 1]) +
                         " (pressures must increase)");
    bool any_zero = false, any_positive = false;
    for (size_t i = 0; i < o.nu_cst.size(); ++i) {
        if (o.nu_cst[i] < 0)
            c.reject(c.key("nu_cst[" + std::to_string(i) + "]"), config::fmt(o.nu_cst[i]) + " is a negative viscosity");
        (o.nu_cst[i] == 0 ? any_zero : any_positive) = true;
    }
    if (any_zero && any_positive)
        c.reject(c.key("nu_cst"), "mixes zero and positive viscosities (all 0 means a dry joint)");
    if (any_positive) c.range(c.key("density_kg_m3"), o.density_kg_m3, {0, 2000, true});
}

Section oils()
{
    using O = OilConfig;
    Section s;
    s.name = "oils";
    s.doc = "the compensating oils by name (paper Table 3), valid at oil_temperature.t_ref_c";
    s.presence = Section::Presence::map;
    s.at = [](void* parent, const std::string& k) -> void* { return &static_cast<Config*>(parent)->oils[k]; };
    s.entries = [](const void* parent) {
        std::vector<std::string> keys;
        for (const auto& kv : static_cast<const Config*>(parent)->oils) keys.push_back(kv.first);
        return keys;
    };
    s.fields = {row("density_kg_m3", member<&O::density_kg_m3>(), {0, 2000}, "kg/m^3", "density (0 for a dry joint)")
                    .note("> 0 unless dry"),
                row("p_mpa", member<&O::p_mpa>(), {0, 1000}, "MPa", "pressures of the table")
                    .note("increasing, 1 to 16 of them"),
                row("nu_cst", member<&O::nu_cst>(), {0, 1e7}, "cSt", "kinematic viscosity at each pressure")
                    .note("all > 0, or all 0 for a dry joint"),
                row("beta_per_k", member<&O::beta_per_k>(), {0, 1}, "1/K", "temperature coefficient of nu")};
    s.rules = oil_rules;
    s.rules_doc = "p_mpa increasing, nu_cst as long as p_mpa, all positive or all 0 (no oil: a dry joint)";
    return s;
}

Section estimation()
{
    using E = EstimationConfig;
    return section<&Config::estimation>(
        "estimation", "the measured viscous torque from the motor currents (doc/MODEL.md §9)",
        {config::choice("viscosity_source", member<&E::viscosity_source>(),
                        {{"table", int(ViscositySource::table)}, {"measured", int(ViscositySource::measured)}},
                        "the dexterity from the oil table's viscosity, or the measured one once steady"),
         row("time_constant_s", member<&E::time_constant_s>(), {0, 3600, true}, "s", "memory, in seconds of motion"),
         row("min_speed_rad_s", member<&E::min_speed_rad_s>(), {0, 10, true}, "rad/s",
             "a joint's samples count from this |qd| on"),
         row("max_accel_rad_s2", member<&E::max_accel_rad_s2>(), {0, 1000, true}, "rad/s^2", "... up to this |qdd|"),
         row("min_samples", member<&E::min_samples>(), {1, 1000000}, "", "used samples before a joint is identified"),
         row("min_joints", member<&E::min_joints>(), {1, kJoints}, "",
             "identified joints before the pooled estimate is confident"),
         row("max_rel_se", member<&E::max_rel_se>(), {0, 1, true}, "1",
             "the viscosity's relative standard error at most"),
         row("max_rel_se_friction", member<&E::max_rel_se_friction>(), {0, 10, true}, "1",
             "the seal friction's standard error at most, times friction.coulomb_nm")});
}

void publish_rules(const Section&, const void* p, const Check& c)
{
    const std::string& prefix = self<PublishConfig>(p).channel_prefix;
    for (char ch : prefix)
        if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-' || ch == '.'))
            c.reject(c.key("channel_prefix"), "'" + prefix + "' has a character outside [A-Za-z0-9_.-]");
}

void record_rules(const Section&, const void* p, const Check& c)
{
    const RecordConfig& r = self<RecordConfig>(p);
    if (r.split_mb > 0 && r.rotate == 0)
        c.reject(c.key("split_mb"),
                 config::fmt(r.split_mb) + " needs record.rotate > 0 (the files PATH.0, PATH.1, ...)");
}

// bus.canopen: each joint 1..6 driven by exactly one node (bus.yml's nodes, by name).
void canopen_rules(const Section&, const void* p, const Check& c)
{
    const CanopenConfig& co = self<CanopenConfig>(p);
    std::array<std::string, kJoints> by_joint{};
    for (const auto& kv : co.joints) {
        const int j = kv.second.joint;
        if (j < 1 || j > kJoints) continue; // the field's range says it
        std::string& other = by_joint[size_t(j - 1)];
        if (!other.empty())
            c.reject(c.key("joints." + kv.first + ".joint"),
                     std::to_string(j) + " is also joints." + other + "'s joint");
        other = kv.first;
    }
    for (int j = 0; j < kJoints; ++j)
        if (by_joint[size_t(j)].empty()) c.reject(c.key("joints"), "has no node for joint " + std::to_string(j + 1));
}

Section canopen_section()
{
    using N = CanopenNodeConfig;
    const auto node_rows = [](bool joint) {
        std::vector<Field> f{
            config::path("file", member<&N::file>(), false,
                         "its DCF or EDS: the TPDO mapping and the scaling objects (relative to this file)")};
        if (joint) f.push_back(row("joint", member<&N::joint>(), {1, kJoints}, "", "the joint it drives"));
        f.push_back(row("node_id", member<&N::node_id>(), {0, 127}, "", "its node id, 0: the DCF's NodeID").opt());
        f.push_back(row("heartbeat_timeout_s", member<&N::heartbeat_timeout_s>(), {0, 3600}, "s",
                        "lost this long after its last heartbeat, 0: bus.node_lost_s")
                        .opt());
        return f;
    };
    Section joints;
    joints.name = "joints";
    joints.doc = "the CiA 402 drives by name, one per joint";
    joints.presence = Section::Presence::map;
    joints.at = [](void* parent, const std::string& k) -> void* {
        return &static_cast<CanopenConfig*>(parent)->joints[k];
    };
    joints.entries = [](const void* parent) {
        std::vector<std::string> keys;
        for (const auto& kv : static_cast<const CanopenConfig*>(parent)->joints) keys.push_back(kv.first);
        return keys;
    };
    joints.fields = node_rows(true);
    Section pressure;
    pressure.name = "pressure";
    pressure.doc = "the CiA 404 measuring device of the pressure and the oil temperature";
    pressure.at = [](void* parent, const std::string&) -> void* {
        return &static_cast<CanopenConfig*>(parent)->pressure;
    };
    pressure.fields = node_rows(false);
    Section co;
    co.name = "canopen";
    co.doc = "the CANopen nodes of bus.protocol canopen (adapter/canopen_adapter.hpp)";
    co.presence = Section::Presence::optional;
    co.at = [](void* parent, const std::string&) -> void* { return &static_cast<BusConfig*>(parent)->canopen; };
    co.children = {joints, pressure};
    co.rules = canopen_rules;
    co.rules_doc = "each joint 1..6 is driven by exactly one node";
    return co;
}

void bus_rules(const Section&, const void* p, const Check& c)
{
    const BusConfig& b = self<BusConfig>(p);
    if (b.protocol == BusProtocol::canopen && !c.has_line(c.key("canopen")))
        c.reject(c.key("protocol"), "canopen needs the section bus.canopen (the nodes' DCF files)");
    const bool dbc = b.protocol == BusProtocol::dbc;
    for (const char* k : {"dbc", "signal_map"}) {
        if (dbc && !c.has_line(c.key(k))) c.reject(c.key("protocol"), std::string("dbc needs bus.") + k);
        if (!dbc && c.has_line(c.key(k))) c.reject(c.key(k), "is read only with bus.protocol dbc");
    }
}

std::vector<Section> bus_sections()
{
    using B = BusConfig;
    using P = PublishConfig;
    using R = RecordConfig;
    std::vector<Section> out;
    out.push_back(section<&Config::encoders>(
        "encoders", "the joints' angles in the model: q_rad = sign (encoder_rad - offset_rad)",
        {row("offset_rad", member<&EncodersConfig::offset_rad>(), {-2 * M_PI, 2 * M_PI}, "rad", "encoder offset"),
         row("sign", member<&EncodersConfig::sign>(), {}, "", "direction")}));
    Section bus = section<&Config::bus>(
        "bus", "the bus's protocol and timing as the receiver judges it (doc/PROTOCOL.md)",
        {config::choice("protocol", member<&B::protocol>(),
                        {{"dexmon", int(BusProtocol::dexmon)},
                         {"canopen", int(BusProtocol::canopen)},
                         {"dbc", int(BusProtocol::dbc)}},
                        "what the bus speaks: this project's frames, CiA 402 drives (bus.canopen), a DBC")
             .opt(),
         row("sync_period_s", member<&B::sync_period_s>(), {1e-4, 1}, "s", "the SYNC period"),
         row("joint_stale_periods", member<&B::joint_stale_periods>(), {0, 1000, true}, "SYNC periods",
             "a joint is stale this long after its last JOINT_STATE"),
         row("pressure_stale_s", member<&B::pressure_stale_s>(), {0, 3600, true}, "s",
             "the pressure is stale this long after its last PRESSURE"),
         row("node_lost_s", member<&B::node_lost_s>(), {0, 3600, true}, "s",
             "a node is lost this long after its last HEARTBEAT"),
         row("partial_after_periods", member<&B::partial_after_periods>(), {0, 1000, true}, "SYNC periods",
             "a set still incomplete this long after its SYNC is closed partial"),
         config::path("dbc", member<&B::dbc_path>(), false, "protocol dbc: the vendor's DBC (relative to this file)")
             .opt(),
         config::path("signal_map", member<&B::signal_map_path>(), false,
                      "protocol dbc: which DBC signal is which input (relative to this file)")
             .opt()});
    bus.children = {canopen_section()};
    bus.rules = bus_rules;
    bus.rules_doc = "protocol canopen needs bus.canopen; protocol dbc needs bus.dbc and bus.signal_map, and only it";
    out.push_back(bus);
    Section pub = section<&Config::publish>(
        "publish", "the LCM channels",
        {text("channel_prefix", member<&P::channel_prefix>(), "prefix of every channel: <prefix>DEXTERITY, ..."),
         row("dexterity_decimation", member<&P::dexterity_decimation>(), {1, kMaxDecimation}, "",
             "publish DEXTERITY every Nth sample set"),
         row("status_period_s", member<&P::status_period_s>(), {0, 3600, true}, "s", "STATUS every this long")});
    pub.rules = publish_rules;
    pub.rules_doc = "channel_prefix of [A-Za-z0-9_.-]";
    out.push_back(pub);
    Section rec = section<&Config::record>(
        "record", "dexmond's own LCM log of everything it publishes",
        {config::path("path", member<&R::path>(), false, "the log file (relative to this file)"),
         row("split_mb", member<&R::split_mb>(), {0, 1e6}, "MiB",
             "a new file once the current one exceeds it, 0: never")
             .opt(),
         row("rotate", member<&R::rotate>(), {0, kMaxRotate}, "", "files kept, PATH.0 (newest) .. PATH.N-1").opt()});
    rec.presence = Section::Presence::optional;
    rec.rules = record_rules;
    rec.rules_doc = "split_mb > 0 needs rotate > 0";
    out.push_back(rec);
    out.push_back(live());
    return out;
}

void commands_rules(const Section&, const void* p, const Check& c)
{
    const CommandsConfig& k = self<CommandsConfig>(p);
    if (k.engineer_shelve_max_s < k.shelve_max_s)
        c.reject(c.key("engineer_shelve_max_s"),
                 config::fmt(k.engineer_shelve_max_s) + " is below shelve_max_s (" + config::fmt(k.shelve_max_s) + ")");
    bool ok = k.arm_id.size() < 64;
    for (char ch : k.arm_id) ok = ok && ch >= 0x21 && ch <= 0x7e;
    if (!ok) c.reject(c.key("arm_id"), "has a character outside ASCII 0x21..0x7e or more than 63 of them");
}

std::vector<Section> operation_sections()
{
    using J = JournalConfig;
    using K = CommandsConfig;
    std::vector<Section> out;
    Section alarms;
    alarms.name = "alarms";
    alarms.doc = "the ISA-18.2 alarms, one section per alarm of the table";
    alarms.at = [](void* parent, const std::string&) -> void* { return &static_cast<Config*>(parent)->alarms; };
    alarms.children = alarm::alarm_sections();
    out.push_back(alarms);
    Section sup = alarm::suppression_section();
    sup.presence = Section::Presence::optional;
    sup.at = [](void* parent, const std::string&) -> void* { return &static_cast<Config*>(parent)->suppression; };
    out.push_back(sup);
    Section journal = section<&Config::journal>(
        "journal", "the alarm journal, SQLite in WAL mode: alarm changes, commands, loads, starts and stops",
        {config::path("path", member<&J::path>(), true, "the journal file (relative to this file), \"\": none"),
         row("retention_days", member<&J::retention_days>(), {0, 36500, true}, "days",
             "older transitions, commands and events are deleted"),
         config::choice("synchronous", member<&J::synchronous>(),
                        {{"normal", int(Synchronous::normal)}, {"full", int(Synchronous::full)}},
                        "normal: a crash of dexmond loses nothing; full: an fsync per write, a power cut neither")});
    journal.presence = Section::Presence::optional;
    out.push_back(journal);
    Section commands = section<&Config::commands>(
        "commands", "operator commands on <prefix>ALARM_COMMAND, signed (dexmon alarm)",
        {config::path("keys_file", member<&K::keys_file>(), true,
                      "\"OPERATOR HEXKEY\" lines, readable by dexmond's user only; \"\": every command is rejected"),
         row("window_s", member<&K::window_s>(), {0, 3600, true}, "s",
             "a command's time within +- this of dexmond's clock"),
         row("shelve_max_s", member<&K::shelve_max_s>(), {0, 7 * 86400, true}, "s",
             "the longest shelve of a key of role operator"),
         row("engineer_shelve_max_s", member<&K::engineer_shelve_max_s>(), {0, 30 * 86400, true}, "s",
             "the longest shelve of a key of role engineer (at least shelve_max_s)")
             .opt(),
         config::flag("legacy_ack", member<&K::legacy_ack>(),
                      "apply the unauthenticated <prefix>ALARM_ACK (anyone on the LAN)"),
         config::text("arm_id", member<&K::arm_id>(),
                      "the arm's name in every signed command (1..63 of ASCII 0x21..0x7e); absent: /etc/machine-id")
             .opt()});
    commands.presence = Section::Presence::optional;
    commands.rules = commands_rules;
    commands.rules_doc = "engineer_shelve_max_s >= shelve_max_s; arm_id printable ASCII without spaces";
    out.push_back(commands);
    return out;
}

void root_rules(const Section&, const void* p, const Check& c)
{
    const Config& cfg = self<Config>(p);
    if (cfg.oils.empty()) c.reject("oils", "is empty");
    if (!cfg.oils.count(cfg.oil)) {
        std::string names;
        for (const auto& kv : cfg.oils) names += (names.empty() ? "" : ", ") + kv.first;
        c.reject("oil", "'" + cfg.oil + "' is not one of the oils (" + names + ")");
    }
}

Section build()
{
    Section root;
    root.doc = "the arm, its bus and the monitor";
    root.at = [](void* p, const std::string&) { return p; };
    root.fields = {
        config::path("urdf", member_in<Config, &ModelConfig::urdf_path>(), false,
                     "the arm's URDF (relative to this file)"),
        config::text("tool_link", member_in<Config, &ModelConfig::tool_link>(),
                     "the URDF link whose origin is the tool point"),
        config::text("oil", member_in<Config, &ModelConfig::oil>(), "the oil in the arm, a name of oils"),
        config::choice("speed_mode", member_in<Config, &ModelConfig::speed_mode>(),
                       {{"limit", int(SpeedMode::limit)}, {"measured", int(SpeedMode::measured)}},
                       "limit: qd_ref = max(|qd|, qd_lim); measured: qd_ref = |qd|"),
        config::path("calibration", member<&Config::calibration_path>(), false,
                     "a `dexmon calibrate` file whose c_v_m3, coulomb_nm, torque_constant_nm_a replace these")
            .opt(),
    };
    root.rules = root_rules;
    root.rules_doc = "oil names one of oils";
    root.children = {
        links(),
        actuators(),
        section<&Config::friction>("friction", "the seals",
                                   {row("coulomb_nm", member<&FrictionConfig::coulomb_nm>(), {0, 10000}, "N m",
                                        "seal friction f_c, f = f_c sign(qd)")}),
        hydrodynamics(),
        section<&Config::payload>(
            "payload", "a point mass at the tool frame",
            {row("mass_kg", member<&PayloadConfig::mass_kg>(), {0, 1000}, "kg", "its mass"),
             row("volume_m3", member<&PayloadConfig::volume_m3>(), {0, 1}, "m^3", "its displaced volume")}),
        oils(),
        section<&Config::oil_temperature>("oil_temperature", "the oil tables' temperature and its correction",
                                          {row("t_ref_c", member<&OilTemperatureConfig::t_ref_c>(), {-40, 150}, "degC",
                                               "the temperature at which the oil tables hold"),
                                           config::flag("correction", member<&OilTemperatureConfig::correction>(),
                                                        "nu(p, T) = nu(p, T_ref) exp(-beta (T - T_ref))")}),
        section<&Config::depth>("depth", "depth from pressure",
                                {row("mpa_per_m", member<&DepthConfig::mpa_per_m>(), {0, 1, true}, "MPa/m",
                                     "depth_m = p_mpa / mpa_per_m")}),
        estimation()};
    for (Section& s : bus_sections()) root.children.push_back(std::move(s));
    for (Section& s : operation_sections()) root.children.push_back(std::move(s));
    return root;
}

} // namespace

const config::Section& schema()
{
    static const Section root = build();
    return root;
}

std::string describe(config::Format f)
{
    Config defaults;
    return config::describe(schema(), &defaults, f);
}

} // namespace dexmon
