// Configuration and URDF loading: the shipped YAML holds doc/MODEL.md's defaults; every file in
// tests/data/config_bad is rejected with one ConfigError naming the file, the field (and the
// line marked "# BAD"); so is every edit of the strict tables here (repeated keys, a second
// document, alias bombs, integers and numbers beyond their ranges, URDF masses, inertias,
// origins and limits beyond theirs); other valid 6-revolute URDFs load and give the same arm.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "test_model_common.hpp"

using namespace dexmon;
using namespace dexmon_test;

namespace {

std::string bad(const std::string& name) { return src("tests/data/config_bad/" + name); }

std::string slurp(const std::string& path)
{
    std::ifstream f(path);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
}

int marker_line(const std::string& path)
{
    std::ifstream f(path);
    std::string l;
    for (int n = 1; std::getline(f, l); ++n)
        if (l.find("# BAD") != std::string::npos) return n;
    return 0;
}

void expect_contains(const std::string& msg, const std::string& part)
{
    if (msg.find(part) == std::string::npos) fail_msg("message \"%s\" lacks \"%s\"", msg.c_str(), part.c_str());
}

void test_config_shipped_defaults(void**)
{
    const Config c = load_config(default_yaml());
    assert_string_equal(c.urdf_path.c_str(), src("host/config/deepsea_arm.urdf").c_str());
    assert_string_equal(c.tool_link.c_str(), "tool");
    const double ratio[6] = {160, 160, 160, 100, 100, 100}, tmax[6] = {3, 6, 4, 1.5, 1.5, 0.8};
    const double qr[6] = {0.37, 0.37, 0.37, 0.55, 0.55, 0.70}, fc[6] = {5, 5, 5, 2, 2, 1};
    for (int j = 0; j < 6; ++j) {
        assert_true(c.actuators.ratio[j] == ratio[j] && c.actuators.efficiency[j] == 0.75);
        assert_true(c.actuators.motor_peak_torque_nm[j] == tmax[j] && c.actuators.rated_speed_rad_s[j] == qr[j]);
        assert_true(c.actuators.c_v_m3[j] == 0.12 && c.friction.coulomb_nm[j] == fc[j]);
        assert_true(c.links.radius_m[j] == kRadius[j] && c.links.volume_m3[j] == kVolume[j]);
        assert_true(c.encoders.offset_rad[j] == 0 && c.encoders.sign[j] == 1);
    }
    assert_false(c.links.mass_kg.has_value());
    assert_true(c.actuators.no_load_factor == 1.15);
    assert_true(c.hydrodynamics.rho_w_kg_m3 == 1025 && c.hydrodynamics.g_m_s2 == 9.81);
    assert_true(c.hydrodynamics.c_r == 1.1 && c.hydrodynamics.c_m == 1.0 && c.hydrodynamics.quadrature_points == 8);
    assert_true(c.payload.mass_kg == 0 && c.payload.volume_m3 == 0);
    assert_string_equal(c.oil.c_str(), "hydraulic_22");
    assert_int_equal(c.oils.size(), 4);
    assert_true(c.oils.at("hydraulic_22").nu_cst == std::vector<double>({157, 496, 857, 2250}));
    assert_true(c.oils.at("synthetic").beta_per_k == 0.020 && c.oils.at("hydraulic_10").beta_per_k == 0.035);
    assert_true(c.oil_temperature.t_ref_c == 2.0 && !c.oil_temperature.correction);
    assert_true(c.depth.mpa_per_m == 0.01 && c.speed_mode == SpeedMode::limit);
    assert_true(c.bus.sync_period_s == 0.002 && c.bus.joint_stale_periods == 3 && c.bus.pressure_stale_s == 0.1);
    assert_true(c.bus.node_lost_s == 3.0 && c.bus.partial_after_periods == 1.5);
    assert_string_equal(c.publish.channel_prefix.c_str(), "DEXMON_");
    assert_true(c.publish.dexterity_decimation == 1 && c.publish.status_period_s == 1.0);
    const alarm::AlarmConfig& d = c.alarms.at("DEXTERITY_LOW"); // warning_m, critical_m, deadband_m
    assert_true(d.enabled && d.value[0] == 0.30 && d.value[1] == 0.15 && d.value[2] == 0.02);
    assert_true(d.on_delay_s == 1.5 && d.off_delay_s == 1.0);
    const alarm::AlarmConfig& depth = c.alarms.at("DEPTH_RATING");
    assert_true(depth.value[0] == 110 && depth.severity == alarm::Severity::CRITICAL);
    assert_true(c.alarms.at("NEAR_SINGULAR").value[1] == 100); // condition_max
    assert_true(std::isnan(c.alarms.at("SENSOR_STALE").value[0]));
    assert_int_equal(c.alarms.size(), 14); // every section of the YAML; CAN_INTERFACE_DOWN, JOURNAL_FAILED are not
    assert_true(c.alarms.at("MONITOR_LAGGING").off_delay_s == 2.0 && c.live.lag_bound_s == 0.5);
    assert_true(c.live.rcvbuf_mb == 8 && c.live.realtime_priority == 0 && !c.live.mlockall);
    assert_true(c.alarms.at("BUS_SILENT").value[0] == 0.1 && c.alarms.at("SENSOR_STALE").on_delay_s == 0.3);
    assert_true(c.alarms.at("DEPTH_RATING").suppressed_when == alarm::kLaunchRecovery &&
                !c.alarms.at("DEPTH_RATING").latching);
    assert_true(c.alarms.at("SENSOR_STALE").suppressed_when == (alarm::kLaunchRecovery | alarm::kNodePreoperational));
    assert_true(c.suppression.launch_recovery_mpa[0] == 0 && c.suppression.launch_recovery_mpa[1] == 0.005);
    assert_true(c.suppression.launch_recovery_hold_s == 5);
    assert_true(c.journal.path.empty() && c.journal.retention_days == 90 &&
                c.journal.synchronous == Synchronous::normal);
    assert_true(c.commands.keys_file.empty() && c.commands.window_s == 30 && c.commands.shelve_max_s == 28800);
    assert_false(c.commands.legacy_ack);
    assert_true(c.field_lines.at("actuators.efficiency") > 0);
    assert_true(c.record.path.empty() && c.record.split_mb == 0 && c.record.rotate == 0); // no section: no record
}

// The optional record section: a relative path is the YAML's directory's (as urdf), split_mb
// and rotate optional (0).
void test_config_record_section(void**)
{
    std::ifstream in(default_yaml());
    std::stringstream text;
    text << in.rdbuf();
    std::string y = text.str();
    y.replace(y.find("urdf: deepsea_arm.urdf"), 22, "urdf: " + src("host/config/deepsea_arm.urdf"));
    struct {
        const char* section;
        const char* path;
        double split_mb;
        int rotate;
    } rows[] = {
        {"record:\n  path: rec.lcmlog\n", "/tmp/rec.lcmlog", 0, 0},
        {"record:\n  path: /var/lib/dexmon/r.lcmlog\n  split_mb: 0.5\n  rotate: 4\n", "/var/lib/dexmon/r.lcmlog", 0.5,
         4},
        {"record:\n  path: sub/r\n  rotate: 2\n", "/tmp/sub/r", 0, 2},
    };
    for (const auto& row : rows) {
        const std::string path = "/tmp/dxm_test_config_record.yaml";
        std::ofstream(path) << y << "\n" << row.section;
        const Config c = load_config(path);
        std::remove(path.c_str());
        assert_string_equal(c.record.path.c_str(), row.path);
        assert_true(c.record.split_mb == row.split_mb);
        assert_int_equal(c.record.rotate, row.rotate);
    }
}

// Edited configs are checked by validate() with the same messages.
void test_config_validate_after_edit(void**)
{
    Config c = load_config(default_yaml());
    c.actuators.efficiency[2] = 1.3;
    try {
        validate(c);
        fail_msg("validate accepted efficiency 1.3");
    } catch (const ConfigError& e) {
        expect_contains(e.what(), "deepsea_arm.yaml:");
        expect_contains(e.what(), "actuators.efficiency[2] (joint 3): 1.3 is above 1");
    }
    c = load_config(default_yaml());
    c.oil = "castor";
    try {
        (void)selected_oil(c);
        fail_msg("selected_oil accepted castor");
    } catch (const ConfigError& e) {
        expect_contains(e.what(), "oil: 'castor'");
    }
}

struct BadRow {
    const char* file;
    const char* part; // the field path and the complaint
    bool line;        // the message names the "# BAD" line
};
BadRow g_bad_yaml[] = {
    {"efficiency_above_1.yaml", "actuators.efficiency[2] (joint 3): 1.3 is above 1", true},
    {"efficiency_zero.yaml", "actuators.efficiency[0] (joint 1): 0 is zero, must be > 0", true},
    {"ratio_negative.yaml", "actuators.ratio[1] (joint 2): -160 is negative", true},
    {"unknown_oil.yaml", "oil: 'castor' is not one of the oils", true},
    {"pressures_not_increasing.yaml", "oils.hydraulic_10.p_mpa[2]: 45 is not above the previous pressure 70", true},
    {"negative_viscosity.yaml", "oils.synthetic.nu_cst[1]: -7 is a negative viscosity", true},
    {"mixed_viscosity.yaml", "oils.synthetic.nu_cst: mixes zero and positive", true},
    {"viscosity_length.yaml", "oils.hydraulic_22.nu_cst: has 3 values but p_mpa has 4", true},
    {"missing_field.yaml", "hydrodynamics.c_r: missing field", false},
    {"missing_section.yaml", "payload: missing field", false},
    {"unknown_field.yaml", "hydrodynamics.c_d: unknown field", true},
    {"sign_not_unit.yaml", "encoders.sign[3] (joint 4): 2 is not +1 or -1", true},
    {"wrong_length.yaml", "links.radius_m: has 5 values, needs 6", true},
    {"not_a_number.yaml", "hydrodynamics.rho_w_kg_m3: 'heavy' is not a number", true},
    {"quadrature_zero.yaml", "hydrodynamics.quadrature_points: 0 is outside 1..16", true},
    {"critical_above_warning.yaml", "alarms.DEXTERITY_LOW.critical_m: 0.35 is not below warning_m 0.3", true},
    {"severity_unknown.yaml", "alarms.SENSOR_STALE.severity: 'loud' is not info, warning or critical", true},
    {"depth_zero.yaml", "depth.mpa_per_m: 0 is zero", true},
    {"no_load_factor_below_1.yaml", "actuators.no_load_factor: 0.9 is below 1", true},
    {"decimation_zero.yaml", "publish.dexterity_decimation: 0 is outside 1..1000000", true},
    {"yaml_syntax.yaml", "YAML syntax", false},
    {"record_split_without_rotate.yaml", "record.split_mb: 10 needs record.rotate > 0", true},
    {"record_rotate_negative.yaml", "record.rotate: -2 is outside 0..1000", true},
    {"record_unknown_field.yaml", "record.compress: unknown field", true},
    {"does_not_exist.yaml", "cannot open the file", false},
};

void test_config_bad_yaml(void** state)
{
    const BadRow& row = *static_cast<BadRow*>(*state);
    const std::string path = bad(row.file);
    try {
        (void)load_config(path);
        fail_msg("%s was accepted", row.file);
    } catch (const ConfigError& e) {
        const std::string msg = e.what();
        assert_true(msg.rfind(path + ":", 0) == 0); // starts with the file
        expect_contains(msg, row.part);
        if (row.line) expect_contains(msg, path + ":" + std::to_string(marker_line(path)) + ": ");
        assert_true(msg.find('\n') == std::string::npos); // one line
    }
}

BadRow g_bad_urdf[] = {
    {"five_joints.urdf", "5 revolute joints between root link 'base_link' and 'tool', needs exactly 6", false},
    {"seven_joints.urdf", "7 revolute joints", false},
    {"prismatic.urdf", "joint 'joint3' is prismatic", false},
    {"no_tool.urdf", "no link 'tool'", false},
    {"branch.urdf", "joint 'finger_joint' (revolute) branches off the chain at link 'link3'", false},
    {"massless_link.urdf", "link 'link4' (moved by joint 'joint4') has no mass", false},
    {"not_xml.urdf", "not a valid URDF", false},
    {"does_not_exist.urdf", "cannot open the file", false},
};

void test_config_bad_urdf(void** state)
{
    const BadRow& row = *static_cast<BadRow*>(*state);
    const Config c = load_config(default_yaml());
    const std::string path = bad(row.file);
    try {
        (void)load_arm_model(path, c);
        fail_msg("%s was accepted", row.file);
    } catch (const ConfigError& e) {
        const std::string msg = e.what();
        assert_true(msg.rfind(path + ": ", 0) == 0);
        expect_contains(msg, row.part);
    }
}

// Strictness, on edits of the shipped YAML written to a temporary file: `old` replaced by
// `repl` (appended when old is empty); the message names the file, the "# BAD" line when
// `line`, and the field and what is wrong (`part`; '@' stands for the line of the shipped
// YAML's `oil:`).
struct EditRow {
    const char* name;
    const char* old;
    const char* repl;
    const char* part;
    bool line;
};
const char* const kBomb = "l0: &l0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]  # BAD\n"
                          "l1: &l1 [*l0, *l0, *l0, *l0, *l0, *l0, *l0, *l0, *l0, *l0]\n"
                          "l2: &l2 [*l1, *l1, *l1, *l1, *l1, *l1, *l1, *l1, *l1, *l1]\n"
                          "l3: &l3 [*l2, *l2, *l2, *l2, *l2, *l2, *l2, *l2, *l2, *l2]\n"
                          "l4: &l4 [*l3, *l3, *l3, *l3, *l3, *l3, *l3, *l3, *l3, *l3]\n"
                          "l5: &l5 [*l4, *l4, *l4, *l4, *l4, *l4, *l4, *l4, *l4, *l4]\n";
const std::string kDeep = "deep: " + std::string(3000, '[') + std::string(3000, ']') + "  # BAD\n";
EditRow g_edits[] = {
    {"duplicate_top_level_key", "", "oil: hydraulic_10  # BAD\n", "oil: duplicate key (first at line @)", true},
    {"duplicate_nested_key", "  c_m: 1.0", "  c_m: 1.0\n  c_r: 2.0  # BAD", "hydrodynamics.c_r: duplicate key", true},
    {"duplicate_oil", "  synthetic:", "  hydraulic_10:  # BAD", "oils.hydraulic_10: duplicate key", true},
    {"duplicate_alarm_section", "  CAN_ERROR_PASSIVE:", "  CAN_BUS_OFF:  # BAD", "alarms.CAN_BUS_OFF: duplicate key",
     true},
    {"second_document", "", "---\noil: none  # BAD\n", "a second YAML document (after '---')", true},
    {"empty_second_document", "", "---\n", "a second YAML document", false},
    {"stray_comma", "urdf: deepsea_arm.urdf", "  , 1  # BAD\nurdf: deepsea_arm.urdf",
     "YAML syntax: ',' at column 3 starts no value", true},
    {"alias_bomb", "urdf: deepsea_arm.urdf", "urdf: deepsea_arm.urdf\nbomb:\n  - *l5", "more than 100000 nodes", false},
    {"self_alias", "", "loop: &me [*me]\n", "nested more than 32 levels", false},
    {"nested_3000_deep", "", kDeep.c_str(), "YAML syntax: nesting reaches the parser's limit of 500 levels", true},
    {"quadrature_huge", "quadrature_points: 8", "quadrature_points: 99999999999999999999  # BAD",
     "hydrodynamics.quadrature_points: 99999999999999999999 is outside 1..16", true},
    {"decimation_huge", "dexterity_decimation: 1", "dexterity_decimation: 99999999999999999999  # BAD",
     "publish.dexterity_decimation: 99999999999999999999 is outside 1..1000000", true},
    {"decimation_fraction", "dexterity_decimation: 1", "dexterity_decimation: 1.5  # BAD",
     "publish.dexterity_decimation: '1.5' is not an integer", true},
    {"joint_stale_periods_huge", "joint_stale_periods: 3", "joint_stale_periods: 99999999999999999999  # BAD",
     "bus.joint_stale_periods: 1e+20 is above 1000, must be <= 1000", true},
    {"rho_w_1e308", "rho_w_kg_m3: 1025", "rho_w_kg_m3: 1e308  # BAD", "hydrodynamics.rho_w_kg_m3: 1e+308 is above 2000",
     true},
    {"radius_1e300", "radius_m:  [0.080,", "radius_m:  [1e300,", "links.radius_m[0] (joint 1): 1e+300 is above 1",
     false},
    {"payload_mass_1e308", "  mass_kg: 0    ", "  mass_kg: 1e308  # BAD", "payload.mass_kg: 1e+308 is above 1000",
     true},
    {"t_ref_minus_300", "t_ref_c: 2.0", "t_ref_c: -300  # BAD", "oil_temperature.t_ref_c: -300 is below -40", true},
    {"viscosity_1e9", "nu_cst: [4, 7, 11, 20]", "nu_cst: [4, 7, 11, 1e9]  # BAD",
     "oils.synthetic.nu_cst[3]: 1000000000 is above 10000000", true},
    {"node_lost_a_day", "node_lost_s: 3.0", "node_lost_s: 86400  # BAD", "bus.node_lost_s: 86400 is above 3600", true},
};

void test_config_strict(void** state)
{
    const EditRow& row = *static_cast<EditRow*>(*state);
    std::string y = slurp(default_yaml());
    if (*row.old) {
        const size_t at = y.find(row.old);
        if (at == std::string::npos) fail_msg("'%s' is not in the shipped YAML", row.old);
        y.replace(at, std::strlen(row.old), row.repl);
    } else {
        y += row.repl;
    }
    if (std::string(row.name) == "alias_bomb") y = kBomb + y;
    char path[] = "/tmp/dexmon_strict_XXXXXX.yaml";
    const int fd = mkstemps(path, 5);
    assert_true(fd >= 0);
    assert_int_equal(write(fd, y.data(), y.size()), ssize_t(y.size()));
    close(fd);
    try {
        (void)load_config(path);
        std::remove(path);
        fail_msg("%s was accepted", row.name);
    } catch (const ConfigError& e) {
        const std::string msg = e.what();
        const int line = marker_line(path);
        std::remove(path);
        assert_true(msg.rfind(std::string(path) + ":", 0) == 0 || msg.rfind(std::string(path) + " ", 0) == 0);
        std::string part = row.part;
        const size_t at = part.find('@');
        if (at != std::string::npos) {
            const std::string shipped = slurp(default_yaml());
            const size_t oil = shipped.find("\noil: ");
            part.replace(at, 1, std::to_string(2 + std::count(shipped.begin(), shipped.begin() + long(oil), '\n')));
        }
        expect_contains(msg, part);
        if (row.line) expect_contains(msg, std::string(path) + ":" + std::to_string(line) + ": ");
        assert_true(msg.find('\n') == std::string::npos);
    }
}

// The URDF's numbers, on edits of the shipped URDF: the message names the file, the line of
// the link or joint and what is out of range.
struct UrdfEdit {
    const char* name;
    const char* old;
    const char* repl;
    const char* element; // `<link name="link1"` etc.: its line must be in the message ("" none)
    const char* part;
};
const UrdfEdit g_urdf_edits[] = {
    {"inertia_nan", "ixx=\"0.0448\"", "ixx=\"nan\"", "", "not a valid URDF: Inertial: inertia element ixx"},
    {"inertia_negative", "ixx=\"0.0448\"", "ixx=\"-0.0448\"", "<link name=\"link1\"",
     "link 'link1': inertia is not positive definite (principal moments -0.0448,"},
    {"inertia_triangle", "ixx=\"0.021125\" ixy=\"0.0\" ixz=\"0.0\" iyy=\"0.0509692\" iyz=\"0.0\" izz=\"0.0509692\"",
     "ixx=\"0.021125\" ixy=\"0.0\" ixz=\"0.0\" iyy=\"0.0509692\" iyz=\"0.0\" izz=\"0.2\"", "<link name=\"link3\"",
     "link 'link3': inertia breaks the triangle inequality, 0.021125 + 0.0509692 < 0.2"},
    {"inertia_huge", "ixx=\"0.0448\"", "ixx=\"1e300\"", "<link name=\"link1\"",
     "link 'link1': inertia ixx = 1e+300 kg m^2 is outside [-1e4, 1e4] kg m^2"},
    {"mass_1e308", "<mass value=\"14\"/>", "<mass value=\"1e308\"/>", "<link name=\"link1\"",
     "link 'link1': mass 1e+308 kg is outside [0, 1000] kg"},
    {"massless_with_inertia", "<mass value=\"14\"/>", "<mass value=\"0\"/>", "<link name=\"link1\"",
     "link 'link1': mass 0 kg but a non-zero inertia"},
    {"origin_1e300", "<origin xyz=\"0.1304 0 0\" rpy=\"1.5707963267948966 0 0\"/>",
     "<origin xyz=\"1e300 0 0\" rpy=\"1.5707963267948966 0 0\"/>", "<joint name=\"joint2\"",
     "joint 'joint2': origin xyz[0] = 1e+300 m is outside [-100, 100] m"},
    {"limit_1e308", "lower=\"-0.5235987755982988\" upper=\"1.5707963267948966\" effort=\"360\"",
     "lower=\"-1e308\" upper=\"1.5707963267948966\" effort=\"360\"", "<joint name=\"joint1\"",
     "joint 'joint1': limit lower -1e+308 or upper 1.57079633 is outside [-1000, 1000] rad"},
};

void test_config_urdf_numbers(void** state)
{
    const UrdfEdit& row = *static_cast<const UrdfEdit*>(*state);
    std::string u = slurp(src("host/config/deepsea_arm.urdf"));
    const size_t at = u.find(row.old);
    if (at == std::string::npos) fail_msg("'%s' is not in the shipped URDF", row.old);
    u.replace(at, std::strlen(row.old), row.repl);
    char path[] = "/tmp/dexmon_urdf_numbers_XXXXXX.urdf";
    const int fd = mkstemps(path, 5);
    assert_true(fd >= 0);
    assert_int_equal(write(fd, u.data(), u.size()), ssize_t(u.size()));
    close(fd);
    const Config c = load_config(default_yaml());
    try {
        (void)load_arm_model(path, c);
        std::remove(path);
        fail_msg("%s was accepted", row.name);
    } catch (const ConfigError& e) {
        std::remove(path);
        const std::string msg = e.what();
        expect_contains(msg, row.part);
        std::string where = std::string(path) + ":";
        if (*row.element) {
            const size_t el = u.find(row.element);
            where += std::to_string(1 + std::count(u.begin(), u.begin() + long(el), '\n')) + ": ";
        }
        if (msg.rfind(where, 0) != 0) fail_msg("message \"%s\" does not start with \"%s\"", msg.c_str(), where.c_str());
    }
}

// Another valid URDF of the same arm: an extra fixed root, a fixed flange before the tool, a
// massless fixed camera branch, joint 4's axis flipped and joint 6 continuous. Same arm with
// q4 -> -q4: FK equal, M and g equal up to the sign of joint 4.
void test_config_generic_urdf_equivalent(void**)
{
    std::string u = slurp(src("host/config/deepsea_arm.urdf"));
    auto replace = [&](const std::string& a, const std::string& b) {
        const size_t at = u.find(a);
        assert_true(at != std::string::npos);
        u.replace(at, a.size(), b);
    };
    replace("<link name=\"base_link\"/>",
            "<link name=\"world\"/>\n  <joint name=\"mount\" type=\"fixed\"><parent link=\"world\"/>"
            "<child link=\"base_link\"/></joint>\n  <link name=\"base_link\"/>");
    replace("<child link=\"tool\"/>", "<child link=\"flange\"/>");
    replace("<link name=\"tool\"/>",
            "<link name=\"flange\"/>\n  <joint name=\"flange_tool\" type=\"fixed\"><parent link=\"flange\"/>"
            "<child link=\"tool\"/><origin xyz=\"0 0 0\" rpy=\"0 0 0\"/></joint>\n  <link name=\"tool\"/>\n"
            "  <joint name=\"cam\" type=\"fixed\"><parent link=\"link3\"/><child link=\"camera\"/>"
            "<origin xyz=\"0.1 0 0.05\" rpy=\"0 0.3 0\"/></joint>\n  <link name=\"camera\"/>");
    const size_t j4 = u.find("<joint name=\"joint4\"");
    const size_t ax = u.find("<axis xyz=\"0 0 1\"/>", j4);
    u.replace(ax, 19, "<axis xyz=\"0 0 -1\"/>");
    const size_t j6 = u.find("<joint name=\"joint6\" type=\"revolute\">");
    u.replace(j6, 36, "<joint name=\"joint6\" type=\"continuous\">");
    char tmp[] = "/tmp/dexmon_urdf_XXXXXX";
    const int fd = mkstemp(tmp);
    assert_true(fd >= 0);
    FILE* f = fdopen(fd, "w");
    std::fputs(u.c_str(), f);
    std::fclose(f);
    const Config c = load_config(default_yaml());
    const ArmModel a = load_arm_model(c.urdf_path, c), b = load_arm_model(tmp, c);
    std::remove(tmp);
    assert_true(std::isinf(b.q_max_rad[5]) && std::isinf(b.q_min_rad[5]));
    assert_string_equal(b.link_names[0].c_str(), "link1");
    const EvalParams p = make_params(c);
    Vec6 D = Vec6::Ones();
    D[3] = -1;
    for (int i = 0; i < 5; ++i) {
        const Vec6 q = posture(i);
        Workspace wa, wb;
        EvalResult ra, rb;
        stage_kinematics(a, q, wa, ra);
        stage_kinematics(b, D.asDiagonal() * q, wb, rb);
        stage_crba(a, wa, ra);
        stage_crba(b, wb, rb);
        stage_gravity_buoyancy(a, p, wa, ra);
        stage_gravity_buoyancy(b, p, wb, rb);
        assert_true(max_abs_diff(ra.tool_pos_m, rb.tool_pos_m) < 1e-12);
        assert_true(max_abs_diff(Mat6(D.asDiagonal() * ra.M * D.asDiagonal()), rb.M) < 1e-12);
        assert_true(max_abs_diff(Vec6(D.asDiagonal() * ra.g_nm), rb.g_nm) < 1e-12);
        assert_true(max_abs_diff(Vec6(D.asDiagonal() * ra.O_nm), rb.O_nm) < 1e-12);
    }
}

// links.mass_kg overrides the URDF mass and scales its inertia (COM kept).
void test_config_mass_override_scales(void**)
{
    Config c = load_config(default_yaml());
    c.links.mass_kg = Arr6{28, 18, 10, 11, 6, 3};
    validate(c);
    const ArmModel m = load_arm_model(c.urdf_path, c);
    assert_true(std::fabs(m.mass_kg[0] - 28) < 1e-12 && std::fabs(m.mass_kg[5] - 3) < 1e-12);
    assert_true(max_abs_diff(m.inertia_com_kg_m2[0], 2 * cylinder_inertia(0)) < 1e-12);
    assert_true(max_abs_diff(m.inertia_com_kg_m2[5], 0.5 * cylinder_inertia(5)) < 1e-12);
    assert_true(max_abs_diff(m.com_m[0], segment_end(0) / 2) < 1e-12);
}

} // namespace

int main()
{
    NamedTests t;
    t.add("test_config_shipped_defaults", test_config_shipped_defaults);
    t.add("test_config_validate_after_edit", test_config_validate_after_edit);
    t.add("test_config_record_section", test_config_record_section);
    for (BadRow& r : g_bad_yaml) {
        std::string n = r.file;
        t.add("test_config_bad_yaml_" + n.substr(0, n.find('.')), test_config_bad_yaml, &r);
    }
    for (BadRow& r : g_bad_urdf) {
        std::string n = r.file;
        t.add("test_config_bad_urdf_" + n.substr(0, n.find('.')), test_config_bad_urdf, &r);
    }
    for (EditRow& r : g_edits) t.add(std::string("test_config_strict_") + r.name, test_config_strict, &r);
    for (const UrdfEdit& r : g_urdf_edits)
        t.add(std::string("test_config_urdf_numbers_") + r.name, test_config_urdf_numbers, const_cast<UrdfEdit*>(&r));
    t.add("test_config_generic_urdf_equivalent", test_config_generic_urdf_equivalent);
    t.add("test_config_mass_override_scales", test_config_mass_override_scales);
    return t.run("config");
}
