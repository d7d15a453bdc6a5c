/* dxm_frames: pack/unpack, CRC and unit helpers of doc/PROTOCOL.md; see dxm_frames.h. */
#include "dxm_frames.h"
#include "dxm_crc8_pow.h"

#include <string.h>

dxm_class_t dxm_classify(uint16_t id)
{
    dxm_class_t c = {DXM_KIND_UNKNOWN, 0};
    if (id == DXM_ID_SYNC) {
        c.kind = DXM_KIND_SYNC;
    } else if (id == DXM_ID_PRESSURE) {
        c.kind = DXM_KIND_PRESSURE;
        c.index = DXM_NODE_PRESSURE;
    } else if (id > DXM_ID_JOINT_STATE_BASE && id <= DXM_ID_JOINT_STATE_BASE + DXM_NUM_JOINTS) {
        c.kind = DXM_KIND_JOINT_STATE;
        c.index = (uint8_t)(id - DXM_ID_JOINT_STATE_BASE);
    } else if (id > DXM_ID_JOINT_MOTOR_BASE && id <= DXM_ID_JOINT_MOTOR_BASE + DXM_NUM_JOINTS) {
        c.kind = DXM_KIND_JOINT_MOTOR;
        c.index = (uint8_t)(id - DXM_ID_JOINT_MOTOR_BASE);
    } else if ((id > DXM_ID_HEARTBEAT_BASE && id <= DXM_ID_HEARTBEAT_BASE + DXM_NUM_JOINTS) ||
               id == DXM_ID_HEARTBEAT_BASE + DXM_NODE_PRESSURE) {
        c.kind = DXM_KIND_HEARTBEAT;
        c.index = (uint8_t)(id - DXM_ID_HEARTBEAT_BASE);
    }
    return c;
}

const uint16_t dxm_protocol_ids[DXM_NUM_IDS] = {0x080, 0x181, 0x182, 0x183, 0x184, 0x185, 0x186,
                                                0x281, 0x282, 0x283, 0x284, 0x285, 0x286, 0x190,
                                                0x701, 0x702, 0x703, 0x704, 0x705, 0x706, 0x710};
const uint8_t dxm_node_ids[DXM_NUM_NODES] = {1, 2, 3, 4, 5, 6, DXM_NODE_PRESSURE};

int dxm_id_slot(uint32_t id)
{
    if (id == DXM_ID_SYNC) return 0;
    if (id > DXM_ID_JOINT_STATE_BASE && id <= DXM_ID_JOINT_STATE_BASE + DXM_NUM_JOINTS)
        return (int)(id - DXM_ID_JOINT_STATE_BASE);
    if (id > DXM_ID_JOINT_MOTOR_BASE && id <= DXM_ID_JOINT_MOTOR_BASE + DXM_NUM_JOINTS)
        return (int)(DXM_NUM_JOINTS + id - DXM_ID_JOINT_MOTOR_BASE);
    if (id == DXM_ID_PRESSURE) return (int)(2 * DXM_NUM_JOINTS + 1);
    if (id > DXM_ID_HEARTBEAT_BASE && id <= DXM_ID_HEARTBEAT_BASE + DXM_NUM_JOINTS)
        return (int)(2 * DXM_NUM_JOINTS + 1 + id - DXM_ID_HEARTBEAT_BASE);
    if (id == DXM_ID_HEARTBEAT_BASE + DXM_NODE_PRESSURE) return (int)(DXM_NUM_IDS - 1);
    return -1;
}

int dxm_node_slot(uint8_t node)
{
    if (node >= 1 && node <= DXM_NUM_JOINTS) return node - 1;
    if (node == DXM_NODE_PRESSURE) return (int)DXM_NUM_JOINTS;
    return -1;
}

uint8_t dxm_kind_dlc(dxm_kind_t kind)
{
    switch (kind) {
    case DXM_KIND_SYNC: return DXM_DLC_SYNC;
    case DXM_KIND_JOINT_STATE:
    case DXM_KIND_JOINT_MOTOR:
    case DXM_KIND_PRESSURE: return DXM_DLC_PROTECTED;
    case DXM_KIND_HEARTBEAT: return DXM_DLC_HEARTBEAT;
    default: return 0;
    }
}

bool dxm_kind_protected(dxm_kind_t kind)
{
    return kind == DXM_KIND_JOINT_STATE || kind == DXM_KIND_JOINT_MOTOR || kind == DXM_KIND_PRESSURE;
}

