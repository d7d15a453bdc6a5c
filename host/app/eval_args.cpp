// Parser of `dexmon eval` options: every value checked, one message naming the option.
#include "eval_args.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "dexmon/config/config.hpp"

namespace dexmon {

const char* const kEvalUsage =
    "usage: dexmon eval [--q DEG,x6] [--qd RAD_S,x6] [--qdd RAD_S2,x6] [--pressure-mpa P]\n"
    "                   [--oil NAME] [--oil-temp C] [--speed-mode limit|measured]\n"
    "                   [--config YAML] [--json]\n"
    "  --q            joint angles in degrees (default 0,0,0,0,0,0)\n"
    "  --qd, --qdd    joint velocities (rad/s) and accelerations (rad/s^2), default 0\n"
    "  --pressure-mpa ambient pressure (MPa, default 0)\n"
    "  --oil          compensating oil from the YAML's oils (default: the YAML's oil)\n"
    "  --oil-temp     oil temperature (deg C); turns the temperature correction on\n"
    "  --speed-mode   limit (qd_ref = max(|qd|, qd_lim)) or measured (qd_ref = |qd|)\n"
    "  --config       deepsea_arm.yaml (its `urdf:` is relative to it); default: $DEXMON_CONFIG\n"
    "                 or the shipped host/config/deepsea_arm.yaml\n"
    "  --json         one JSON object (see host/README.md, \"dexmon eval --json\")\n"
    "Exit 0, or 2 with one message naming the file and field that is wrong.\n";

namespace {

[[noreturn]] void fail(const std::string& opt, const std::string& what) {
  throw ConfigError("dexmon eval: " + opt + ": " + what);
}

double parse_number(const std::string& opt, const std::string& text) {
  if (text.empty()) fail(opt, "empty number");
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (errno != 0 || end == text.c_str() || *end != '\0' || !std::isfinite(v))
    fail(opt, "'" + text + "' is not a finite number");
  return v;
}

std::array<double, 6> parse_list6(const std::string& opt, const std::string& text) {
  std::array<double, 6> out{};
  size_t start = 0;
  int n = 0;
  while (true) {
    const size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos
                                                                             : comma - start);
    if (n >= 6) fail(opt, "more than 6 comma-separated values in '" + text + "'");
    out[n++] = parse_number(opt, item);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (n != 6) fail(opt, "expected 6 comma-separated values, got " + std::to_string(n));
  return out;
}

}  // namespace

EvalArgs parse_eval_args(int argc, char** argv) {
  EvalArgs a;
  for (int i = 1; i < argc; ++i) {
    std::string opt = argv[i];
    std::string val;
    bool has_val = false;
    const size_t eq = opt.find('=');
    if (opt.rfind("--", 0) == 0 && eq != std::string::npos) {
      val = opt.substr(eq + 1);
      opt = opt.substr(0, eq);
      has_val = true;
    }
    auto value = [&]() -> std::string {
      if (has_val) return val;
      if (i + 1 >= argc) fail(opt, "needs a value");
      return argv[++i];
    };
    if (opt == "--help" || opt == "-h") {
      a.help = true;
    } else if (opt == "--json") {
      a.json = true;
    } else if (opt == "--q") {
      a.q_deg = parse_list6(opt, value());
    } else if (opt == "--qd") {
      a.qd_rad_s = parse_list6(opt, value());
    } else if (opt == "--qdd") {
      a.qdd_rad_s2 = parse_list6(opt, value());
    } else if (opt == "--pressure-mpa") {
      a.pressure_mpa = parse_number(opt, value());
    } else if (opt == "--oil") {
      a.oil = value();
    } else if (opt == "--oil-temp") {
      a.oil_temp_c = parse_number(opt, value());
    } else if (opt == "--speed-mode") {
      const std::string m = value();
      if (m != "limit" && m != "measured") fail(opt, "'" + m + "' is not limit or measured");
      a.speed_mode = m;
    } else if (opt == "--config") {
      a.config_path = value();
    } else {
      fail(opt, "unknown option (see dexmon eval --help)");
    }
  }
  return a;
}

}  // namespace dexmon
