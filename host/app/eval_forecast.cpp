// `dexmon eval --forecast / --suggest` (eval_forecast.hpp): the forecast module, offline.
#include "eval_forecast.hpp"

#include <cmath>
#include <cstdio>

namespace dexmon {
namespace {

std::string num(double v)
{
    if (!std::isfinite(v)) return "null";
    char b[40];
    std::snprintf(b, sizeof b, "%.17g", v);
    return b;
}

std::string vec(const Vec6& v)
{
    std::string s = "[";
    for (int i = 0; i < 6; ++i) s += (i ? "," : "") + num(v[i]);
    return s + "]";
}

constexpr double kDeg = 180 / M_PI;

std::string crossing_json(const forecast::Crossing& c, const char* level)
{
    return std::string("{\"threshold_m\":") + num(c.threshold_m) +
           ",\"level\":" + (level ? std::string("\"") + level + "\"" : "null") +
           ",\"found\":" + (c.found ? "true" : "false") +
           ",\"below_at_start\":" + (c.below_at_start ? "true" : "false") +
           ",\"pressure_mpa\":" + (c.found ? num(c.pressure_pa * 1e-6) : "null") +
           ",\"depth_m\":" + (c.found ? num(c.depth_m) : "null") +
           ",\"i_mean_m\":" + (c.found ? num(c.i_mean_m) : "null") + "}";
}

std::string suggestion_json(const forecast::Suggestion& s)
{
    return "{\"q_deg\":" + vec(s.q_rad * kDeg) + ",\"dq_deg\":" + vec(s.dq_rad * kDeg) +
           ",\"i_mean_now_m\":" + num(s.i_mean_now_m) + ",\"i_mean_m\":" + num(s.i_mean_m) +
           ",\"tool_moved_m\":" + num(s.tool_moved_m) + ",\"improved\":" + (s.improved ? "true" : "false") +
           ",\"iterations\":" + std::to_string(s.iterations) + ",\"evaluations\":" + std::to_string(s.evaluations) +
           "}";
}

std::string fmt(const char* f, double v)
{
    char b[64];
    std::snprintf(b, sizeof b, f, v);
    return b;
}

void print_suggestion(const char* label, const forecast::Suggestion& s)
{
    std::printf("%-26s I_mean %.6g m (now %.6g m, %s), tool moved %.3g m\n", label, s.i_mean_m, s.i_mean_now_m,
                s.improved ? "higher" : "no better posture nearby", s.tool_moved_m);
    std::string q, dq;
    for (int j = 0; j < kJoints; ++j) q += fmt(" %12.6g", s.q_rad[j] * kDeg), dq += fmt(" %12.6g", s.dq_rad[j] * kDeg);
    std::printf("%-26s%s\n%-26s%s\n", "  q_deg", q.c_str(), "  dq_deg", dq.c_str());
}

} // namespace

EvalExtras eval_extras(const EvalArgs& a, const Config& cfg, Evaluator& ev, const EvalInput& in)
{
    EvalExtras x;
    x.forecast = a.forecast_alarm || !a.forecast_m.empty();
    x.suggest = a.suggest;
    if (x.forecast) {
        double thr[forecast::kMaxThresholds];
        int n = 0;
        if (a.forecast_alarm) {
            const alarm::AlarmConfig& low = cfg.alarms.at("DEXTERITY_LOW");
            thr[0] = low.value[0], x.level[0] = "warning";  // warning_m
            thr[1] = low.value[1], x.level[1] = "critical"; // critical_m
            n = 2;
        } else
            for (double t : a.forecast_m) thr[n++] = t;
        const OilTable& oil = ev.params().oil;
        x.crossing_params.p_max_pa = a.p_max_mpa ? *a.p_max_mpa * 1e6 : oil.p_mpa[oil.n - 1] * 1e6;
        x.search = forecast::find_crossings(ev, in, thr, n, x.crossing_params);
    }
    if (x.suggest) {
        x.guidance_params.step_bound_rad = a.step_bound_deg / kDeg;
        x.gradient_m_rad = forecast::i_mean_gradient(ev, in, x.guidance_params.gradient_step_rad);
        x.free = forecast::suggest_free(ev, in, x.guidance_params);
        x.tool_fixed = forecast::suggest_tool_fixed(ev, in, x.guidance_params);
    }
    return x;
}

std::string extras_json(const EvalExtras& x)
{
    std::string s;
    if (x.forecast) {
        const forecast::CrossingParams& p = x.crossing_params;
        s += ",\n \"forecast\":{\"p_max_mpa\":" + num(p.p_max_pa * 1e-6) +
             ",\"scan_step_mpa\":" + num(p.scan_step_pa * 1e-6) + ",\"tol_mpa\":" + num(p.tol_pa * 1e-6) +
             ",\"i_mean_now_m\":" + num(x.search.i_mean_now_m) +
             ",\"numeric_fault\":" + (x.search.numeric_fault ? "true" : "false") +
             ",\"evaluations\":" + std::to_string(x.search.evaluations) + ",\"crossings\":[";
        for (int k = 0; k < x.search.n; ++k) s += (k ? "," : "") + crossing_json(x.search.crossing[k], x.level[k]);
        s += "]}";
    }
    if (x.suggest)
        s += ",\n \"suggest\":{\"step_bound_deg\":" + num(x.guidance_params.step_bound_rad * kDeg) +
             ",\"gradient_step_rad\":" + num(x.guidance_params.gradient_step_rad) +
             ",\"grad_i_mean_m_rad\":" + vec(x.gradient_m_rad) + ",\"free\":" + suggestion_json(x.free) +
             ",\"tool_fixed\":" + suggestion_json(x.tool_fixed) + "}";
    return s;
}

void print_extras_text(const EvalExtras& x)
{
    if (x.forecast) {
        std::printf("%-26s %.6g MPa (scan %.6g MPa, tolerance %.6g MPa)\n", "forecast_to",
                    x.crossing_params.p_max_pa * 1e-6, x.crossing_params.scan_step_pa * 1e-6,
                    x.crossing_params.tol_pa * 1e-6);
        for (int k = 0; k < x.search.n; ++k) {
            const forecast::Crossing& c = x.search.crossing[k];
            const std::string label = std::string("I_mean <= ") + fmt("%.6g m", c.threshold_m) +
                                      (x.level[k] ? std::string(" (") + x.level[k] + ")" : "");
            if (!c.found)
                std::printf("%-26s not reached by %.6g MPa\n", label.c_str(), x.crossing_params.p_max_pa * 1e-6);
            else
                std::printf("%-26s at %.6g MPa, %.6g m depth%s\n", label.c_str(), c.pressure_pa * 1e-6, c.depth_m,
                            c.below_at_start ? " (already below)" : "");
        }
        if (x.search.numeric_fault) std::printf("warning: the forecast stopped at an unsound evaluation\n");
    }
    if (x.suggest) {
        std::string g;
        for (int j = 0; j < kJoints; ++j) g += fmt(" %12.6g", x.gradient_m_rad[j]);
        std::printf("%-26s%s\n", "grad_I_mean_m_rad", g.c_str());
        print_suggestion("suggest_free", x.free);
        print_suggestion("suggest_tool_fixed", x.tool_fixed);
    }
}

} // namespace dexmon