/* CRC-8/SAE-J1850 (poly 0x1D) a byte at a time: kCrc8Table[i] is i shifted through the
 * polynomial 8 times (the bitwise loop once per byte value; generated, 256 B of flash). */
static const uint8_t kCrc8Table[256] = {
    0x00, 0x1D, 0x3A, 0x27, 0x74, 0x69, 0x4E, 0x53, 0xE8, 0xF5, 0xD2, 0xCF, 0x9C, 0x81, 0xA6, 0xBB, 0xCD, 0xD0, 0xF7,
    0xEA, 0xB9, 0xA4, 0x83, 0x9E, 0x25, 0x38, 0x1F, 0x02, 0x51, 0x4C, 0x6B, 0x76, 0x87, 0x9A, 0xBD, 0xA0, 0xF3, 0xEE,
    0xC9, 0xD4, 0x6F, 0x72, 0x55, 0x48, 0x1B, 0x06, 0x21, 0x3C, 0x4A, 0x57, 0x70, 0x6D, 0x3E, 0x23, 0x04, 0x19, 0xA2,
    0xBF, 0x98, 0x85, 0xD6, 0xCB, 0xEC, 0xF1, 0x13, 0x0E, 0x29, 0x34, 0x67, 0x7A, 0x5D, 0x40, 0xFB, 0xE6, 0xC1, 0xDC,
    0x8F, 0x92, 0xB5, 0xA8, 0xDE, 0xC3, 0xE4, 0xF9, 0xAA, 0xB7, 0x90, 0x8D, 0x36, 0x2B, 0x0C, 0x11, 0x42, 0x5F, 0x78,
    0x65, 0x94, 0x89, 0xAE, 0xB3, 0xE0, 0xFD, 0xDA, 0xC7, 0x7C, 0x61, 0x46, 0x5B, 0x08, 0x15, 0x32, 0x2F, 0x59, 0x44,
    0x63, 0x7E, 0x2D, 0x30, 0x17, 0x0A, 0xB1, 0xAC, 0x8B, 0x96, 0xC5, 0xD8, 0xFF, 0xE2, 0x26, 0x3B, 0x1C, 0x01, 0x52,
    0x4F, 0x68, 0x75, 0xCE, 0xD3, 0xF4, 0xE9, 0xBA, 0xA7, 0x80, 0x9D, 0xEB, 0xF6, 0xD1, 0xCC, 0x9F, 0x82, 0xA5, 0xB8,
    0x03, 0x1E, 0x39, 0x24, 0x77, 0x6A, 0x4D, 0x50, 0xA1, 0xBC, 0x9B, 0x86, 0xD5, 0xC8, 0xEF, 0xF2, 0x49, 0x54, 0x73,
    0x6E, 0x3D, 0x20, 0x07, 0x1A, 0x6C, 0x71, 0x56, 0x4B, 0x18, 0x05, 0x22, 0x3F, 0x84, 0x99, 0xBE, 0xA3, 0xF0, 0xED,
    0xCA, 0xD7, 0x35, 0x28, 0x0F, 0x12, 0x41, 0x5C, 0x7B, 0x66, 0xDD, 0xC0, 0xE7, 0xFA, 0xA9, 0xB4, 0x93, 0x8E, 0xF8,
    0xE5, 0xC2, 0xDF, 0x8C, 0x91, 0xB6, 0xAB, 0x10, 0x0D, 0x2A, 0x37, 0x64, 0x79, 0x5E, 0x43, 0xB2, 0xAF, 0x88, 0x95,
    0xC6, 0xDB, 0xFC, 0xE1, 0x5A, 0x47, 0x60, 0x7D, 0x2E, 0x33, 0x14, 0x09, 0x7F, 0x62, 0x45, 0x58, 0x0B, 0x16, 0x31,
    0x2C, 0x97, 0x8A, 0xAD, 0xB0, 0xE3, 0xFE, 0xD9, 0xC4,
};

static uint8_t crc8_update(uint8_t crc, const uint8_t *data, size_t len)
{
    for (size_t i = 0; i < len; i++) crc = kCrc8Table[crc ^ data[i]];
    return crc;
}

uint8_t dxm_crc8(const uint8_t *data, size_t len) { return (uint8_t)(crc8_update(0xFFu, data, len) ^ 0xFFu); }

