/* Unit test of the DBC input adapter and its signal map (host/src/adapter/dbc_adapter.cpp,
 * dbc_map.cpp) on examples/dbc/vendor_arm.dbc and vendor_arm_map.yaml: a sequence of frames
 * that cantools 45.1.0 encodes from vendor_arm.dbc (Message.encode(..., strict=True); the
 * physical values below are cantools' decoding of those bytes, as hex floats) and a few frames
 * no encoder makes (short, NaN, unknown page), each with its verdict and readings; the table of
 * refused maps with their MAP:LINE messages; no heap allocation in decode(). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cstdint>
extern "C" {
#include <cmocka.h>
}

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <string>
#include <vector>

#include "dexmon/adapter/dbc_adapter.hpp"
#include "dexmon/util/config_error.hpp"

using namespace dexmon;
using namespace dexmon::adapter;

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
void* operator new(size_t n, const std::nothrow_t&) noexcept
{
    if (g_counting) g_allocs = g_allocs + 1;
    return std::malloc(n ? n : 1);
}
void* operator new[](size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, size_t) noexcept { std::free(p); }
void operator delete[](void* p, size_t) noexcept { std::free(p); }

namespace {

const std::string kDbc = DEXMON_SOURCE_DIR "/examples/dbc/vendor_arm.dbc";
const std::string kMap = DEXMON_SOURCE_DIR "/examples/dbc/vendor_arm_map.yaml";
constexpr double kDeg = M_PI / 180;

struct WantReading {
    Reading::Kind kind;
    int joint;
    int counter;
    unsigned flags, mask;
    double a, b, c;
    bool fault;
    int nmt;
};

struct Step {
    const char* what;
    uint32_t id;
    bool extended;
    const char* hex;
    can::FrameFormat format;
    const char* slot; // the message's name, nullptr: no slot
    int node;
    dxm_e2e_verdict_t verdict;
    int lost;
    int n;
    WantReading r[2];
};

constexpr auto C = can::FrameFormat::CLASSIC;
// joint_state_t.FLAG_*: 1 encoder fault, 2 motor enabled, 4 over temperature, 8 limit switch, 32 driver fault
constexpr unsigned kMask = 1 | 2 | 4 | 8 | 32;

// One adapter through these frames in order (the pressure waits for its page 2, the counters count).
const Step kSteps[] = {
    {"CYCLE 7", 0x080, false, "07", C, "CYCLE", -1, DXM_E2E_OK, 0, 1, {{Reading::SYNC, 0, 7, 0, 0, 0, 0, 0, false, 0}}},
    {"CYCLE 7 again", 0x080, false, "07", C, "CYCLE", -1, DXM_E2E_REPEATED, 0, 0, {}},
    {"CYCLE 240: 232 lost",
     0x080,
     false,
     "F0",
     C,
     "CYCLE",
     -1,
     DXM_E2E_OK_SOME_LOST,
     232,
     1,
     {{Reading::SYNC, 0, 240, 0, 0, 0, 0, 0, false, 0}}},
    {"CYCLE 0 (not a counter value)", 0x080, false, "00", C, "CYCLE", -1, DXM_E2E_INVALID, 0, 0, {}},
    {"JNT2_STATE -12.5 deg, -1.234 deg/s, ACTIVE, limit",
     0x1C0A1002,
     true,
     "C1480000FD972490",
     C,
     "JNT2_STATE",
     1,
     DXM_E2E_OK,
     0,
     1,
     {{Reading::JOINT, 2, -1, 2 | 8, kMask, -0x1.9p+3 * kDeg, -0x1.3be76c8b43958p+0 * kDeg, 0, false, 0}}},
    {"JNT2_STATE seq 9 again", 0x1C0A1002, true, "C1480000FD972490", C, "JNT2_STATE", 1, DXM_E2E_REPEATED, 0, 0, {}},
    {"JNT2_STATE 170.25 deg, FAULT, faults",
     0x1C0A1002,
     true,
     "432A400000FA3BA0",
     C,
     "JNT2_STATE",
     1,
     DXM_E2E_OK,
     0,
     1,
     {{Reading::JOINT, 2, -1, 1 | 4 | 32, kMask, 0x1.548p+7 * kDeg, 0x1p-1 * kDeg, 0, false, 0}}},
    {"JNT2_STATE 7 bytes", 0x1C0A1002, true, "432A400000FA3B", C, "JNT2_STATE", 1, DXM_E2E_INVALID, 0, 0, {}},
    {"JNT2_STATE NaN angle", 0x1C0A1002, true, "7FC0000000FA3BB0", C, "JNT2_STATE", 1, DXM_E2E_INVALID, 0, 0, {}},
    {"JNT2_DRIVE -3.2105 A, 63 degC",
     0x4A2,
     false,
     "EBE60000C03F71",
     C,
     "JNT2_DRIVE",
     1,
     DXM_E2E_OK,
     0,
     1,
     {{Reading::MOTOR, 2, -1, 1 | 4 | 32, kMask, -0x1.9af1a9fbe76c9p+1, 0, 63, false, 0}}},
    {"ENV page 1: no temperature yet", 0x5F0, false, "0100893640000000", C, "ENV", 6, DXM_E2E_OK, 0, 0, {}},
    {"ENV page 2: 350.25 bar, OVER_RANGE, 4.5 degC",
     0x5F0,
     false,
     "026C750000000000",
     C,
     "ENV",
     6,
     DXM_E2E_OK,
     0,
     1,
     {{Reading::PRESSURE, 0, -1, 0, 0, 0x1.5e3f2b020c49bp+8 * 1e5, 0x1.2000000000040p+2, 0, true, 0}}},
    {"ENV page 1: raw 101 = -0.00325 bar, OK",
     0x5F0,
     false,
     "0100006500000000",
     C,
     "ENV",
     6,
     DXM_E2E_OK,
     0,
     1,
     {{Reading::PRESSURE, 0, -1, 0, 0, -0x1.a9fbe76c8b400p-9 * 1e5, 0x1.2000000000040p+2, 0, false, 0}}},
    {"ENV page 3 (no such page)", 0x5F0, false, "0300000000000000", C, "ENV", 6, DXM_E2E_INVALID, 0, 0, {}},
    {"ALIVE_3 RUN",
     0x1C0AF003,
     true,
     "01",
     C,
     "ALIVE_3",
     2,
     DXM_E2E_OK,
     0,
     1,
     {{Reading::NMT, 0, -1, 0, 0, 0, 0, 0, false, 5}}},
    {"ALIVE_16 HALT",
     0x1C0AF010,
     true,
     "03",
     C,
     "ALIVE_16",
     6,
     DXM_E2E_OK,
     0,
     1,
     {{Reading::NMT, 0, -1, 0, 0, 0, 0, 0, false, 4}}},
    {"ALIVE_3 7 (no state)", 0x1C0AF003, true, "07", C, "ALIVE_3", 2, DXM_E2E_INVALID, 0, 0, {}},
    {"0x123: no message", 0x123, false, "00", C, nullptr, -1, DXM_E2E_INVALID, 0, 0, {}},
    {"CYCLE's id as 29 bits", 0x080, true, "08", C, nullptr, -1, DXM_E2E_INVALID, 0, 0, {}},
    {"JNT2_DRIVE remote", 0x4A2, false, "", can::FrameFormat::REMOTE, nullptr, -1, DXM_E2E_INVALID, 0, 0, {}},
};

can::Frame frame_of(const Step& s)
{
    can::Frame f;
    f.id = s.id;
    f.is_extended = s.extended;
    f.format = s.format;
    for (size_t i = 0; s.hex[2 * i]; ++i) {
        unsigned v = 0;
        std::sscanf(s.hex + 2 * i, "%2x", &v);
        f.data[i] = uint8_t(v);
        f.dlc = uint8_t(i + 1);
    }
    return f;
}

bool same(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0 || (a == 0 && b == 0); }

void check_reading(const Step& s, const Reading& r, const WantReading& w)
{
    if (r.kind != w.kind || r.joint != w.joint || r.counter != w.counter || r.flags != w.flags ||
        r.flags_mask != w.mask || !same(r.a, w.a) || !same(r.b, w.b) || !same(r.c, w.c) || r.fault != w.fault ||
        r.nmt != w.nmt)
        fail_msg("%s: reading kind %d joint %d counter %d flags %u/%u a %a b %a c %a fault %d nmt %d; want kind %d "
                 "joint %d counter %d flags %u/%u a %a b %a c %a fault %d nmt %d",
                 s.what, r.kind, r.joint, r.counter, r.flags, r.flags_mask, r.a, r.b, r.c, r.fault, r.nmt, w.kind,
                 w.joint, w.counter, w.flags, w.mask, w.a, w.b, w.c, w.fault, w.nmt);
}

void test_dbc_adapter_frames(void** state)
{
    (void)state;
    std::unique_ptr<Adapter> a = make_dbc_adapter(kDbc, kMap);
    assert_string_equal(a->name(), "dbc");
    assert_int_equal(a->messages().size(), 21);
    assert_int_equal(a->nodes().size(), kNodeSlots);
    assert_int_equal(a->nodes()[kPressureNode].id, 16);
    assert_string_equal(a->nodes()[1].name.c_str(), "JNT2");
    Decoded d;
    for (const Step& s : kSteps) {
        a->decode(frame_of(s), d);
        const std::string slot = d.slot < 0 ? "(none)" : a->messages()[size_t(d.slot)].name;
        if (slot != (s.slot ? s.slot : "(none)") || d.node != s.node || d.verdict != s.verdict || d.lost != s.lost ||
            d.n != s.n)
            fail_msg("%s: slot %s node %d verdict %d lost %d readings %d; want %s %d %d %d %d", s.what, slot.c_str(),
                     d.node, d.verdict, d.lost, d.n, s.slot ? s.slot : "(none)", s.node, s.verdict, s.lost, s.n);
        for (int i = 0; i < s.n; ++i) check_reading(s, d.r[size_t(i)], s.r[i]);
    }
}

// The periods: the DBC's GenMsgCycleTime of each message (the map gives none).
void test_dbc_adapter_periods(void** state)
{
    (void)state;
    DbcDatabase db = read_dbc(kDbc);
    SignalMap map = read_signal_map(db, kMap);
    DbcAdapter a(std::move(db), std::move(map));
    const std::pair<const char*, int64_t> want[] = {
        {"CYCLE", 2000}, {"JNT1_STATE", 2000}, {"JNT6_DRIVE", 20000}, {"ENV", 20000}, {"ALIVE_16", 1000000}};
    for (const auto& w : want) {
        bool found = false;
        for (size_t i = 0; i < a.messages().size(); ++i)
            if (a.messages()[i].name == w.first) {
                assert_int_equal(a.period_us(int(i)), w.second);
                found = true;
            }
        assert_true(found);
    }
}

// A map of the six joints, one line each (line 2 .. 7), and the pressure (line 8).
const char* const kBaseLines[] = {
    "joints:",
    "  - {joint: 1, position: JNT1_STATE.angle, velocity: JNT1_STATE.speed}",
    "  - {joint: 2, position: JNT2_STATE.angle, velocity: JNT2_STATE.speed}",
    "  - {joint: 3, position: JNT3_STATE.angle, velocity: JNT3_STATE.speed}",
    "  - {joint: 4, position: JNT4_STATE.angle, velocity: JNT4_STATE.speed}",
    "  - {joint: 5, position: JNT5_STATE.angle, velocity: JNT5_STATE.speed}",
    "  - {joint: 6, position: JNT6_STATE.angle, velocity: JNT6_STATE.speed}",
    "pressure: {pressure: ENV.pressure, temperature: ENV.oil_temp}",
};

struct MapCase {
    int line;         // the base line replaced (1-based), 0: none
    const char* text; // its replacement, or a line added at the end
    const char* want; // the message after the file's name
};

const MapCase kMapErrors[] = {
    {2, "  - {joint: 1, position: JNT1_STATE.angel, velocity: JNT1_STATE.speed}",
     ":2: joints[0].position: JNT1_STATE.angel: message JNT1_STATE has no signal angel"},
    {2, "  - {joint: 1, position: JNT9_STATE.angle, velocity: JNT1_STATE.speed}",
     ":2: joints[0].position: JNT9_STATE.angle: the DBC " DEXMON_SOURCE_DIR
     "/examples/dbc/vendor_arm.dbc has no message JNT9_STATE"},
    {2, "  - {joint: 1, position: {signal: JNT1_STATE.angle, unit: rad}, velocity: JNT1_STATE.speed}",
     ":2: joints[0].position.unit: unit rad, but the DBC's signal JNT1_STATE.angle is in deg"},
    {2, "  - {joint: 1, position: JNT1_STATE.angle, velocity: {signal: JNT1_STATE.speed, unit: A}}",
     ":2: joints[0].velocity.unit: not a unit of an angular velocity (rad/s, deg/s, \xc2\xb0/s, rev/s, rpm, "
     "counts/s)"},
    {2, "  - {joint: 1, position: JNT1_STATE.angle, velocity: JNT1_STATE.speed, current: JNT1_STATE.seq}",
     ":2: joints[0].current: the DBC gives signal seq the unit \"\": give unit: (A, mA)"},
    {2, "  - {joint: 1, position: {signal: JNT1_STATE.seq, unit: counts}, velocity: JNT1_STATE.speed}",
     ":2: joints[0].position.counts_per_rev: missing: unit counts needs the counts per revolution"},
    {2, "  - {joint: 1, posit: JNT1_STATE.angle, velocity: JNT1_STATE.speed}",
     ":2: joints[0].posit: unknown key (known: current, driver_fault, encoder_fault, heartbeat, joint, "
     "limit_switch, motor_enabled, motor_speed, node_id, over_temperature, overcurrent, position, velocity, "
     "winding_temperature)"},
    {2, "  - {joint: 1, position: JNT1_STATE.angle}", ":2: joints[0].velocity: missing"},
    {3, "  - {joint: 1, position: JNT2_STATE.angle, velocity: JNT2_STATE.speed}",
     ":3: joints[1].joint: joint 1 again (line 2)"},
    {2, "  - {joint: 7, position: JNT1_STATE.angle, velocity: JNT1_STATE.speed}",
     ":2: joints[0].joint: 7 is outside 1..6"},
    {2,
     "  - {joint: 1, position: JNT1_STATE.angle, velocity: JNT1_STATE.speed, motor_enabled: {signal: "
     "JNT1_STATE.drive_state, when: [RUNNING]}}",
     ":2: joints[0].motor_enabled.when[0]: signal drive_state has no value named RUNNING (OFF, STANDBY, ACTIVE, "
     "FAULT)"},
    {2, "  - {joint: 1, position: JNT1_STATE.angle, velocity: JNT1_STATE.speed, encoder_fault: JNT1_STATE.speed}",
     ":2: joints[0].encoder_fault: JNT1_STATE.speed is a float or scaled: a flag or state is an unscaled integer "
     "signal"},
    {2,
     "  - {joint: 1, position: JNT1_STATE.angle, velocity: JNT1_STATE.speed, heartbeat: {signal: "
     "ALIVE_1.node_state, states: {RUN: running}}}",
     ":2: joints[0].heartbeat.states.RUN: not an NMT state (boot-up, stopped, operational, pre-operational)"},
    {8, "pressure: {pressure: ENV.oil_temp, temperature: ENV.oil_temp}",
     ":8: pressure.pressure: the DBC gives signal oil_temp the unit \"degC\": give unit: (Pa, kPa, MPa, mbar, bar, "
     "msw)"},
    {8, "pressure: {pressure: ENV.pressure}", ":8: pressure.temperature: missing"},
    {0, "sync: {message: CYCLE, counter: cycle}", ":9: sync.counter: message CYCLE has no signal cycle"},
    {0, "counters: [ENV.sensor_state]",
     ":9: counters[0]: a rolling counter is an unsigned, unmultiplexed signal of at most "
     "16 bits"},
    {0, "counterz: []", ":9: counterz: unknown key (known: counters, joints, pressure, sync)"},
    {0, "sync: {message: [CYCLE]}", ":9: sync.message: a message name is expected"},
    {0, "sync: {message: CYCLE",
     /* yaml-cpp marks the end of the text */ ":10: YAML syntax: end of map flow not found"},
};

