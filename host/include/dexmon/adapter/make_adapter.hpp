// The input adapter the YAML's bus.protocol chooses (dexmon, canopen, dbc), made from its
// settings; the one place that knows every adapter class.
#pragma once
#include <memory>

#include "dexmon/adapter/input.hpp"
#include "dexmon/config/config.hpp"

namespace dexmon::adapter {

// Throws ConfigError naming the file and line of a bad DCF (or DBC) the settings name.
std::unique_ptr<Adapter> make_adapter(const Config& cfg);

// Whether two configurations make the same adapter: the same bus.protocol and the same files
// and node settings it reads (bus.canopen, bus.dbc, bus.signal_map). A running dexmond keeps
// its adapter, so a SIGHUP whose settings differ here is refused whole.
bool same_adapter(const Config& a, const Config& b);

} // namespace dexmon::adapter
