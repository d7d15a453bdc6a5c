// `dexmon eval --forecast / --suggest`: the forecast module's answers at the evaluated state
// (crossings over pressure, gradient, suggested postures), as text lines or JSON members.
#pragma once

#include <string>

#include "dexmon/config/config.hpp"
#include "dexmon/forecast/crossing.hpp"
#include "dexmon/forecast/guidance.hpp"
#include "eval_args.hpp"

namespace dexmon {

struct EvalExtras {
    bool forecast = false, suggest = false;
    forecast::CrossingParams crossing_params;
    forecast::CrossingSearch search;
    const char* level[forecast::kMaxThresholds] = {}; // "warning", "critical" with --forecast alarm
    forecast::GuidanceParams guidance_params;
    Vec6 gradient_m_rad = Vec6::Zero();
    forecast::Suggestion free, tool_fixed;
};

// What --forecast and --suggest ask for at `in` (the evaluated state).
EvalExtras eval_extras(const EvalArgs& a, const Config& cfg, Evaluator& ev, const EvalInput& in);
// `,"forecast":{...}` and `,"suggest":{...}` as asked (empty when neither was).
std::string extras_json(const EvalExtras& x);
void print_extras_text(const EvalExtras& x);

} // namespace dexmon
