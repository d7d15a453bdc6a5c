// Parser of `dexmon eval` options: every value checked, one message naming the option.
#include "eval_args.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <set>

#include "dexmon/config/config.hpp"
#include "dexmon/config/install_paths.hpp"

namespace dexmon {

const char* const kEvalUsage =
    "usage: dexmon eval [--q DEG,x6] [--qd RAD_S,x6] [--qdd RAD_S2,x6] [--pressure-mpa P]\n"
    "                   [--oil NAME] [--oil-temp C] [--viscosity-factor F] [--speed-mode limit|measured]\n"
    "                   [--forecast alarm|M,..] [--p-max-mpa P] [--suggest] [--step-bound-deg D]\n"
    "                   [--config YAML] [--json]\n"
    "  --q            joint angles in degrees, each in [-3600, 3600] (default 0,0,0,0,0,0)\n"
    "  --qd, --qdd    joint velocities (rad/s, [-100, 100]) and accelerations (rad/s^2,\n"
    "                 [-10000, 10000]), default 0\n"
    "  --pressure-mpa ambient (gauge) pressure, MPa in [-0.1, 200] (default 0); beyond the oil's\n"
    "                 table the viscosity is extrapolated, with a warning\n"
    "  --oil          compensating oil from the YAML's oils (default: the YAML's oil)\n"
    "  --oil-temp     oil temperature (deg C, [-40, 150]); turns the temperature correction on\n"
    "  --viscosity-factor the oil's viscosity against the table's, [0.01, 100] (default 1; dexmond's\n"
    "                 measured viscosity_ratio gives the same numbers offline)\n"
    "  --speed-mode   limit (qd_ref = max(|qd|, qd_lim)) or measured (qd_ref = |qd|)\n"
    "  --forecast     the pressure and depth above --pressure-mpa where I_mean first falls to each\n"
    "                 threshold: `alarm` (DEXTERITY_LOW's warning_m and critical_m from the YAML)\n"
    "                 or 1 to 4 comma-separated thresholds in m, each in [0, 10]\n"
    "  --p-max-mpa    the forecast's end, MPa in [0, 200] (default: the oil table's last point)\n"
    "  --suggest      the gradient of I_mean over q and the best nearby posture within the limits\n"
    "                 and the step bound, free and with the tool point fixed\n"
    "  --step-bound-deg the suggestions' per-joint step bound, deg in [0.01, 180] (default 15)\n"
    "  --config       the YAML (its `urdf:` is relative to it); default: $DEXMON_CONFIG, else\n"
    "                 " DEXMON_CONFIG_DEFAULT_HELP "\n"
    "  --json         one JSON object (see host/README.md, \"dexmon eval --json\")\n"
    "Each option at most once, none with an empty value.\n"
    "Exit 0; 1 when the model's result is not finite or not physical (printed as invalid, no\n"
    "numbers); 2 with one message naming the file and field (or the option) that is wrong.\n";

namespace {

[[noreturn]] void fail(const std::string& opt, const std::string& what)
{
    throw ConfigError("dexmon eval: " + opt + ": " + what);
}

// The documented range of an option's numbers (kEvalUsage): what a joint, the sea and the
// oil can be, with margin; outside it the model's numbers would mean nothing.
struct Range {
    double lo, hi;
    const char* unit;
};
constexpr Range kQ{-3600, 3600, "deg"}, kQd{-100, 100, "rad/s"}, kQdd{-10000, 10000, "rad/s^2"},
    kPressure{-0.1, 200, "MPa"}, kPMax{0, 200, "MPa"}, kThreshold{0, 10, "m"}, kStepBound{0.01, 180, "deg"},
    kOilTemp{-40, 150, "deg C"}, kViscosityFactor{0.01, 100, "(x the table)"};

std::string fmt(double v)
{
    char b[32];
    std::snprintf(b, sizeof b, "%.9g", v);
    return b;
}

double parse_number(const std::string& opt, const std::string& text, const Range& r)
{
    if (text.empty()) fail(opt, "empty number");
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (end == text.c_str() || *end != '\0' || !std::isfinite(v) || (errno != 0 && std::fabs(v) > 1))
        fail(opt, "'" + text + "' is not a finite number");
    if (!(v >= r.lo && v <= r.hi))
        fail(opt, "'" + text + "' is outside [" + fmt(r.lo) + ", " + fmt(r.hi) + "] " + r.unit);
    return v;
}

std::array<double, 6> parse_list6(const std::string& opt, const std::string& text, const Range& r)
{
    std::array<double, 6> out{};
    size_t start = 0;
    int n = 0;
    while (true) {
        const size_t comma = text.find(',', start);
        const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
        if (n >= 6) fail(opt, "more than 6 comma-separated values in '" + text + "'");
        out[n++] = parse_number(opt, item, r);
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    if (n != 6) fail(opt, "expected 6 comma-separated values, got " + std::to_string(n));
    return out;
}

// `alarm`, or 1 to 4 comma-separated thresholds (m).
void parse_forecast(const std::string& opt, const std::string& text, EvalArgs& a)
{
    if (text == "alarm") {
        a.forecast_alarm = true;
        return;
    }
    size_t start = 0;
    while (true) {
        const size_t comma = text.find(',', start);
        if (a.forecast_m.size() >= 4) fail(opt, "more than 4 thresholds in '" + text + "'");
        a.forecast_m.push_back(parse_number(
            opt, text.substr(start, comma == std::string::npos ? std::string::npos : comma - start), kThreshold));
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
}

// One row per option: its name, whether it takes a value, and what it sets.
using Str = const std::string&;
struct Option {
    const char* name;
    bool takes_value;
    void (*apply)(EvalArgs& a, Str opt, Str val);
};
const Option kOptions[] = {
    {"--help", false, [](EvalArgs& a, Str, Str) { a.help = true; }},
    {"-h", false, [](EvalArgs& a, Str, Str) { a.help = true; }},
    {"--json", false, [](EvalArgs& a, Str, Str) { a.json = true; }},
    {"--q", true, [](EvalArgs& a, Str o, Str v) { a.q_deg = parse_list6(o, v, kQ); }},
    {"--qd", true, [](EvalArgs& a, Str o, Str v) { a.qd_rad_s = parse_list6(o, v, kQd); }},
    {"--qdd", true, [](EvalArgs& a, Str o, Str v) { a.qdd_rad_s2 = parse_list6(o, v, kQdd); }},
    {"--pressure-mpa", true, [](EvalArgs& a, Str o, Str v) { a.pressure_mpa = parse_number(o, v, kPressure); }},
    {"--oil", true, [](EvalArgs& a, Str, Str v) { a.oil = v; }},
    {"--viscosity-factor", true,
     [](EvalArgs& a, Str o, Str v) { a.viscosity_factor = parse_number(o, v, kViscosityFactor); }},
    {"--oil-temp", true, [](EvalArgs& a, Str o, Str v) { a.oil_temp_c = parse_number(o, v, kOilTemp); }},
    {"--speed-mode", true,
     [](EvalArgs& a, Str o, Str v) {
         if (v != "limit" && v != "measured") fail(o, "'" + v + "' is not limit or measured");
         a.speed_mode = v;
     }},
    {"--forecast", true, [](EvalArgs& a, Str o, Str v) { parse_forecast(o, v, a); }},
    {"--p-max-mpa", true, [](EvalArgs& a, Str o, Str v) { a.p_max_mpa = parse_number(o, v, kPMax); }},
    {"--suggest", false, [](EvalArgs& a, Str, Str) { a.suggest = true; }},
    {"--step-bound-deg", true, [](EvalArgs& a, Str o, Str v) { a.step_bound_deg = parse_number(o, v, kStepBound); }},
    {"--config", true, [](EvalArgs& a, Str, Str v) { a.config_path = v; }},
};

const Option* find_option(Str name)
{
    for (const Option& o : kOptions)
        if (name == o.name) return &o;
    return nullptr;
}

} // namespace

EvalArgs parse_eval_args(int argc, char** argv)
{
    EvalArgs a;
    std::set<std::string> seen;
    for (int i = 1; i < argc; ++i) {
        std::string opt = argv[i], val;
        const size_t eq = opt.find('=');
        const bool inline_val = opt.rfind("--", 0) == 0 && eq != std::string::npos;
        if (inline_val) {
            val = opt.substr(eq + 1);
            opt.resize(eq);
        }
        if (!seen.insert(opt).second) fail(opt, "given twice (each option at most once)");
        const Option* o = find_option(opt);
        if (o == nullptr) fail(opt, "unknown option (see dexmon eval --help)");
        if (!o->takes_value && inline_val) fail(opt, "takes no value");
        if (o->takes_value && !inline_val) {
            if (i + 1 >= argc) fail(opt, "needs a value");
            val = argv[++i];
        }
        if (o->takes_value && val.empty()) fail(opt, "empty value");
        o->apply(a, opt, val);
    }
    return a;
}

} // namespace dexmon