/* The CRC over id low, id high, data[0..6] as nine table lookups (dxm_crc8_pow.h): 0x7C is
 * the init 0xFF carried through the nine bytes (kCrc8Pow[7][0xFF]) xor the final 0xFF. The
 * lookups are independent, so they overlap where a byte-at-a-time chain would wait on each. */
uint8_t dxm_frame_crc(const dxm_frame_t *frame)
{
    const uint8_t *d = frame->data;
    return (uint8_t)(0x7Cu ^ kCrc8Pow[7][frame->id & 0xFFu] ^ kCrc8Pow[6][(uint8_t)(frame->id >> 8)] ^
                     kCrc8Pow[5][d[0]] ^ kCrc8Pow[4][d[1]] ^ kCrc8Pow[3][d[2]] ^ kCrc8Pow[2][d[3]] ^ kCrc8Pow[1][d[4]] ^
                     kCrc8Pow[0][d[5]] ^ kCrc8Table[d[6]]);
}

uint8_t dxm_frame_counter(const dxm_frame_t *frame) { return (uint8_t)(frame->data[6] & 0x0Fu); }

int dxm_frame_seal(dxm_frame_t *frame)
{
    if (!frame) return DXM_ERR_NULL;
    if (frame->dlc != DXM_DLC_PROTECTED) return DXM_ERR_DLC;
    frame->data[7] = dxm_frame_crc(frame);
    return DXM_OK;
}

int dxm_frame_set_counter(dxm_frame_t *frame, uint8_t counter)
{
    if (!frame) return DXM_ERR_NULL;
    if (counter > DXM_COUNTER_INVALID) return DXM_ERR_RANGE;
    if (frame->dlc != DXM_DLC_PROTECTED) return DXM_ERR_DLC;
    frame->data[6] = (uint8_t)((frame->data[6] & 0xF0u) | counter);
    return dxm_frame_seal(frame);
}

/* Little-endian field access. */
static void put_u16(uint8_t *p, uint16_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
}
static void put_u32(uint8_t *p, uint32_t v)
{
    put_u16(p, (uint16_t)v);
    put_u16(p + 2, (uint16_t)(v >> 16));
}
static uint16_t get_u16(const uint8_t *p) { return (uint16_t)(p[0] | (p[1] << 8)); }
static uint32_t get_u32(const uint8_t *p) { return (uint32_t)get_u16(p) | ((uint32_t)get_u16(p + 2) << 16); }
/* Two's complement without implementation-defined conversions. */
static int16_t as_i16(uint16_t v) { return v < 0x8000u ? (int16_t)v : (int16_t)(-(int32_t)(0x10000u - v)); }
static int32_t as_i32(uint32_t v) { return v < 0x80000000u ? (int32_t)v : (int32_t)(-(int64_t)(0x100000000ull - v)); }

static void frame_start(dxm_frame_t *out, uint16_t id, uint8_t dlc)
{
    memset(out, 0, sizeof *out);
    out->id = id;
    out->dlc = dlc;
}

/* Byte 6 (counter + four flags) and the CRC of a protected frame. */
static void frame_finish(dxm_frame_t *out, uint8_t counter, bool f4, bool f5, bool f6, bool f7)
{
    out->data[6] = (uint8_t)(counter | (f4 ? 0x10u : 0u) | (f5 ? 0x20u : 0u) | (f6 ? 0x40u : 0u) | (f7 ? 0x80u : 0u));
    out->data[7] = dxm_frame_crc(out);
}

int dxm_pack_sync(const dxm_sync_t *in, dxm_frame_t *out)
{
    if (!in || !out) return DXM_ERR_NULL;
    if (in->counter < 1 || in->counter > DXM_SYNC_COUNTER_MAX) return DXM_ERR_RANGE;
    frame_start(out, DXM_ID_SYNC, DXM_DLC_SYNC);
    out->data[0] = in->counter;
    return DXM_OK;
}

int dxm_pack_joint_state(uint8_t joint, const dxm_joint_state_t *in, dxm_frame_t *out)
{
    if (!in || !out) return DXM_ERR_NULL;
    if (joint < 1 || joint > DXM_NUM_JOINTS) return DXM_ERR_ID;
    if (in->counter > DXM_COUNTER_MAX) return DXM_ERR_RANGE;
    frame_start(out, (uint16_t)(DXM_ID_JOINT_STATE_BASE + joint), DXM_DLC_PROTECTED);
    put_u32(out->data, (uint32_t)in->position_counts);
    put_u16(out->data + 4, (uint16_t)in->velocity_e4rad_s);
    frame_finish(out, in->counter, in->encoder_fault, in->motor_enabled, in->over_temperature, in->limit_switch);
    return DXM_OK;
}

