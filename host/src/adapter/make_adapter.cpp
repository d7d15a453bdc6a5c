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

namespace {
bool same_node(const CanopenNodeConfig& a, const CanopenNodeConfig& b)
{
    return a.file == b.file && a.joint == b.joint && a.node_id == b.node_id &&
           a.heartbeat_timeout_s == b.heartbeat_timeout_s;
}
} // namespace

bool same_adapter(const Config& a, const Config& b)
{
    const BusConfig &x = a.bus, &y = b.bus;
    if (x.protocol != y.protocol) return false;
    switch (x.protocol) {
    case BusProtocol::dexmon: return true;
    case BusProtocol::dbc: return x.dbc_path == y.dbc_path && x.signal_map_path == y.signal_map_path;
    case BusProtocol::canopen: break;
    }
    const auto &p = x.canopen.joints, &q = y.canopen.joints;
    if (!same_node(x.canopen.pressure, y.canopen.pressure) || p.size() != q.size()) return false;
    for (const auto& [name, node] : p) {
        const auto it = q.find(name);
        if (it == q.end() || !same_node(node, it->second)) return false;
    }
    return true;
}

} // namespace dexmon::adapter