std::string map_text(const MapCase& c)
{
    std::string s;
    for (size_t i = 0; i < sizeof kBaseLines / sizeof *kBaseLines; ++i)
        s += std::string(c.line == int(i + 1) ? c.text : kBaseLines[i]) + "\n";
    if (c.line == 0) s += std::string(c.text) + "\n";
    return s;
}

void test_dbc_adapter_map_errors(void** state)
{
    (void)state;
    const DbcDatabase db = read_dbc(kDbc);
    (void)parse_signal_map(db, map_text({1, kBaseLines[0], ""}), "m.yaml"); // the base map is good
    for (const MapCase& c : kMapErrors) {
        try {
            (void)parse_signal_map(db, map_text(c), "m.yaml");
            fail_msg("accepted: %s", c.text);
        } catch (const ConfigError& e) {
            const std::string want = std::string("m.yaml") + c.want;
            if (want != e.what()) fail_msg("%s:\n  got  %s\n  want %s", c.text, e.what(), want.c_str());
        }
    }
}

// The DBC's own errors (the reader's, dbc.hpp) and the adapter's: FILE:LINE at start.
void test_dbc_adapter_start_errors(void** state)
{
    (void)state;
    const char* const overlap = "BO_ 256 Drive: 2 Ecu\n SG_ A : 0|12@1+ (1,0) [0|0] \"\" X\n"
                                " SG_ B : 8|8@1+ (1,0) [0|0] \"\" X\n";
    const char* const past = "BO_ 256 Drive: 2 Ecu\n SG_ A : 8|16@1+ (1,0) [0|0] \"\" X\n";
    for (const char* text : {overlap, past}) {
        try {
            (void)parse_dbc(text, "arm.dbc");
            fail_msg("accepted: %s", text);
        } catch (const ConfigError& e) {
            if (std::strncmp(e.what(), text == overlap ? "arm.dbc:3: " : "arm.dbc:2: ", 11) != 0)
                fail_msg("%s", e.what());
        }
    }
    // one message with every joint's position and current: 12 readings a frame
    std::string dbc = "BO_ 256 ALL: 8 Ecu\n SG_ v : 0|8@1+ (1,0) [0|0] \"\" X\n";
    for (int j = 1; j <= 6; ++j)
        dbc += " SG_ p" + std::to_string(j) + " : " + std::to_string(4 + 4 * j) + "|4@1+ (1,0) [0|0] \"deg\" X\n";
    for (int j = 1; j <= 6; ++j)
        dbc += " SG_ c" + std::to_string(j) + " : " + std::to_string(28 + 4 * j) + "|4@1+ (1,0) [0|0] \"A\" X\n";
    dbc += "BO_ 257 ENV: 2 Ecu\n SG_ p : 0|8@1+ (1,0) [0|0] \"bar\" X\n SG_ t : 8|8@1+ (1,0) [0|0] \"K\" X\n";
    std::string map = "joints:\n";
    for (int j = 1; j <= 6; ++j)
        map += "  - {joint: " + std::to_string(j) + ", position: ALL.p" + std::to_string(j) +
               ", velocity: {signal: ALL.v, unit: rad/s}, current: ALL.c" + std::to_string(j) + "}\n";
    map += "pressure: {pressure: ENV.p, temperature: ENV.t}\n";
    DbcDatabase db = parse_dbc(dbc, "all.dbc");
    SignalMap m = parse_signal_map(db, map, "all.yaml");
    try {
        DbcAdapter a(std::move(db), std::move(m));
        fail_msg("accepted 12 readings a frame");
    } catch (const ConfigError& e) {
        assert_string_equal(e.what(), "all.yaml:2: message ALL would carry 12 readings; a frame holds at most 8");
    }
    try {
        (void)make_dbc_adapter(kDbc, "/nonexistent/map.yaml");
        fail_msg("accepted a missing map");
    } catch (const ConfigError& e) {
        assert_true(std::strncmp(e.what(), "/nonexistent/map.yaml: ", 23) == 0);
    }
}

void test_dbc_adapter_decode_allocates_nothing(void** state)
{
    (void)state;
    std::unique_ptr<Adapter> a = make_dbc_adapter(kDbc, kMap);
    std::vector<can::Frame> frames;
    for (const Step& s : kSteps) frames.push_back(frame_of(s));
    Decoded d;
    g_allocs = 0;
    g_counting = true;
    for (int k = 0; k < 100; ++k)
        for (const can::Frame& f : frames) a->decode(f, d);
    a->reset();
    g_counting = false;
    assert_int_equal(g_allocs, 0);
}

} // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_dbc_adapter_frames),
        cmocka_unit_test(test_dbc_adapter_periods),
        cmocka_unit_test(test_dbc_adapter_map_errors),
        cmocka_unit_test(test_dbc_adapter_start_errors),
        cmocka_unit_test(test_dbc_adapter_decode_allocates_nothing),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
