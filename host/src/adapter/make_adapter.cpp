// bus.protocol -> its input adapter (make_adapter.hpp).
#include "dexmon/adapter/make_adapter.hpp"

#include "dexmon/adapter/canopen_adapter.hpp"
#include "dexmon/adapter/dexmon_adapter.hpp"
#include "dexmon/util/config_error.hpp"

namespace dexmon::adapter {

std::unique_ptr<Adapter> make_adapter(const Config& cfg)
{
    switch (cfg.bus.protocol) {
    case BusProtocol::dexmon: return std::make_unique<DexmonAdapter>();
    case BusProtocol::canopen: return std::make_unique<CanopenAdapter>(cfg.bus.canopen);
    case BusProtocol::dbc: // DbcAdapter (dbc_adapter.cpp) from cfg.bus's DBC settings goes here
        break;
    }
    throw ConfigError(cfg.source_path + ": bus.protocol: dbc has no input adapter in this build");
}

} // namespace dexmon::adapter