int dxm_pack_joint_motor(uint8_t joint, const dxm_joint_motor_t *in, dxm_frame_t *out)
{
    if (!in || !out) return DXM_ERR_NULL;
    if (joint < 1 || joint > DXM_NUM_JOINTS) return DXM_ERR_ID;
    if (in->counter > DXM_COUNTER_MAX) return DXM_ERR_RANGE;
    frame_start(out, (uint16_t)(DXM_ID_JOINT_MOTOR_BASE + joint), DXM_DLC_PROTECTED);
    put_u16(out->data, (uint16_t)in->current_ma);
    put_u16(out->data + 2, (uint16_t)in->speed_e1rad_s);
    put_u16(out->data + 4, (uint16_t)in->winding_temp_e1c);
    frame_finish(out, in->counter, in->overcurrent, in->driver_fault, false, false);
    return DXM_OK;
}

int dxm_pack_pressure(const dxm_pressure_t *in, dxm_frame_t *out)
{
    if (!in || !out) return DXM_ERR_NULL;
    if (in->counter > DXM_COUNTER_MAX) return DXM_ERR_RANGE;
    frame_start(out, DXM_ID_PRESSURE, DXM_DLC_PROTECTED);
    put_u32(out->data, in->pressure_kpa);
    put_u16(out->data + 4, (uint16_t)in->oil_temp_e2c);
    frame_finish(out, in->counter, in->sensor_fault, in->over_range, false, false);
    return DXM_OK;
}

static bool nmt_known(uint8_t s)
{
    return s == DXM_NMT_BOOTUP || s == DXM_NMT_STOPPED || s == DXM_NMT_OPERATIONAL || s == DXM_NMT_PRE_OPERATIONAL;
}

int dxm_pack_heartbeat(uint8_t node, const dxm_heartbeat_t *in, dxm_frame_t *out)
{
    if (!in || !out) return DXM_ERR_NULL;
    if (!((node >= 1 && node <= DXM_NUM_JOINTS) || node == DXM_NODE_PRESSURE)) return DXM_ERR_ID;
    if (!nmt_known(in->nmt_state)) return DXM_ERR_RANGE;
    frame_start(out, (uint16_t)(DXM_ID_HEARTBEAT_BASE + node), DXM_DLC_HEARTBEAT);
    out->data[0] = in->nmt_state;
    return DXM_OK;
}

static int check_in(const dxm_frame_t *in, const void *out, dxm_kind_t kind)
{
    if (!in || !out) return DXM_ERR_NULL;
    if (dxm_classify(in->id).kind != kind) return DXM_ERR_ID;
    if (in->dlc != dxm_kind_dlc(kind)) return DXM_ERR_DLC;
    return DXM_OK;
}

int dxm_unpack_sync(const dxm_frame_t *in, dxm_sync_t *out)
{
    int rc = check_in(in, out, DXM_KIND_SYNC);
    if (rc) return rc;
    out->counter = in->data[0];
    return (out->counter < 1 || out->counter > DXM_SYNC_COUNTER_MAX) ? DXM_ERR_RANGE : DXM_OK;
}

int dxm_unpack_joint_state(const dxm_frame_t *in, dxm_joint_state_t *out)
{
    int rc = check_in(in, out, DXM_KIND_JOINT_STATE);
    if (rc) return rc;
    out->position_counts = as_i32(get_u32(in->data));
    out->velocity_e4rad_s = as_i16(get_u16(in->data + 4));
    out->counter = dxm_frame_counter(in);
    out->encoder_fault = (in->data[6] & 0x10u) != 0;
    out->motor_enabled = (in->data[6] & 0x20u) != 0;
    out->over_temperature = (in->data[6] & 0x40u) != 0;
    out->limit_switch = (in->data[6] & 0x80u) != 0;
    out->crc = in->data[7];
    return DXM_OK;
}

