// The model's settings (model_config.hpp): the selected oil and the speed mode's name.
#include "dexmon/model/model_config.hpp"

namespace dexmon {

const OilConfig& selected_oil(const ModelConfig& cfg)
{
    const auto it = cfg.oils.find(cfg.oil);
    if (it == cfg.oils.end()) throw ConfigError("oil: '" + cfg.oil + "' is not one of the oils");
    return it->second;
}

const char* to_string(SpeedMode m) { return m == SpeedMode::limit ? "limit" : "measured"; }

} // namespace dexmon
