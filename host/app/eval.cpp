// `dexmon eval`: the model at one state, as labelled text (units in labels) or one JSON object.
// Example: dexmon eval --q 0,30,-30,0,45,0 --pressure-mpa 110 -> I_mean_m 0.1217...
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "dexmon/config/config.hpp"
#include "dexmon/config/install_paths.hpp"
#include "dexmon/dexterity/evaluator.hpp"
#include "dexmon/model/arm_model.hpp"
#include "eval_args.hpp"
#include "eval_forecast.hpp"

namespace dexmon {
namespace {

std::string num(double v)
{
    if (!std::isfinite(v)) return "null";
    char b[40];
    std::snprintf(b, sizeof b, "%.17g", v);
    return b;
}

template <typename V> std::string vec(const V& v)
{
    std::string s = "[";
    for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? "," : "") + num(v[i]);
    return s + "]";
}

template <typename Mt> std::string rows(const Mt& m)
{
    std::string s = "[";
    for (Eigen::Index i = 0; i < m.rows(); ++i) s += (i ? "," : "") + vec(m.row(i));
    return s + "]";
}

// A quantity as JSON: a number, a list (a vector) or a list of rows (a matrix).
std::string json(double v) { return num(v); }
template <typename D> std::string json(const Eigen::MatrixBase<D>& m)
{
    if constexpr (D::ColsAtCompileTime == 1)
        return vec(m);
    else
        return rows(m);
}

std::string quote(const std::string& t)
{
    std::string s = "\"";
    for (char c : t) {
        if (c == '"' || c == '\\')
            s += '\\', s += c;
        else if (static_cast<unsigned char>(c) < 0x20) {
            char b[8];
            std::snprintf(b, sizeof b, "\\u%04x", c);
            s += b;
        } else
            s += c;
    }
    return s + "\"";
}

struct Run {
    EvalArgs args;
    Config cfg;
    EvalInput in;
    EvalResult r;
    BarusFit barus;
    std::vector<int> out_of_limits; // joint numbers 1..6
    std::vector<std::string> warnings;
    EvalExtras extras; // --forecast, --suggest
};

void print_json(const Run& x)
{
    const EvalResult& r = x.r;
    std::string limits = "[";
    for (size_t i = 0; i < x.out_of_limits.size(); ++i) limits += (i ? "," : "") + std::to_string(x.out_of_limits[i]);
    limits += "]";
    std::string warn = "[";
    for (size_t i = 0; i < x.warnings.size(); ++i) warn += (i ? "," : "") + quote(x.warnings[i]);
    warn += "]";
    Vec6 qdeg;
    for (int j = 0; j < kJoints; ++j) qdeg[j] = x.args.q_deg[j];
    std::printf(
        "{\"input\":{\"q_deg\":%s,\"q_rad\":%s,\"qd_rad_s\":%s,\"qdd_rad_s2\":%s,"
        "\"pressure_mpa\":%s,\"viscosity_factor\":%s,\"oil\":%s,\"oil_temp_c\":%s,\"temperature_correction\":%s,"
        "\"speed_mode\":%s,\"config\":%s,\"urdf\":%s},\n",
        vec(qdeg).c_str(), vec(x.in.q_rad).c_str(), vec(x.in.qd_rad_s).c_str(), vec(x.in.qdd_rad_s2).c_str(),
        num(x.args.pressure_mpa).c_str(), num(x.in.viscosity_factor).c_str(), quote(x.cfg.oil).c_str(),
        x.cfg.oil_temperature.correction ? num(x.in.oil_temp_c).c_str() : "null",
        x.cfg.oil_temperature.correction ? "true" : "false", quote(to_string(x.cfg.speed_mode)).c_str(),
        quote(x.cfg.source_path).c_str(), quote(x.cfg.urdf_path).c_str());
    for_each_quantity(r, [](const char* name, const auto& v, const QuantityBound&) {
        std::printf(" \"%s\":%s,\n", name, json(v).c_str());
    });
    std::printf(" \"oil_barus\":{\"nu0_cst\":%s,\"alpha_per_mpa\":%s},\n \"out_of_limits\":%s,\n \"warnings\":%s%s}\n",
                num(x.barus.nu0_cst).c_str(), num(x.barus.alpha_per_mpa).c_str(), limits.c_str(), warn.c_str(),
                extras_json(x.extras).c_str());
}

void line(const char* label, const std::string& value) { std::printf("%-26s %s\n", label, value.c_str()); }

std::string fixed(double v)
{
    char b[40];
    std::snprintf(b, sizeof b, "%.6g", v);
    return b;
}

template <typename V> std::string list(const V& v)
{
    std::string s;
    for (Eigen::Index i = 0; i < v.size(); ++i) {
        char b[32];
        std::snprintf(b, sizeof b, " %12.6g", v[i]);
        s += b;
    }
    return s;
}

void print_text(const Run& x)
{
    const EvalResult& r = x.r;
    line("config", x.cfg.source_path);
    line("urdf", x.cfg.urdf_path);
    Vec6 qdeg;
    for (int j = 0; j < kJoints; ++j) qdeg[j] = x.args.q_deg[j];
    line("q_deg", list(qdeg));
    line("qd_rad_s", list(x.in.qd_rad_s));
    line("qdd_rad_s2", list(x.in.qdd_rad_s2));
    line("pressure_mpa", fixed(x.args.pressure_mpa));
    line("viscosity_factor", fixed(x.in.viscosity_factor));
    line("depth_m", fixed(r.depth_m));
    line("oil", x.cfg.oil + (x.cfg.oil_temperature.correction
                                 ? " at " + fixed(x.in.oil_temp_c) + " C (temperature correction on)"
                                 : " (no temperature correction)"));
    line("speed_mode", to_string(x.cfg.speed_mode));
    line("tool_pos_m", list(r.tool_pos_m));
    for (int i = 0; i < 6; ++i) line(i ? "" : "M_kg_m2", list(r.M.row(i)));
    for (int i = 0; i < 3; ++i) line(i ? "" : "J_v_m_rad", list(r.J_v.row(i)));
    line("Jdot_qd_m_s2", list(r.Jdot_qd_m_s2));
    line("N_qd_nm", list(r.nqd_nm));
    line("g_nm", list(r.g_nm));
    line("O_buoyancy_nm", list(r.O_nm));
    line("W_R_drag_nm", list(r.W_R_nm));
    line("W_M_added_mass_nm", list(r.W_M_nm));
    line("W_nm", list(r.W_nm));
    line("f_friction_nm", list(r.f_nm));
    line("nu_cst", fixed(r.nu_cst));
    line("mu_pa_s", fixed(r.mu_pa_s));
    line("mu_table_pa_s", fixed(r.mu_table_pa_s));
    line("barus_nu0_cst", fixed(x.barus.nu0_cst));
    line("barus_alpha_per_mpa", fixed(x.barus.alpha_per_mpa));
    line("tau_V_motor_nm", list(r.tau_v_nm));
    line("tau_Vref_motor_nm", list(r.tau_vref_nm));
    line("qd_lim_rad_s", list(r.qd_lim_rad_s));
    line("qd_ref_rad_s", list(r.qd_ref_rad_s));
    line("tau_mod_nm", list(r.tau_mod_nm));
    line("tau_mod_dry_nm", list(r.tau_mod_dry_nm));
    line("a_max_m_s2 (axes)", list(r.axes_m_s2));
    for (int i = 0; i < 3; ++i) {
        const std::string lab = "e_" + std::to_string(i + 1);
        line(lab.c_str(), list(r.axis_dirs.col(i)));
    }
    line("centre_a0_m_s2", list(r.centre_m_s2));
    line("v_max_m_s", list(r.v_max_m_s));
    line("Dis_m", list(r.dis_m));
    line("I_mean_m", fixed(r.i_mean_m));
    line("manipulability_m3", fixed(r.manipulability_m3));
    line("condition_number", fixed(r.condition_number));
    print_extras_text(x.extras);
    for (const std::string& w : x.warnings) std::printf("warning: %s\n", w.c_str());
}

// The configuration of --config (or $DEXMON_CONFIG, or the shipped one) with the options'
// overrides, validated again.
Config configure(const EvalArgs& a, std::string& path)
{
    path = a.config_path;
    if (path.empty()) {
        const char* env = std::getenv("DEXMON_CONFIG");
        path = (env && *env) ? env : install::default_config();
    }
    Config cfg = load_config(path);
    if (a.oil) {
        if (!cfg.oils.count(*a.oil)) {
            std::string names;
            for (const auto& kv : cfg.oils) names += (names.empty() ? "" : ", ") + kv.first;
            throw ConfigError("dexmon eval: --oil: '" + *a.oil + "' is not one of the oils of " + path + " (" + names +
                              ")");
        }
        cfg.oil = *a.oil;
    }
    if (a.oil_temp_c) cfg.oil_temperature.correction = true;
    if (a.speed_mode) cfg.speed_mode = *a.speed_mode == "limit" ? SpeedMode::limit : SpeedMode::measured;
    validate(cfg);
    return cfg;
}

EvalInput input_of(const EvalArgs& a, const Config& cfg)
{
    EvalInput in;
    for (int j = 0; j < kJoints; ++j) {
        in.q_rad[j] = a.q_deg[j] * M_PI / 180.0;
        in.qd_rad_s[j] = a.qd_rad_s[j];
        in.qdd_rad_s2[j] = a.qdd_rad_s2[j];
    }
    in.pressure_pa = a.pressure_mpa * 1e6;
    in.viscosity_factor = a.viscosity_factor;
    in.oil_temp_c = a.oil_temp_c ? *a.oil_temp_c : cfg.oil_temperature.t_ref_c;
    return in;
}

// What the result says besides its numbers: joints outside their limits, an oil table left.
void warnings(Run& x, const ArmModel& model, const OilTable& t)
{
    for (int j = 0; j < kJoints; ++j)
        if (x.r.out_of_limits & (1u << j)) {
            x.out_of_limits.push_back(j + 1);
            char b[200];
            std::snprintf(b, sizeof b,
                          "joint %d (%s): q = %.6g deg is outside its limits [%.6g, %.6g] deg "
                          "(evaluated, not clamped)",
                          j + 1, model.joint_names[j].c_str(), x.args.q_deg[j], model.q_min_rad[j] * 180 / M_PI,
                          model.q_max_rad[j] * 180 / M_PI);
            x.warnings.push_back(b);
        }
    if (x.r.nu_extrapolated) {
        char b[200];
        std::snprintf(b, sizeof b,
                      "pressure %.6g MPa is outside the %s table [%.6g, %.6g] MPa "
                      "(viscosity %s)",
                      x.args.pressure_mpa, x.cfg.oil.c_str(), t.p_mpa[0], t.p_mpa[t.n - 1],
                      x.args.pressure_mpa < t.p_mpa[0] ? "clamped" : "extrapolated");
        x.warnings.push_back(b);
    }
}

int run_eval(int argc, char** argv)
{
    Run x;
    x.args = parse_eval_args(argc, argv);
    if (x.args.help) {
        std::fputs(kEvalUsage, stdout);
        return 0;
    }
    std::string path;
    x.cfg = configure(x.args, path);
    const ArmModel model = load_arm_model(x.cfg.urdf_path, x.cfg);
    Evaluator ev(model, x.cfg);
    x.in = input_of(x.args, x.cfg);
    ev.evaluate(x.in, x.r);
    if (x.r.numeric_fault) {
        // never a wrong number printed as a result: the state passed every range check, but the
        // model's result is not finite or not physical there
        std::fprintf(stderr,
                     "dexmon eval: invalid: %s is not finite or not physical at this state (config %s); "
                     "no result printed\n",
                     unsound_quantity(x.r), path.c_str());
        return 1;
    }
    x.barus = barus_fit(ev.params().oil);
    warnings(x, model, ev.params().oil);
    x.extras = eval_extras(x.args, x.cfg, ev, x.in);
    if (x.args.json)
        print_json(x);
    else
        print_text(x);
    return 0;
}

} // namespace
} // namespace dexmon

int cmd_eval(int argc, char** argv)
{
    try {
        return dexmon::run_eval(argc, argv);
    } catch (const dexmon::ConfigError& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "dexmon eval: %s\n", e.what());
        return 2;
    }
}