int dxm_unpack_joint_motor(const dxm_frame_t *in, dxm_joint_motor_t *out)
{
    int rc = check_in(in, out, DXM_KIND_JOINT_MOTOR);
    if (rc) return rc;
    out->current_ma = as_i16(get_u16(in->data));
    out->speed_e1rad_s = as_i16(get_u16(in->data + 2));
    out->winding_temp_e1c = as_i16(get_u16(in->data + 4));
    out->counter = dxm_frame_counter(in);
    out->overcurrent = (in->data[6] & 0x10u) != 0;
    out->driver_fault = (in->data[6] & 0x20u) != 0;
    out->crc = in->data[7];
    return DXM_OK;
}

int dxm_unpack_pressure(const dxm_frame_t *in, dxm_pressure_t *out)
{
    int rc = check_in(in, out, DXM_KIND_PRESSURE);
    if (rc) return rc;
    out->pressure_kpa = get_u32(in->data);
    out->oil_temp_e2c = as_i16(get_u16(in->data + 4));
    out->counter = dxm_frame_counter(in);
    out->sensor_fault = (in->data[6] & 0x10u) != 0;
    out->over_range = (in->data[6] & 0x20u) != 0;
    out->crc = in->data[7];
    return DXM_OK;
}

int dxm_unpack_heartbeat(const dxm_frame_t *in, dxm_heartbeat_t *out)
{
    int rc = check_in(in, out, DXM_KIND_HEARTBEAT);
    if (rc) return rc;
    out->nmt_state = in->data[0];
    return nmt_known(out->nmt_state) ? DXM_OK : DXM_ERR_RANGE;
}

/* round(value / scale) clamped to [lo, hi]; NaN -> 0. */
static double to_raw(double value, double scale, double lo, double hi)
{
    double r = value / scale;
    if (!(r == r)) return 0.0;
    if (r <= lo) return lo;
    if (r >= hi) return hi;
    double t = (double)(int64_t)r; /* truncate toward zero, |r| < 2^32 here */
    double frac = r - t;
    if (frac >= 0.5)
        t += 1.0;
    else if (frac <= -0.5)
        t -= 1.0;
    return t < lo ? lo : (t > hi ? hi : t);
}

int16_t dxm_to_i16(double value, double scale) { return (int16_t)to_raw(value, scale, -32768.0, 32767.0); }
int32_t dxm_to_i32(double value, double scale) { return (int32_t)to_raw(value, scale, -2147483648.0, 2147483647.0); }
uint32_t dxm_to_u32(double value, double scale) { return (uint32_t)to_raw(value, scale, 0.0, 4294967295.0); }

double dxm_counts_to_rad(int32_t counts) { return counts * DXM_SCALE_POSITION_RAD; }
int32_t dxm_rad_to_counts(double rad) { return dxm_to_i32(rad, DXM_SCALE_POSITION_RAD); }
double dxm_velocity_to_rad_s(int16_t raw) { return raw * DXM_SCALE_VELOCITY_RAD_S; }
int16_t dxm_rad_s_to_velocity(double rad_s) { return dxm_to_i16(rad_s, DXM_SCALE_VELOCITY_RAD_S); }
double dxm_current_to_a(int16_t raw) { return raw * DXM_SCALE_CURRENT_A; }
int16_t dxm_a_to_current(double a) { return dxm_to_i16(a, DXM_SCALE_CURRENT_A); }
double dxm_motor_speed_to_rad_s(int16_t raw) { return raw * DXM_SCALE_MOTOR_SPEED_RAD_S; }
int16_t dxm_rad_s_to_motor_speed(double rad_s) { return dxm_to_i16(rad_s, DXM_SCALE_MOTOR_SPEED_RAD_S); }
double dxm_winding_temp_to_c(int16_t raw) { return raw * DXM_SCALE_WINDING_TEMP_C; }
int16_t dxm_c_to_winding_temp(double c) { return dxm_to_i16(c, DXM_SCALE_WINDING_TEMP_C); }
double dxm_oil_temp_to_c(int16_t raw) { return raw * DXM_SCALE_OIL_TEMP_C; }
int16_t dxm_c_to_oil_temp(double c) { return dxm_to_i16(c, DXM_SCALE_OIL_TEMP_C); }
double dxm_kpa_to_pa(uint32_t kpa) { return kpa * DXM_SCALE_PRESSURE_PA; }
uint32_t dxm_pa_to_kpa(double pa) { return dxm_to_u32(pa, DXM_SCALE_PRESSURE_PA); }
