// Configuration and URDF loading: the shipped YAML holds MODEL.md's defaults; every file in
// tests/data/config_bad is rejected with one ConfigError naming the file, the field (and the
// line marked "# BAD"); other valid 6-revolute URDFs load and give the same arm.
#include <cstdio>
#include <fstream>
#include <sstream>

#include "test_model_common.hpp"

using namespace dexmon;
using namespace dexmon_test;

namespace {

std::string bad(const std::string& name) { return src("tests/data/config_bad/" + name); }

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

int marker_line(const std::string& path) {
  std::ifstream f(path);
  std::string l;
  for (int n = 1; std::getline(f, l); ++n)
    if (l.find("# BAD") != std::string::npos) return n;
  return 0;
}

void expect_contains(const std::string& msg, const std::string& part) {
  if (msg.find(part) == std::string::npos) fail_msg("message \"%s\" lacks \"%s\"", msg.c_str(), part.c_str());
}

void test_config_shipped_defaults(void**) {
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
  const AlarmConfig& d = c.alarms.dexterity_low;
  assert_true(d.enabled && d.threshold == 0.30 && d.critical == 0.15 && d.deadband == 0.02);
  assert_true(d.on_delay_s == 0.2 && d.off_delay_s == 1.0);
  assert_true(c.alarms.depth_rating.threshold == 110 && c.alarms.depth_rating.severity == Severity::critical);
  assert_true(c.alarms.near_singular.condition_max == 100);
  assert_true(std::isnan(c.alarms.sensor_stale.threshold));
  assert_true(c.field_lines.at("actuators.efficiency") > 0);
}

// Edited configs are checked by validate() with the same messages.
void test_config_validate_after_edit(void**) {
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
  const char* part;   // the field path and the complaint
  bool line;          // the message names the "# BAD" line
};
BadRow g_bad_yaml[] = {
    {"efficiency_above_1.yaml", "actuators.efficiency[2] (joint 3): 1.3 is above 1", true},
    {"efficiency_zero.yaml", "actuators.efficiency[0] (joint 1): 0 is not above 0", true},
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
    {"decimation_zero.yaml", "publish.dexterity_decimation: 0 is below 1", true},
    {"yaml_syntax.yaml", "YAML syntax", false},
    {"does_not_exist.yaml", "cannot open the file", false},
};

void test_config_bad_yaml(void** state) {
  const BadRow& row = *static_cast<BadRow*>(*state);
  const std::string path = bad(row.file);
  try {
    (void)load_config(path);
    fail_msg("%s was accepted", row.file);
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    assert_true(msg.rfind(path + ":", 0) == 0);  // starts with the file
    expect_contains(msg, row.part);
    if (row.line) expect_contains(msg, path + ":" + std::to_string(marker_line(path)) + ": ");
    assert_true(msg.find('\n') == std::string::npos);  // one line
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

void test_config_bad_urdf(void** state) {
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

// Another valid URDF of the same arm: an extra fixed root, a fixed flange before the tool, a
// massless fixed camera branch, joint 4's axis flipped and joint 6 continuous. Same arm with
// q4 -> -q4: FK equal, M and g equal up to the sign of joint 4.
void test_config_generic_urdf_equivalent(void**) {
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
void test_config_mass_override_scales(void**) {
  Config c = load_config(default_yaml());
  c.links.mass_kg = Arr6{28, 18, 10, 11, 6, 3};
  validate(c);
  const ArmModel m = load_arm_model(c.urdf_path, c);
  assert_true(std::fabs(m.mass_kg[0] - 28) < 1e-12 && std::fabs(m.mass_kg[5] - 3) < 1e-12);
  assert_true(max_abs_diff(m.inertia_com_kg_m2[0], 2 * cylinder_inertia(0)) < 1e-12);
  assert_true(max_abs_diff(m.inertia_com_kg_m2[5], 0.5 * cylinder_inertia(5)) < 1e-12);
  assert_true(max_abs_diff(m.com_m[0], segment_end(0) / 2) < 1e-12);
}

}  // namespace

int main() {
  NamedTests t;
  t.add("test_config_shipped_defaults", test_config_shipped_defaults);
  t.add("test_config_validate_after_edit", test_config_validate_after_edit);
  for (BadRow& r : g_bad_yaml) {
    std::string n = r.file;
    t.add("test_config_bad_yaml_" + n.substr(0, n.find('.')), test_config_bad_yaml, &r);
  }
  for (BadRow& r : g_bad_urdf) {
    std::string n = r.file;
    t.add("test_config_bad_urdf_" + n.substr(0, n.find('.')), test_config_bad_urdf, &r);
  }
  t.add("test_config_generic_urdf_equivalent", test_config_generic_urdf_equivalent);
  t.add("test_config_mass_override_scales", test_config_mass_override_scales);
  return t.run("config");
}
