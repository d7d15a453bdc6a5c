// Command-line options of `dexmon eval` and their parser (pure: argv in, struct out).
// Example: --q 0,30,-30,0,45,0 --pressure-mpa 110 --oil synthetic --json
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace dexmon {

struct EvalArgs {
    std::array<double, 6> q_deg{};
    std::array<double, 6> qd_rad_s{};
    std::array<double, 6> qdd_rad_s2{};
    double pressure_mpa = 0;
    double viscosity_factor = 1.0;         // the oil's viscosity against the table's
    std::optional<std::string> oil;        // overrides the YAML's `oil`
    std::optional<double> oil_temp_c;      // given: temperature correction on
    std::optional<std::string> speed_mode; // limit | measured
    std::string config_path;               // "" -> default config
    bool forecast_alarm = false;           // --forecast alarm: DEXTERITY_LOW's warning_m, critical_m
    std::vector<double> forecast_m;        // --forecast T[,T..]: I_mean thresholds (m)
    std::optional<double> p_max_mpa;       // the forecast's end (default: the oil table's last point)
    bool suggest = false;                  // --suggest: gradient and the two suggested postures
    double step_bound_deg = 15;            // the suggestions' per-joint step bound
    bool json = false;
    bool help = false;
};

// Throws ConfigError("dexmon eval: --q: ...") on a bad option.
EvalArgs parse_eval_args(int argc, char** argv);

extern const char* const kEvalUsage;

} // namespace dexmon
