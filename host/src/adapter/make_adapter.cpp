// bus.protocol -> its input adapter (make_adapter.hpp).
#include "dexmon/adapter/make_adapter.hpp"

#include "dexmon/adapter/canopen_adapter.hpp"
#include "dexmon/adapter/dbc_adapter.hpp"
#include "dexmon/adapter/dexmon_adapter.hpp"
#include "dexmon/util/config_error.hpp"

namespace dexmon::adapter {

std::unique_ptr<Adapter> make_adapter(const Config& cfg)
{
    switch (cfg.bus.protocol) {
    case BusProtocol::dexmon: return std::make_unique<DexmonAdapter>();
    case BusProtocol::canopen: return std::make_unique<CanopenAdapter>(cfg.bus.canopen);
    case BusProtocol::dbc: return make_dbc_adapter(cfg.bus.dbc_path, cfg.bus.signal_map_path);
    }
    throw ConfigError(cfg.source_path + ": bus.protocol: no input adapter");
}

} // namespace dexmon::adapter
