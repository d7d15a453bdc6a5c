// The input adapter the YAML's bus.protocol chooses (dexmon, canopen, dbc), made from its
// settings; the one place that knows every adapter class.
#pragma once
#include <memory>

#include "dexmon/adapter/input.hpp"
#include "dexmon/config/config.hpp"

namespace dexmon::adapter {

// Throws ConfigError naming the file and line of a bad DCF (or DBC) the settings name.
std::unique_ptr<Adapter> make_adapter(const Config& cfg);

} // namespace dexmon::adapter
