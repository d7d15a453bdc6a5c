// Test tool of the input adapters (tests/py/test_dbc_adapter.py): `dxm_adapter_dump [--sets] dbc
// DBC MAP LOG` or `dxm_adapter_dump [--sets] dexmon LOG` replays the candump log LOG (as fast as
// it reads) through the adapter and prints one JSON line per frame: its time, slot, node,
// verdict, lost frames and readings (values as C99 hex floats, exact); with --sets, one per
// sample set the accepted readings close in a state::SampleAssembler (default parameters),
// fed as dexmond's core feeds it. First line: the adapter's messages and nodes. A DBC or map
// the adapter refuses: its error on stderr, exit status 2.
#include <cstdio>
#include <memory>
#include <string>

#include "dexmon/adapter/dbc_adapter.hpp"
#include "dexmon/adapter/dexmon_adapter.hpp"
#include "dexmon/can/candump_log.hpp"
#include "dexmon/state/sample_sets.hpp"
#include "dexmon/util/config_error.hpp"

using namespace dexmon;
using namespace dexmon::adapter;

namespace {

const char* kKinds[] = {"SYNC", "JOINT", "MOTOR", "PRESSURE", "NMT"};
const char* kVerdicts[] = {"OK", "OK_SOME_LOST", "REPEATED", "WRONG_CRC", "INVALID"};

void print_header(const Adapter& a)
{
    std::printf("{\"adapter\":\"%s\",\"messages\":[", a.name());
    for (size_t i = 0; i < a.messages().size(); ++i) {
        const MessageInfo& m = a.messages()[i];
        std::printf("%s[%u,%s,\"%s\"]", i ? "," : "", unsigned(m.can_id), m.extended ? "true" : "false",
                    m.name.c_str());
    }
    std::printf("],\"nodes\":[");
    for (size_t i = 0; i < a.nodes().size(); ++i) {
        const NodeInfo& n = a.nodes()[i];
        std::printf("%s[%d,\"%s\",%s]", i ? "," : "", int(n.id), n.name.c_str(), n.heartbeat ? "true" : "false");
    }
    std::printf("]}\n");
}

void print_frame(const can::Frame& f, const Decoded& d)
{
    std::printf("{\"t\":%lld,\"slot\":%d,\"node\":%d,\"v\":\"%s\",\"lost\":%u,\"r\":[", (long long)f.rx_us, d.slot,
                d.node, kVerdicts[int(d.verdict)], unsigned(d.lost));
    for (int i = 0; i < d.n; ++i) {
        const Reading& r = d.r[size_t(i)];
        std::printf("%s{\"k\":\"%s\",\"j\":%u,\"c\":%d,\"f\":%u,\"m\":%u,\"a\":\"%a\",\"b\":\"%a\",\"cc\":\"%a\","
                    "\"fault\":%d,\"nmt\":%u}",
                    i ? "," : "", kKinds[r.kind], unsigned(r.joint), int(r.counter), unsigned(r.flags),
                    unsigned(r.flags_mask), r.a, r.b, r.c, int(r.fault), unsigned(r.nmt));
    }
    std::printf("]}\n");
}

void print_set(const state::SampleSet& s)
{
    std::printf("{\"t\":%lld,\"c\":%d,\"partial\":%d,\"mask\":%u,\"p\":\"%a\",\"temp\":\"%a\",\"pstale\":%d,"
                "\"pfault\":%d,\"j\":[",
                (long long)s.t_us, int(s.sync_counter), int(s.partial), unsigned(s.present_mask), s.pressure_pa,
                s.oil_temp_c, int(s.pressure_stale), int(s.pressure_fault));
    for (size_t j = 0; j < s.joints.size(); ++j) {
        const state::JointSample& js = s.joints[j];
        std::printf("%s[\"%a\",\"%a\",\"%a\",\"%a\",\"%a\",%u,%d]", j ? "," : "", js.q_rad, js.qd_rad_s, js.qdd_rad_s2,
                    js.motor_current_a, js.winding_temp_c, unsigned(js.flags), int(js.stale));
    }
    std::printf("]}\n");
}

// The readings of accepted frames into the assembler, its deadlines first (daemon/core.cpp).
void assemble(state::SampleAssembler& a, const can::Frame& f, const Decoded& d)
{
    state::SampleSet set;
    if (a.advance(f.rx_us, set)) print_set(set);
    if (!d.accepted()) return;
    for (int i = 0; i < d.n; ++i) {
        const Reading& r = d.r[size_t(i)];
        bool closed = false;
        switch (r.kind) {
        case Reading::SYNC: closed = a.on_sync(r.counter, f.rx_us, set); break;
        case Reading::JOINT: closed = a.on_joint(r, f.rx_us, set); break;
        case Reading::MOTOR: a.on_motor(r, f.rx_us); break;
        case Reading::PRESSURE: a.on_pressure(r, f.rx_us); break;
        case Reading::NMT:
        case Reading::EMCY: break;
        }
        if (closed) print_set(set);
    }
}

} // namespace

int main(int argc, char** argv)
{
    const bool sets = argc > 1 && std::string(argv[1]) == "--sets";
    argv += sets;
    argc -= sets;
    const std::string kind = argc > 1 ? argv[1] : "";
    if (!((kind == "dbc" && argc == 5) || (kind == "dexmon" && argc == 3))) {
        std::fprintf(stderr,
                     "usage: dxm_adapter_dump [--sets] dbc DBC MAP LOG | dxm_adapter_dump [--sets] dexmon LOG\n");
        return 1;
    }
    std::unique_ptr<Adapter> a;
    try {
        a = kind == "dbc" ? make_dbc_adapter(argv[2], argv[3]) : std::make_unique<DexmonAdapter>();
    } catch (const ConfigError& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 2;
    }
    print_header(*a);
    can::ReplayOptions opt;
    opt.fast = true;
    auto src = can::open_candump_log(argv[argc - 1], opt);
    static can::Frame frames[can::kMaxBatch];
    Decoded d;
    state::SampleAssembler assembler;
    while (!src->stats().at_end) {
        const size_t n = src->next_batch(frames, can::kMaxBatch, 100);
        for (size_t i = 0; i < n; ++i) {
            if (frames[i].is_error) continue;
            a->decode(frames[i], d);
            if (sets)
                assemble(assembler, frames[i], d);
            else
                print_frame(frames[i], d);
        }
    }
    return src->stats().malformed_lines == 0 && src->stats().read_errors == 0 ? 0 : 3;
}
