/* Unit test of the CANopen input adapter (host/src/adapter/canopen_adapter.cpp) on the example
 * arm (examples/canopen: six CiA 402 drives' DCFs, a CiA 404 EDS): frames the `canopen` package
 * encoded (canopen_frames.inc, tests/py/tools/canopen_frames.py) with the readings the package's
 * own view of the object dictionary gives; frames of no message; the messages and nodes; the
 * DCF errors refused with FILE:LINE; no heap allocation in decode(). */
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream> // before cmocka.h, whose fail() macro std::basic_ios::fail() would meet
#include <new>
#include <string>

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
extern "C" {
#include <cmocka.h>
}

#include <unistd.h>

#include "dexmon/adapter/canopen_adapter.hpp"
#include "dexmon/state/bus_monitor.hpp"
#include "dexmon/util/config_error.hpp"

using namespace dexmon::adapter;
using dexmon::CanopenConfig;
using dexmon::ConfigError;

namespace {
volatile long g_allocs = 0;
volatile bool g_counting = false;
} // namespace

void* operator new(size_t n)
{
    if (g_counting) g_allocs = g_allocs + 1;
    if (void* p = std::malloc(n ? n : 1)) return p;
    throw std::bad_alloc();
}
void* operator new[](size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, size_t) noexcept { std::free(p); }
void operator delete[](void* p, size_t) noexcept { std::free(p); }

