// libFuzzer target: arbitrary CAN frame sequences through the protocol codecs (classify,
// unpack, pack, unit helpers), the E2E receiver and dexmond's BusMonitor, each checked
// against a reference model written here from the headers (dxm_frames.h, dxm_e2e.h,
// bus_monitor.hpp). Any mismatch aborts with a message.
//
// Input: records of kRecordBytes bytes (a trailing partial record is ignored):
//   [0] flags: bit0 raw id (else a protocol id picked by byte 1), bit1 seal (recompute the
//       CRC of an 8-byte frame, so the E2E rules past the CRC are reached), bit2 error frame,
//       bit3 extended id (ignored for error frames)
//   [1] [2] id: protocol id dxm_protocol_ids[b1 % 21], or raw (b2 << 8 | b1) & 0x7FF,
//       or for error frames the class bits (b2 << 8 | b1) & CAN_ERR_MASK
//   [3] dlc: low 4 bits, 0..15 (> 8 only reaches the codecs; BusMonitor gets min(dlc, 8))
//   [4..11] data (bytes past the dlc are zeroed, as every FrameSource delivers them)
//   [12] [13] microseconds since the previous frame
#include <linux/can.h>
#include <linux/can/error.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "dexmon/adapter/dexmon_adapter.hpp"
#include "dexmon/state/bus_monitor.hpp"
#include "dxm_e2e.h"
#include "dxm_frames.h"
#include "fuzz_util.hpp"

