// `dexmon eval`: the model at one state, as labelled text (units in labels) or one JSON object.
// Example: dexmon eval --q 0,30,-30,0,45,0 --pressure-mpa 110 -> I_mean_m 0.1217...
#include <cstdio>

#include "dexmon/config/config.hpp"
#include "eval_args.hpp"

int cmd_eval(int argc, char** argv) {
  try {
    const dexmon::EvalArgs args = dexmon::parse_eval_args(argc, argv);
    if (args.help) {
      std::fputs(dexmon::kEvalUsage, stdout);
      return 0;
    }
    std::fprintf(stderr, "dexmon eval: not implemented yet\n");
    return 2;
  } catch (const dexmon::ConfigError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
}