namespace {

const std::string kDir = DEXMON_EXAMPLES_DIR "/canopen/";

CanopenConfig example(const std::string& pressure = kDir + "pressure_device.eds")
{
    CanopenConfig c;
    for (int j = 1; j <= 6; ++j) {
        auto& n = c.joints["joint_" + std::to_string(j)];
        n.file = kDir + "deepsea_drive_j" + std::to_string(j) + ".dcf";
        n.joint = j;
    }
    c.pressure.file = pressure;
    c.pressure.node_id = 16;
    c.pressure.heartbeat_timeout_s = 2.5;
    return c;
}

struct Want {
    Reading::Kind kind;
    int joint;
    double a, b;
    int flags, fault, counter, nmt, code, error_register;
};
struct Step {
    const char* what;
    uint32_t id;
    bool extended;
    uint8_t dlc;
    uint8_t data[8];
    dxm_e2e_verdict_t verdict;
    int lost, n;
    Want r[2];
};

const Step kSteps[] = {
#include "canopen_frames.inc"
    // frames of no message: another id, the same id in 29 bits
    {"an id no node sends", 0x123, false, 2, {1, 2}, DXM_E2E_INVALID, 0, 0, {}},
    {"a 29-bit id", 0x183, true, 6, {0x37, 0x02, 0, 0, 0, 0}, DXM_E2E_INVALID, 0, 0, {}},
    // what the package does not send: a SYNC of 2 bytes, a counter 0, a short EMCY, an unknown NMT state
    {"a SYNC of 2 bytes", 0x080, false, 2, {1, 0}, DXM_E2E_INVALID, 0, 0, {}},
    {"a SYNC counter 0", 0x080, false, 1, {0}, DXM_E2E_INVALID, 0, 0, {}},
    {"a SYNC without counter", 0x080, false, 0, {}, DXM_E2E_OK, 0, 1, {{Reading::SYNC, 0, 0, 0, 0, 0, -1, 0, 0, 0}}},
    {"an EMCY of 7 bytes", 0x083, false, 7, {0x05, 0x73, 0x21}, DXM_E2E_INVALID, 0, 0, {}},
    {"heartbeat state 3", 0x703, false, 1, {3}, DXM_E2E_INVALID, 0, 0, {}},
};

bool close_to(double x, double y) { return std::fabs(x - y) <= 1e-12 * std::fabs(y) + 1e-300; }

void check_step(const Step& s, const Decoded& d, const CanopenAdapter& a)
{
    if (d.verdict != s.verdict || d.lost != s.lost || d.n != s.n)
        fail_msg("%s: verdict %d lost %u n %d, want %d %d %d", s.what, d.verdict, unsigned(d.lost), d.n, s.verdict,
                 s.lost, s.n);
    if (s.verdict != DXM_E2E_INVALID && d.slot >= 0 && a.messages()[size_t(d.slot)].can_id != s.id)
        fail_msg("%s: slot %d", s.what, d.slot);
    for (int i = 0; i < s.n; ++i) {
        const Reading& r = d.r[size_t(i)];
        const Want& w = s.r[i];
        const bool ok = r.kind == w.kind && r.counter == w.counter && r.nmt == w.nmt && r.code == w.code &&
                        r.error_register == w.error_register &&
                        (w.kind != Reading::JOINT && w.kind != Reading::MOTOR ? true : r.joint == w.joint) &&
                        close_to(r.a, w.a) && close_to(r.b, w.b) && int(r.fault) == w.fault &&
                        (w.kind != Reading::JOINT || (r.flags & r.flags_mask) == w.flags);
        if (!ok)
            fail_msg("%s: reading %d kind %d joint %u a %.17g b %.17g flags 0x%x fault %d counter %d nmt %u code 0x%x",
                     s.what, i, r.kind, unsigned(r.joint), r.a, r.b, unsigned(r.flags & r.flags_mask), int(r.fault),
                     r.counter, unsigned(r.nmt), unsigned(r.code));
    }
}

dexmon::can::Frame frame(const Step& s)
{
    dexmon::can::Frame f;
    f.id = s.id;
    f.is_extended = s.extended;
    f.dlc = s.dlc;
    std::memcpy(f.data, s.data, 8);
    return f;
}

void test_canopen_adapter_frames(void**)
{
    CanopenAdapter a(example());
    Decoded d;
    for (const Step& s : kSteps) {
        a.decode(frame(s), d);
        check_step(s, d, a);
    }
    assert_int_equal(a.emcy_count(2), 2); // joint 3's node
    assert_int_equal(a.last_emcy_code(2), 0x0000);
    assert_int_equal(a.emcy_count(0), 0);
}

// The readings of a SYNC period wait for every TPDO of their group again after reset().
void test_canopen_adapter_reset(void**)
{
    CanopenAdapter a(example());
    Decoded d;
    a.decode(frame(kSteps[0]), d); // SYNC 1
    a.decode(frame(kSteps[1]), d); // TPDO1 joint 3
    a.reset();
    a.decode(frame(kSteps[2]), d); // TPDO3: its TPDO1 was before the reset
    assert_int_equal(d.n, 0);
    a.decode(frame(kSteps[0]), d); // SYNC 1 again is the first SYNC: OK
    assert_int_equal(d.verdict, DXM_E2E_OK);
    assert_int_equal(a.emcy_count(2), 0);
}

void test_canopen_adapter_messages(void**)
{
    const CanopenAdapter a(example());
    struct {
        size_t slot;
        uint32_t id;
        const char* name;
    } const rows[] = {{0, 0x080, "SYNC"},          {1, 0x181, "TPDO1 node 1"},      {2, 0x281, "TPDO2 node 1"},
                      {3, 0x381, "TPDO3 node 1"},  {4, 0x081, "EMCY node 1"},       {5, 0x701, "HEARTBEAT node 1"},
                      {28, 0x386, "TPDO3 node 6"}, {31, 0x190, "TPDO1 node 16"},    {32, 0x290, "TPDO2 node 16"},
                      {33, 0x090, "EMCY node 16"}, {34, 0x710, "HEARTBEAT node 16"}};
    assert_int_equal(a.messages().size(), 35);
    for (const auto& r : rows) {
        assert_int_equal(a.messages()[r.slot].can_id, r.id);
        assert_string_equal(a.messages()[r.slot].name.c_str(), r.name);
    }
    assert_int_equal(a.nodes().size(), kNodeSlots);
    for (int j = 0; j < 6; ++j) {
        assert_int_equal(a.nodes()[size_t(j)].id, j + 1);
        assert_true(a.nodes()[size_t(j)].lost_only_after_heartbeat);
        assert_int_equal(a.nodes()[size_t(j)].lost_after_us, 0);
    }
    assert_int_equal(a.nodes()[kPressureNode].id, 16);
    assert_int_equal(a.nodes()[kPressureNode].lost_after_us, 2500000);
    assert_string_equal(a.nodes()[0].name.c_str(), "joint_1 (node 1)");
    assert_string_equal(emcy_name(0x7305), "incremental sensor 1 fault");
    assert_string_equal(emcy_name(0x2311), "current");
    assert_string_equal(emcy_name(0xFF01), "device specific");
}

// A DCF edited: the text replaced, and the message the adapter must refuse it with.
void test_canopen_adapter_dcf_errors(void**)
{
    struct {
        const char* from;
        const char* to;
        const char* want;
    } const rows[] = {
        {"DefaultValue=0x60640020", "DefaultValue=0x60640021",
         "j1.dcf:344: object 0x1A00 sub 2 maps 33 bits of an object of 32 bits"},
        {"DefaultValue=0x60640020", "DefaultValue=0x70640020", "maps object 0x7064 sub 0, which is not in the file"},
        {"DefaultValue=0x606C0020", "DefaultValue=0x60770010", "no TPDO maps 0x606C velocity actual value"},
        {"NodeID=1", "NodeID=0", "NodeID '0' is not 1..127"},
        {"[608Fsub1]", "[608Fsub7]", "object 0x608F sub 1 (encoder increments, to scale 0x6064) is not in the file"},
        {"DefaultValue=$NODEID+0x280", "DefaultValue=$NODEID+0x180", "TPDO2 node 1: COB-ID 0x181 is also TPDO1 node 1"},
        {"[1A00sub1]", "[1A00sub1", "'[1A00sub1' is not a [section]"},
        {"DataType=0x0004", "DataType=x", "DataType 'x' is not a type"},
    };
    const std::string good = [] {
        std::ifstream in(kDir + "deepsea_drive_j1.dcf");
        return std::string(std::istreambuf_iterator<char>(in), {});
    }();
    char dir[] = "/tmp/canopen_dcf_XXXXXX";
    assert_non_null(mkdtemp(dir));
    const std::string path = std::string(dir) + "/j1.dcf";
    for (const auto& r : rows) {
        std::string text = good;
        const size_t at = text.find(r.from);
        assert_true(at != std::string::npos);
        text.replace(at, std::strlen(r.from), r.to);
        std::ofstream(path) << text;
        CanopenConfig c = example();
        c.joints["joint_1"].file = path;
        try {
            CanopenAdapter a(c);
            fail_msg("%s -> %s: accepted", r.from, r.to);
        } catch (const ConfigError& e) {
            if (!std::strstr(e.what(), r.want)) fail_msg("%s -> %s: '%s'", r.from, r.to, e.what());
        }
    }
    unlink(path.c_str());
    rmdir(dir);
}

const Step& step_named(const char* what)
{
    for (const Step& s : kSteps)
        if (std::strcmp(s.what, what) == 0) return s;
    fail_msg("no step '%s'", what);
    return kSteps[0];
}

// CiA 301: a heartbeat consumer judges a node from its first heartbeat on. Joint 3's PDOs for
// 10 s without a heartbeat: heard, never lost; its first heartbeat at 10 s, then PDOs only: lost
// once bus.node_lost_s (3 s) passed since it. The pressure node: its own 2.5 s.
void test_canopen_adapter_node_lost_after_first_heartbeat(void**)
{
    CanopenAdapter a(example());
    dexmon::state::BusMonitor mon(a, 3000000);
    const Step& pdo = step_named("TPDO1 joint 3, operation enabled: the group waits for TPDO3");
    const Step& hb = step_named("heartbeat OPERATIONAL");
    const Step& env = step_named("pressure TPDO1 123456: waits for the status");
    const int64_t t0 = 1765000000000000;
    auto feed = [&](const Step& s, int64_t t) {
        dexmon::can::Frame f = frame(s);
        f.rx_us = t;
        mon.on_frame(f);
    };
    for (int64_t t = t0; t < t0 + 10000000; t += 2000) feed(pdo, t);
    assert_true(mon.node_heard(2));
    assert_false(mon.node_lost(2, t0 + 10000000));
    feed(hb, t0 + 10000000);
    for (int64_t t = t0 + 10000000; t <= t0 + 13000000; t += 2000) feed(pdo, t);
    assert_false(mon.node_lost(2, t0 + 13000000));
    assert_true(mon.node_lost(2, t0 + 13000001));
    assert_int_equal(mon.node_nmt_state(2), 5);
    dexmon::can::Frame h = frame(hb);
    h.id = 0x710; // the pressure node's heartbeat
    h.rx_us = t0 + 14000000;
    mon.on_frame(h);
    feed(env, t0 + 15000000);
    assert_false(mon.node_lost(kPressureNode, t0 + 16500000));
    assert_true(mon.node_lost(kPressureNode, t0 + 16500001));
}

void test_canopen_adapter_decode_allocates_nothing(void**)
{
    CanopenAdapter a(example());
    Decoded d;
    g_allocs = 0;
    g_counting = true;
    for (int k = 0; k < 100; ++k)
        for (const Step& s : kSteps) a.decode(frame(s), d);
    g_counting = false;
    assert_int_equal(g_allocs, 0);
}

} // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_canopen_adapter_frames),
        cmocka_unit_test(test_canopen_adapter_reset),
        cmocka_unit_test(test_canopen_adapter_messages),
        cmocka_unit_test(test_canopen_adapter_dcf_errors),
        cmocka_unit_test(test_canopen_adapter_node_lost_after_first_heartbeat),
        cmocka_unit_test(test_canopen_adapter_decode_allocates_nothing),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