namespace {

using dexmon::state::BusMonitor;
using dexmon::state::IdCounts;
constexpr int kNumIds = int(DXM_NUM_IDS); // the dexmon protocol's messages
using dexmon::state::kNumNodes;

constexpr size_t kRecordBytes = 14;
constexpr int64_t kNodeLostUs = 3000000;
constexpr int64_t kStartUs = 1702460000000000;

// ---- reference models (from the headers, not from the code under test) ----

struct RefClass {
    dxm_kind_t kind;
    uint8_t index;
};

// doc/PROTOCOL.md ids: SYNC 0x080, JOINT_STATE 0x181..6, JOINT_MOTOR 0x281..6, PRESSURE 0x190,
// HEARTBEAT 0x701..6 and 0x710.
RefClass ref_classify(uint16_t id)
{
    if (id == 0x080) return {DXM_KIND_SYNC, 0};
    if (id == 0x190) return {DXM_KIND_PRESSURE, 16};
    if (id >= 0x181 && id <= 0x186) return {DXM_KIND_JOINT_STATE, uint8_t(id - 0x180)};
    if (id >= 0x281 && id <= 0x286) return {DXM_KIND_JOINT_MOTOR, uint8_t(id - 0x280)};
    if ((id >= 0x701 && id <= 0x706) || id == 0x710) return {DXM_KIND_HEARTBEAT, uint8_t(id - 0x700)};
    return {DXM_KIND_UNKNOWN, 0};
}

uint8_t ref_dlc(dxm_kind_t k)
{
    switch (k) {
    case DXM_KIND_SYNC:
    case DXM_KIND_HEARTBEAT: return 1;
    case DXM_KIND_JOINT_STATE:
    case DXM_KIND_JOINT_MOTOR:
    case DXM_KIND_PRESSURE: return 8;
    default: return 0;
    }
}

bool ref_protected(dxm_kind_t k)
{
    return k == DXM_KIND_JOINT_STATE || k == DXM_KIND_JOINT_MOTOR || k == DXM_KIND_PRESSURE;
}

bool ref_nmt_known(uint8_t s) { return s == 0x00 || s == 0x04 || s == 0x05 || s == 0x7F; }

// CRC-8/SAE-J1850 bit by bit (poly 0x1D, init 0xFF, xorout 0xFF) over id lo, id hi, data[0..6].
uint8_t ref_frame_crc(const dxm_frame_t& f)
{
    uint8_t bytes[9] = {uint8_t(f.id & 0xFF), uint8_t(f.id >> 8)};
    std::memcpy(bytes + 2, f.data, 7);
    uint8_t crc = 0xFF;
    for (uint8_t b : bytes)
        for (int bit = 7; bit >= 0; --bit) {
            const bool top = ((crc >> 7) ^ (b >> bit)) & 1;
            crc = uint8_t((crc << 1) ^ (top ? 0x1D : 0));
        }
    return uint8_t(crc ^ 0xFF);
}

struct RefE2E {
    bool have = false;
    uint8_t last = 0;
};

// dxm_e2e.h rules 1..5.
dxm_e2e_verdict_t ref_e2e(RefE2E& s, const dxm_frame_t& f, uint8_t& lost)
{
    lost = 0;
    if (f.dlc != 8) return DXM_E2E_INVALID;
    if (f.data[7] != ref_frame_crc(f)) return DXM_E2E_WRONG_CRC;
    const uint8_t c = f.data[6] & 0x0F;
    if (c == 15) return DXM_E2E_INVALID;
    if (!s.have) {
        s.have = true;
        s.last = c;
        return DXM_E2E_OK;
    }
    const int delta = (int(c) - int(s.last) + 15) % 15;
    if (delta == 0) return DXM_E2E_REPEATED;
    s.last = c;
    if (delta == 1) return DXM_E2E_OK;
    lost = uint8_t(delta - 1);
    return DXM_E2E_OK_SOME_LOST;
}

int16_t le16(const uint8_t* p) { return int16_t(uint16_t(p[0] | p[1] << 8)); }
uint32_t le32(const uint8_t* p)
{
    return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}

// round half away from zero of value / scale, saturated; NaN -> 0 (dxm_frames.h).
double ref_to_raw(double value, double scale, double lo, double hi)
{
    const double r = value / scale;
    if (std::isnan(r)) return 0;
    const double t = std::round(r);
    return t < lo ? lo : (t > hi ? hi : t);
}

// ---- checks of one frame ----

bool same_frame(const dxm_frame_t& a, const dxm_frame_t& b, int bytes)
{
    return a.id == b.id && a.dlc == b.dlc && std::memcmp(a.data, b.data, size_t(bytes)) == 0;
}

// classify, every unpack (only the matching kind may get past DXM_ERR_ID), the fields against
// a little-endian decode here, and pack(unpack(x)) == x for the frames unpack accepts.
void check_codecs(const dxm_frame_t& f)
{
    const RefClass rc = ref_classify(f.id);
    const dxm_class_t c = dxm_classify(f.id);
    FUZZ_CHECK(c.kind == rc.kind && c.index == rc.index, "classify(0x%03X) = {%d,%u}, want {%d,%u}", f.id, c.kind,
               c.index, rc.kind, rc.index);
    FUZZ_CHECK(dxm_kind_dlc(c.kind) == ref_dlc(rc.kind), "kind_dlc(%d)", c.kind);
    FUZZ_CHECK(dxm_kind_protected(c.kind) == ref_protected(rc.kind), "kind_protected(%d)", c.kind);

    const bool crc_ok = f.dlc == 8 && f.data[7] == ref_frame_crc(f);
    if (f.dlc == 8) {
        FUZZ_CHECK(dxm_frame_crc(&f) == ref_frame_crc(f), "frame_crc 0x%02X want 0x%02X", dxm_frame_crc(&f),
                   ref_frame_crc(f));
        FUZZ_CHECK(dxm_frame_counter(&f) == (f.data[6] & 0x0F), "frame_counter");
    }
    auto expect = [&](dxm_kind_t kind, int rc_unpack) {
        if (rc.kind != kind) {
            FUZZ_CHECK(rc_unpack == DXM_ERR_ID, "unpack kind %d of id 0x%03X gave %d, want ERR_ID", kind, f.id,
                       rc_unpack);
            return false;
        }
        if (f.dlc != ref_dlc(kind)) {
            FUZZ_CHECK(rc_unpack == DXM_ERR_DLC, "unpack id 0x%03X dlc %u gave %d, want ERR_DLC", f.id, f.dlc,
                       rc_unpack);
            return false;
        }
        return true;
    };
    dxm_frame_t out;

    dxm_sync_t sy;
    int r = dxm_unpack_sync(&f, &sy);
    if (expect(DXM_KIND_SYNC, r)) {
        const bool in_range = f.data[0] >= 1 && f.data[0] <= 240;
        FUZZ_CHECK(r == (in_range ? DXM_OK : DXM_ERR_RANGE), "unpack_sync(%u) = %d", f.data[0], r);
        FUZZ_CHECK(sy.counter == f.data[0], "sync counter");
        FUZZ_CHECK(dxm_pack_sync(&sy, &out) == r, "pack_sync rc differs from unpack's");
        if (r == DXM_OK) FUZZ_CHECK(same_frame(out, f, 8), "pack(unpack(x)) != x for SYNC");
    }

    dxm_joint_state_t js;
    r = dxm_unpack_joint_state(&f, &js);
    if (expect(DXM_KIND_JOINT_STATE, r)) {
        FUZZ_CHECK(r == DXM_OK, "unpack_joint_state = %d", r);
        FUZZ_CHECK(js.position_counts == int32_t(le32(f.data)) && js.velocity_e4rad_s == le16(f.data + 4) &&
                       js.counter == (f.data[6] & 0x0F) && js.encoder_fault == bool(f.data[6] & 0x10) &&
                       js.motor_enabled == bool(f.data[6] & 0x20) && js.over_temperature == bool(f.data[6] & 0x40) &&
                       js.limit_switch == bool(f.data[6] & 0x80) && js.crc == f.data[7],
                   "joint_state fields of 0x%03X", f.id);
        const int rp = dxm_pack_joint_state(rc.index, &js, &out);
        FUZZ_CHECK(rp == (js.counter <= 14 ? DXM_OK : DXM_ERR_RANGE), "pack_joint_state = %d", rp);
        if (rp == DXM_OK) {
            FUZZ_CHECK(same_frame(out, f, 7), "pack(unpack(x)) != x for JOINT_STATE 0x%03X", f.id);
            FUZZ_CHECK((out.data[7] == f.data[7]) == crc_ok, "JOINT_STATE repack CRC");
        }
    }

    dxm_joint_motor_t jm;
    r = dxm_unpack_joint_motor(&f, &jm);
    if (expect(DXM_KIND_JOINT_MOTOR, r)) {
        FUZZ_CHECK(r == DXM_OK, "unpack_joint_motor = %d", r);
        FUZZ_CHECK(jm.current_ma == le16(f.data) && jm.speed_e1rad_s == le16(f.data + 2) &&
                       jm.winding_temp_e1c == le16(f.data + 4) && jm.counter == (f.data[6] & 0x0F) &&
                       jm.overcurrent == bool(f.data[6] & 0x10) && jm.driver_fault == bool(f.data[6] & 0x20) &&
                       jm.crc == f.data[7],
                   "joint_motor fields of 0x%03X", f.id);
        const int rp = dxm_pack_joint_motor(rc.index, &jm, &out);
        FUZZ_CHECK(rp == (jm.counter <= 14 ? DXM_OK : DXM_ERR_RANGE), "pack_joint_motor = %d", rp);
        if (rp == DXM_OK) {
            // Bits 54, 55 are unused: pack writes 0 there, so equality needs them 0 in x.
            const bool spare_zero = (f.data[6] & 0xC0) == 0;
            FUZZ_CHECK(same_frame(out, f, 6) && out.data[6] == (f.data[6] & 0x3F),
                       "pack(unpack(x)) != x for JOINT_MOTOR 0x%03X", f.id);
            if (spare_zero) FUZZ_CHECK((out.data[7] == f.data[7]) == crc_ok, "JOINT_MOTOR repack CRC");
        }
    }

    dxm_pressure_t pr;
    r = dxm_unpack_pressure(&f, &pr);
    if (expect(DXM_KIND_PRESSURE, r)) {
        FUZZ_CHECK(r == DXM_OK, "unpack_pressure = %d", r);
        FUZZ_CHECK(pr.pressure_kpa == le32(f.data) && pr.oil_temp_e2c == le16(f.data + 4) &&
                       pr.counter == (f.data[6] & 0x0F) && pr.sensor_fault == bool(f.data[6] & 0x10) &&
                       pr.over_range == bool(f.data[6] & 0x20) && pr.crc == f.data[7],
                   "pressure fields");
        const int rp = dxm_pack_pressure(&pr, &out);
        FUZZ_CHECK(rp == (pr.counter <= 14 ? DXM_OK : DXM_ERR_RANGE), "pack_pressure = %d", rp);
        if (rp == DXM_OK) {
            const bool spare_zero = (f.data[6] & 0xC0) == 0;
            FUZZ_CHECK(same_frame(out, f, 6) && out.data[6] == (f.data[6] & 0x3F), "pack(unpack(x)) != x for PRESSURE");
            if (spare_zero) FUZZ_CHECK((out.data[7] == f.data[7]) == crc_ok, "PRESSURE repack CRC");
        }
    }

    dxm_heartbeat_t hb;
    r = dxm_unpack_heartbeat(&f, &hb);
    if (expect(DXM_KIND_HEARTBEAT, r)) {
        FUZZ_CHECK(r == (ref_nmt_known(f.data[0]) ? DXM_OK : DXM_ERR_RANGE), "unpack_heartbeat = %d", r);
        FUZZ_CHECK(hb.nmt_state == f.data[0], "heartbeat state");
        const int rp = dxm_pack_heartbeat(rc.index, &hb, &out);
        FUZZ_CHECK(rp == r, "pack_heartbeat rc %d, unpack's %d", rp, r);
        if (rp == DXM_OK) FUZZ_CHECK(same_frame(out, f, 8), "pack(unpack(x)) != x for HEARTBEAT");
    }
}

// The unit helpers on the frame's bytes read as a double and as raw integers.
void check_units(const dxm_frame_t& f)
{
    double d;
    std::memcpy(&d, f.data, sizeof d);
    const double scales[] = {DXM_SCALE_POSITION_RAD, DXM_SCALE_VELOCITY_RAD_S, DXM_SCALE_CURRENT_A,
                             DXM_SCALE_OIL_TEMP_C, DXM_SCALE_PRESSURE_PA};
    for (double s : scales) {
        FUZZ_CHECK(dxm_to_i16(d, s) == int16_t(ref_to_raw(d, s, -32768, 32767)), "to_i16(%.17g, %g)", d, s);
        FUZZ_CHECK(dxm_to_i32(d, s) == int32_t(ref_to_raw(d, s, -2147483648.0, 2147483647.0)), "to_i32(%.17g, %g)", d,
                   s);
        FUZZ_CHECK(dxm_to_u32(d, s) == uint32_t(ref_to_raw(d, s, 0, 4294967295.0)), "to_u32(%.17g, %g)", d, s);
    }
    const int32_t c = int32_t(le32(f.data));
    const int16_t v = le16(f.data + 4);
    const uint32_t kpa = le32(f.data + 4);
    FUZZ_CHECK(dxm_rad_to_counts(dxm_counts_to_rad(c)) == c, "counts round trip %d", c);
    FUZZ_CHECK(dxm_rad_s_to_velocity(dxm_velocity_to_rad_s(v)) == v, "velocity round trip %d", v);
    FUZZ_CHECK(dxm_a_to_current(dxm_current_to_a(v)) == v, "current round trip %d", v);
    FUZZ_CHECK(dxm_rad_s_to_motor_speed(dxm_motor_speed_to_rad_s(v)) == v, "motor speed round trip %d", v);
    FUZZ_CHECK(dxm_c_to_winding_temp(dxm_winding_temp_to_c(v)) == v, "winding temp round trip %d", v);
    FUZZ_CHECK(dxm_c_to_oil_temp(dxm_oil_temp_to_c(v)) == v, "oil temp round trip %d", v);
    FUZZ_CHECK(dxm_pa_to_kpa(dxm_kpa_to_pa(kpa)) == kpa, "pressure round trip %u", kpa);
}

// BusMonitor's reference: verdicts per bus_monitor.hpp, counts per slot, node tracking.
struct RefMonitor {
    std::array<RefE2E, kNumIds> e2e{};
    std::array<IdCounts, kNumIds> counts{};
    uint8_t last_sync = 0;
    std::array<int64_t, kNumNodes> last_hb_us{};
    std::array<bool, kNumNodes> hb_seen{};
    std::array<bool, kNumNodes> heard{}; // a first accepted frame of the node (not SYNC)
    std::array<int64_t, kNumNodes> first_us{};
    std::array<int, kNumNodes> nmt{};
    int64_t frames = 0, unknown = 0, errors = 0, overflows = 0;
    bool started = false;
    int64_t start_us = 0;
    RefMonitor() { nmt.fill(-1); }
};

int ref_slot(uint16_t id)
{
    for (int i = 0; i < kNumIds; ++i)
        if (dxm_protocol_ids[i] == id) return i;
    return -1;
}

void tally(IdCounts& c, dxm_e2e_verdict_t v, uint8_t lost)
{
    switch (v) {
    case DXM_E2E_OK: ++c.ok; break;
    case DXM_E2E_OK_SOME_LOST:
        ++c.ok_some_lost;
        c.lost += lost;
        break;
    case DXM_E2E_REPEATED: ++c.repeated; break;
    case DXM_E2E_WRONG_CRC: ++c.wrong_crc; break;
    case DXM_E2E_INVALID: ++c.invalid; break;
    }
}

void check_monitor(BusMonitor& bm, RefMonitor& ref, const dexmon::can::Frame& f)
{
    if (!ref.started) {
        ref.started = true;
        ref.start_us = f.rx_us;
    }
    ++ref.frames;
    const dexmon::adapter::Decoded& ev = bm.on_frame(f);
    FUZZ_CHECK(ev.verdict >= DXM_E2E_OK && ev.verdict <= DXM_E2E_INVALID, "verdict %d", ev.verdict);
    FUZZ_CHECK(int(bm.bus_state()) >= 0 && int(bm.bus_state()) <= 4, "bus state %d", int(bm.bus_state()));
    if (f.is_error) {
        ++ref.errors;
        if ((f.id & CAN_ERR_CRTL) && (f.data[1] & CAN_ERR_CRTL_RX_OVERFLOW)) ++ref.overflows;
        return;
    }
    FUZZ_CHECK(bm.bus_state() != dexmon::state::BusState::UNKNOWN && bm.bus_state() != dexmon::state::BusState::BUS_OFF,
               "a data frame leaves bus state %d", int(bm.bus_state()));
    const int slot = f.is_extended ? -1 : ref_slot(uint16_t(f.id));
    FUZZ_CHECK(dxm_id_slot(uint16_t(f.id)) == ref_slot(uint16_t(f.id)), "dxm_id_slot(0x%X)", f.id);
    FUZZ_CHECK(ev.slot == slot, "message slot of 0x%X: %d, want %d", f.id, ev.slot, slot);
    if (slot < 0) {
        ++ref.unknown;
        return;
    }
    dxm_frame_t df{};
    df.id = uint16_t(f.id);
    df.dlc = f.dlc;
    std::memcpy(df.data, f.data, 8);
    const RefClass rc = ref_classify(df.id);
    // the readings a frame carries when accepted: SYNC, NMT, JOINT, MOTOR, PRESSURE by its kind
    const dexmon::adapter::Reading* r = ev.n > 0 ? &ev.r[0] : nullptr;
    dxm_e2e_verdict_t want = DXM_E2E_INVALID;
    uint8_t lost = 0;
    if (rc.kind == DXM_KIND_SYNC) {
        const uint8_t c = f.data[0];
        if (f.dlc != 1 || c == 0 || c > 240) {
            want = DXM_E2E_INVALID;
        } else if (ref.last_sync == 0) {
            want = DXM_E2E_OK;
        } else {
            const int delta = (int(c) - int(ref.last_sync) + 240) % 240;
            want = delta == 0 ? DXM_E2E_REPEATED : delta == 1 ? DXM_E2E_OK : DXM_E2E_OK_SOME_LOST;
            if (delta > 1) lost = uint8_t(delta - 1);
        }
        if (want == DXM_E2E_OK || want == DXM_E2E_OK_SOME_LOST) ref.last_sync = c;
        if (want == DXM_E2E_OK || want == DXM_E2E_OK_SOME_LOST)
            FUZZ_CHECK(ev.n == 1 && r->kind == dexmon::adapter::Reading::SYNC && r->counter == c, "SYNC reading");
    } else if (rc.kind == DXM_KIND_HEARTBEAT) {
        want = (f.dlc == 1 && ref_nmt_known(f.data[0])) ? DXM_E2E_OK : DXM_E2E_INVALID;
        if (want == DXM_E2E_OK) {
            FUZZ_CHECK(ev.n == 1 && r->kind == dexmon::adapter::Reading::NMT && r->nmt == f.data[0], "NMT reading");
            const int n = rc.index == 16 ? 6 : rc.index - 1;
            ref.hb_seen[size_t(n)] = true;
            ref.last_hb_us[size_t(n)] = f.rx_us;
            ref.nmt[size_t(n)] = f.data[0];
        }
    } else {
        want = ref_e2e(ref.e2e[size_t(slot)], df, lost);
        if (want == DXM_E2E_OK || want == DXM_E2E_OK_SOME_LOST) {
            FUZZ_CHECK(ev.n == 1, "one reading of an accepted 0x%03X", df.id);
            if (rc.kind == DXM_KIND_JOINT_STATE)
                FUZZ_CHECK(r->kind == dexmon::adapter::Reading::JOINT && r->joint == rc.index &&
                               r->a == dxm_counts_to_rad(int32_t(le32(f.data))),
                           "JOINT reading");
            if (rc.kind == DXM_KIND_JOINT_MOTOR)
                FUZZ_CHECK(r->kind == dexmon::adapter::Reading::MOTOR && r->joint == rc.index &&
                               r->a == dxm_current_to_a(int16_t(le16(f.data))),
                           "MOTOR reading");
            if (rc.kind == DXM_KIND_PRESSURE)
                FUZZ_CHECK(r->kind == dexmon::adapter::Reading::PRESSURE && r->a == dxm_kpa_to_pa(le32(f.data)),
                           "PRESSURE reading");
        }
    }
    FUZZ_CHECK(ev.verdict == want && ev.lost == lost, "BusMonitor verdict of 0x%03X: %s lost %u, want %s lost %u",
               df.id, dxm_e2e_verdict_name(ev.verdict), ev.lost, dxm_e2e_verdict_name(want), lost);
    tally(ref.counts[size_t(slot)], want, lost);
    if ((want == DXM_E2E_OK || want == DXM_E2E_OK_SOME_LOST) && rc.kind != DXM_KIND_SYNC) {
        const int n = rc.kind == DXM_KIND_PRESSURE ? 6 : rc.index == 16 ? 6 : rc.index - 1;
        if (!ref.heard[size_t(n)]) ref.first_us[size_t(n)] = f.rx_us;
        ref.heard[size_t(n)] = true;
    }
}

void check_monitor_totals(const BusMonitor& bm, const RefMonitor& ref, int64_t now_us)
{
    FUZZ_CHECK(bm.frames_total() == ref.frames, "frames_total %lld want %lld", (long long)bm.frames_total(),
               (long long)ref.frames);
    FUZZ_CHECK(bm.frames_unknown_id() == ref.unknown, "unknown ids");
    FUZZ_CHECK(bm.error_frames() == ref.errors, "error frames");
    FUZZ_CHECK(bm.controller_overflows() == ref.overflows, "controller overflows");
    int64_t judged = 0, e2e_errors = 0;
    for (int s = 0; s < kNumIds; ++s) {
        const IdCounts& a = bm.counts()[size_t(s)];
        const IdCounts& b = ref.counts[size_t(s)];
        FUZZ_CHECK(a.ok == b.ok && a.ok_some_lost == b.ok_some_lost && a.lost == b.lost && a.repeated == b.repeated &&
                       a.wrong_crc == b.wrong_crc && a.invalid == b.invalid,
                   "counts of id 0x%03X", dxm_protocol_ids[s]);
        judged += a.ok + a.ok_some_lost + a.dropped();
        e2e_errors += a.dropped() + a.lost;
    }
    FUZZ_CHECK(judged + ref.unknown + ref.errors == ref.frames, "verdicts %lld + unknown + errors != frames",
               (long long)judged);
    FUZZ_CHECK(bm.e2e_errors() == e2e_errors, "e2e_errors");
    for (int n = 0; n < kNumNodes; ++n) {
        FUZZ_CHECK(bm.node_nmt_state(n) == ref.nmt[size_t(n)], "nmt of node %u", dxm_node_ids[n]);
        const int64_t at = (ref.hb_seen[size_t(n)] ? ref.last_hb_us[size_t(n)]
                            : ref.heard[size_t(n)] ? ref.first_us[size_t(n)]
                                                   : ref.start_us) +
                           kNodeLostUs;
        FUZZ_CHECK(bm.node_lost_at_us(n) == at, "node_lost_at of node %u", dxm_node_ids[n]);
        FUZZ_CHECK(bm.node_heard(n) == ref.heard[size_t(n)], "node_heard of node %u", dxm_node_ids[n]);
        FUZZ_CHECK(bm.node_lost(n, now_us) == (ref.started && ref.heard[size_t(n)] && now_us > at),
                   "node_lost of node %u", dxm_node_ids[n]);
    }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    static std::array<dxm_e2e_rx_t, 2048> rx; // the codec-level receiver: one state per id
    static std::array<RefE2E, 2048> rx_ref;
    rx.fill(dxm_e2e_rx_t{});
    rx_ref.fill(RefE2E{});
    std::array<int64_t, 5> verdicts{};
    int64_t judged = 0;

    dexmon::adapter::DexmonAdapter bus;
    BusMonitor bm(bus, kNodeLostUs);
    RefMonitor ref;
    int64_t t_us = kStartUs;

    for (size_t off = 0; off + kRecordBytes <= size; off += kRecordBytes) {
        const uint8_t* r = data + off;
        const bool raw_id = r[0] & 1, seal = r[0] & 2, is_error = r[0] & 4, is_ext = (r[0] & 8) && !is_error;
        dxm_frame_t df{};
        df.id = raw_id ? uint16_t((r[2] << 8 | r[1]) & 0x7FF) : dxm_protocol_ids[r[1] % kNumIds];
        df.dlc = r[3] & 0x0F;
        std::memcpy(df.data, r + 4, df.dlc < 8 ? df.dlc : 8);
        if (seal && df.dlc == 8) {
            FUZZ_CHECK(dxm_frame_seal(&df) == DXM_OK, "seal");
            FUZZ_CHECK(df.data[7] == ref_frame_crc(df), "seal wrote 0x%02X", df.data[7]);
        }
        t_us += r[12] | r[13] << 8;

        check_codecs(df);
        check_units(df);

        uint8_t lost = 0xAA, lost_ref = 0;
        const dxm_e2e_verdict_t v = dxm_e2e_check(&rx[df.id], &df, &lost);
        const dxm_e2e_verdict_t v_ref = ref_e2e(rx_ref[df.id], df, lost_ref);
        FUZZ_CHECK(v >= DXM_E2E_OK && v <= DXM_E2E_INVALID, "e2e verdict %d out of range", v);
        FUZZ_CHECK(v == v_ref && lost == lost_ref, "e2e 0x%03X: %s lost %u, want %s lost %u", df.id,
                   dxm_e2e_verdict_name(v), lost, dxm_e2e_verdict_name(v_ref), lost_ref);
        FUZZ_CHECK(rx[df.id].have_last == rx_ref[df.id].have &&
                       (!rx_ref[df.id].have || rx[df.id].last_counter == rx_ref[df.id].last),
                   "e2e state of 0x%03X", df.id);
        FUZZ_CHECK(dxm_e2e_accepted(v) == (v == DXM_E2E_OK || v == DXM_E2E_OK_SOME_LOST), "accepted");
        ++verdicts[size_t(v)];
        ++judged;

        dexmon::can::Frame f;
        f.is_error = is_error;
        f.is_extended = is_ext;
        f.id = is_error ? ((uint32_t(r[2]) << 8 | r[1]) & CAN_ERR_MASK) : is_ext ? (uint32_t(r[2]) << 8 | r[1]) : df.id;
        f.dlc = df.dlc < 8 ? df.dlc : 8;
        std::memcpy(f.data, df.data, f.dlc);
        f.rx_us = t_us;
        check_monitor(bm, ref, f);
    }
    int64_t sum = 0;
    for (int64_t n : verdicts) sum += n;
    FUZZ_CHECK(sum == judged, "verdict counts %lld != frames %lld", (long long)sum, (long long)judged);
    check_monitor_totals(bm, ref, t_us + (size > 0 ? data[0] : 0) * 100000);
    return 0;
}
