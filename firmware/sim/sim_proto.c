/* The three bus protocols: dexmon frames re-encoded as CiA 402 / CiA 404 PDOs, EMCYs and
 * heartbeats, or as the vendor DBC's messages (big-endian, float, multiplexed, extended ids). */
#include "sim_proto.h"

#include <math.h>
#include <string.h>

#define PI 3.14159265358979323846
#define STATION_PRESSURE_NODE 16u

static const char *const proto_names[SIM_PROTO_COUNT] = {"dexmon", "canopen", "vendor"};

int sim_proto_from_name(const char *name)
{
    for (int p = 0; p < SIM_PROTO_COUNT; p++)
        if (name && strcmp(name, proto_names[p]) == 0) return p;
    return -1;
}

const char *sim_proto_name(sim_proto_t proto) { return (unsigned)proto < SIM_PROTO_COUNT ? proto_names[proto] : "?"; }

/* ---- packing helpers ------------------------------------------------------------------ */

static sim_frame_t frame(uint32_t id, uint8_t dlc, int ext)
{
    sim_frame_t f;
    memset(&f, 0, sizeof f);
    f.id = id;
    f.dlc = dlc;
    f.ext = (uint8_t)ext;
    return f;
}

static void put_le(uint8_t *p, uint32_t v, int n)
{
    for (int i = 0; i < n; i++) p[i] = (uint8_t)(v >> (8 * i));
}

static void put_be(uint8_t *p, uint32_t v, int n)
{
    for (int i = 0; i < n; i++) p[i] = (uint8_t)(v >> (8 * (n - 1 - i)));
}

static uint32_t float_bits(float x)
{
    uint32_t u;
    memcpy(&u, &x, sizeof u);
    return u;
}

/* Round half away from zero and saturate to [lo, hi]. */
static int64_t to_int(double x, int64_t lo, int64_t hi)
{
    if (!(x == x)) return 0;
    double r = x < 0 ? ceil(x - 0.5) : floor(x + 0.5);
    return r < (double)lo ? lo : r > (double)hi ? hi : (int64_t)r;
}

/* ---- CANopen --------------------------------------------------------------------------- */

uint32_t sim_co_gear_ratio(int joint_index) { return (uint32_t)sim_actuators[joint_index].ratio; }

uint32_t sim_co_rated_torque_mnm(int joint_index)
{
    /* nominal K_t = τ_mot_max / 10 A (N·m/A = mN·m/mA) times the rated current */
    return (uint32_t)lround(sim_actuators[joint_index].motor_torque_max_nm / 10.0 * SIM_CO_RATED_CURRENT_MA);
}

enum {
    CIA402_NOT_READY = 0,
    CIA402_SWITCH_ON_DISABLED,
    CIA402_READY,
    CIA402_SWITCHED_ON,
    CIA402_ENABLED,
    CIA402_FAULT
};
enum { FAULT_ENCODER = 1, FAULT_OVERCURRENT = 2, FAULT_DRIVER = 4 };

static const struct {
    uint8_t bit;
    uint16_t code;
    uint8_t reg; /* 0x1001 error register bits: 0 generic, 1 current, 5 device profile */
} emcy_faults[] = {
    {FAULT_ENCODER, SIM_CO_EMCY_ENCODER, 0x21},
    {FAULT_OVERCURRENT, SIM_CO_EMCY_OVERCURRENT, 0x03},
    {FAULT_DRIVER, SIM_CO_EMCY_DRIVER, 0x01},
};

static uint8_t error_register(uint8_t faults)
{
    uint8_t reg = 0;
    for (size_t k = 0; k < sizeof emcy_faults / sizeof emcy_faults[0]; k++)
        if (faults & emcy_faults[k].bit) reg |= emcy_faults[k].reg;
    return reg;
}

/* EMCY: error code, error register, manufacturer bytes = joint, SYNC counter, 0, 0, 0. */
static sim_frame_t emcy(int joint, uint16_t code, uint8_t reg, uint8_t sync_counter)
{
    sim_frame_t f = frame(SIM_CO_ID_EMCY + (uint32_t)joint, 8, 0);
    put_le(f.data, code, 2);
    f.data[2] = reg;
    f.data[3] = (uint8_t)joint;
    f.data[4] = sync_counter;
    return f;
}

/* The drive's state for this SYNC: FAULT while a fault flag is on; afterwards, and from
 * power-up, the controller takes it through switch on disabled, ready to switch on and
 * switched on to operation enabled, one state per SYNC. */
static uint8_t cia402_next(uint8_t state, uint8_t faults, int enabled)
{
    if (faults) return CIA402_FAULT;
    if (state == CIA402_FAULT || !enabled) return CIA402_SWITCH_ON_DISABLED;
    return state < CIA402_ENABLED ? (uint8_t)(state + 1) : state;
}

static uint16_t statusword(uint8_t state, const dxm_joint_state_t *js)
{
    static const uint16_t bits[] = {0x0000, 0x0040, 0x0021, 0x0023, 0x0027, 0x0008};
    uint16_t sw = bits[state];
    if (state != CIA402_NOT_READY) sw |= 0x0010; /* voltage enabled */
    sw |= 0x0200;                                /* remote: controlled over the bus */
    if (js->over_temperature) sw |= 0x0080;      /* warning */
    if (js->limit_switch) sw |= 0x0800;          /* internal limit active */
    return sw;
}

/* JOINT_STATE -> EMCY for each new fault, TPDO1 (statusword, position), TPDO3 (velocity),
 * EMCY 0x0000 when the last fault is gone. */
static int co_joint_state(sim_proto_state_t *st, const dxm_frame_t *in, sim_frame_t *out)
{
    dxm_joint_state_t js;
    if (dxm_unpack_joint_state(in, &js)) return 0;
    int j = in->id - DXM_ID_JOINT_STATE_BASE, n = 0;
    uint8_t faults = (uint8_t)((js.encoder_fault ? FAULT_ENCODER : 0) | st->motor_faults[j - 1]);
    uint8_t *was = &st->faults[j - 1];
    for (size_t k = 0; k < sizeof emcy_faults / sizeof emcy_faults[0]; k++)
        if ((faults & emcy_faults[k].bit) && !(*was & emcy_faults[k].bit))
            out[n++] = emcy(j, emcy_faults[k].code, error_register(faults), st->sync_counter);
    if (*was && !faults) out[n++] = emcy(j, SIM_CO_EMCY_RESET, 0, st->sync_counter);
    *was = faults;
    uint8_t *state = &st->cia402[j - 1];
    *state = cia402_next(*state, faults, js.motor_enabled);
    double ratio = sim_co_gear_ratio(j - 1);
    sim_frame_t *t1 = &out[n++];
    *t1 = frame(SIM_CO_ID_TPDO1 + (uint32_t)j, 6, 0);
    put_le(t1->data, statusword(*state, &js), 2);
    put_le(t1->data + 2, (uint32_t)to_int((double)js.position_counts * ratio, INT32_MIN, INT32_MAX), 4);
    sim_frame_t *t3 = &out[n++];
    *t3 = frame(SIM_CO_ID_TPDO3 + (uint32_t)j, 4, 0);
    double inc_s = (double)js.velocity_e4rad_s * DXM_SCALE_VELOCITY_RAD_S * ratio * SIM_CO_ENCODER_INC / (2.0 * PI);
    put_le(t3->data, (uint32_t)to_int(inc_s, INT32_MIN, INT32_MAX), 4);
    return n;
}

/* JOINT_MOTOR -> TPDO2: current and torque in per mille of the rated values. */
static int co_joint_motor(sim_proto_state_t *st, const dxm_frame_t *in, sim_frame_t *out)
{
    dxm_joint_motor_t m;
    if (dxm_unpack_joint_motor(in, &m)) return 0;
    int j = in->id - DXM_ID_JOINT_MOTOR_BASE;
    st->motor_faults[j - 1] = (uint8_t)((m.overcurrent ? FAULT_OVERCURRENT : 0) | (m.driver_fault ? FAULT_DRIVER : 0));
    double kt_nm_a = sim_actuators[j - 1].motor_torque_max_nm / 10.0;
    out[0] = frame(SIM_CO_ID_TPDO2 + (uint32_t)j, 4, 0);
    put_le(out[0].data, (uint32_t)to_int(m.current_ma * 1000.0 / SIM_CO_RATED_CURRENT_MA, INT16_MIN, INT16_MAX), 2);
    double torque_mnm = kt_nm_a * m.current_ma;
    put_le(out[0].data + 2,
           (uint32_t)to_int(torque_mnm * 1000.0 / sim_co_rated_torque_mnm(j - 1), INT16_MIN, INT16_MAX), 2);
    return 1;
}

/* PRESSURE -> TPDO1 (0x9130.1 pressure in 0.01 bar, 0x9130.2 temperature in 0.001 °C) and
 * TPDO2 (0x6150.1/.2 AI status: bit 0 not valid, bit 1 positive, bit 2 negative overload). */
static int co_pressure(const dxm_frame_t *in, sim_frame_t *out)
{
    dxm_pressure_t p;
    if (dxm_unpack_pressure(in, &p)) return 0;
    out[0] = frame(SIM_CO_ID_TPDO1 + STATION_PRESSURE_NODE, 8, 0);
    put_le(out[0].data, p.pressure_kpa, 4); /* 1 kPa = 0.01 bar */
    put_le(out[0].data + 4, (uint32_t)((int32_t)p.oil_temp_e2c * 10), 4);
    uint8_t status = p.sensor_fault ? 0x01 : p.over_range ? (p.pressure_kpa >= 60000 ? 0x02 : 0x04) : 0x00;
    out[1] = frame(SIM_CO_ID_TPDO2 + STATION_PRESSURE_NODE, 2, 0);
    out[1].data[0] = status;
    out[1].data[1] = p.sensor_fault ? 0x01 : 0x00;
    return 2;
}

static int translate_canopen(sim_proto_state_t *st, const dxm_frame_t *in, sim_frame_t *out)
{
    switch (dxm_classify(in->id).kind) {
    case DXM_KIND_SYNC: /* CiA 301 SYNC and heartbeat: as they are */
        st->sync_counter = in->data[0];
        out[0] = sim_frame_from_dxm(in);
        return 1;
    case DXM_KIND_HEARTBEAT: out[0] = sim_frame_from_dxm(in); return 1;
    case DXM_KIND_JOINT_STATE: return co_joint_state(st, in, out);
    case DXM_KIND_JOINT_MOTOR: return co_joint_motor(st, in, out);
    case DXM_KIND_PRESSURE: return co_pressure(in, out);
    default: return 0;
    }
}

/* ---- vendor ------------------------------------------------------------------------------ */

enum { VENDOR_OFF = 0, VENDOR_STANDBY = 1, VENDOR_ACTIVE = 2, VENDOR_FAULT = 3 };

/* JNTn_STATE byte 7 low nibble: XOR of the 15 nibbles before it. */
static uint8_t nibble_xor(const uint8_t *d)
{
    uint8_t x = (uint8_t)(d[7] >> 4);
    for (int i = 0; i < 7; i++) x ^= (uint8_t)((d[i] >> 4) ^ (d[i] & 15));
    return x;
}

/* JOINT_STATE -> JNTn_STATE: angle float32 deg, speed int16 0.002 deg/s, state and flags,
 * rolling counter and nibble checksum, all big-endian. */
static int vendor_joint_state(sim_proto_state_t *st, const dxm_frame_t *in, sim_frame_t *out)
{
    dxm_joint_state_t js;
    if (dxm_unpack_joint_state(in, &js)) return 0;
    int j = in->id - DXM_ID_JOINT_STATE_BASE;
    int drive_fault = st->motor_faults[j - 1] != 0;
    int state = js.encoder_fault || drive_fault ? VENDOR_FAULT : js.motor_enabled ? VENDOR_ACTIVE : VENDOR_STANDBY;
    out[0] = frame(SIM_VENDOR_ID_STATE + (uint32_t)j, 8, 1);
    uint8_t *d = out[0].data;
    put_be(d, float_bits((float)((double)js.position_counts * 360.0 / (double)DXM_ENCODER_COUNTS)), 4);
    double deg_s = (double)js.velocity_e4rad_s * DXM_SCALE_VELOCITY_RAD_S * 180.0 / PI;
    put_be(d + 4, (uint32_t)to_int(deg_s / 0.002, INT16_MIN, INT16_MAX), 2);
    d[6] =
        (uint8_t)(state << 4 | js.encoder_fault << 3 | js.limit_switch << 2 | js.over_temperature << 1 | drive_fault);
    d[7] = (uint8_t)(st->vendor_seq[j - 1] << 4);
    d[7] |= nibble_xor(d);
    st->vendor_seq[j - 1] = (uint8_t)((st->vendor_seq[j - 1] + 1) & 15);
    return 1;
}

/* JOINT_MOTOR -> JNTn_DRIVE (little-endian): current int16 0.5 mA, torque float32 N·m,
 * winding temperature uint8 1 °C offset -50. */
static int vendor_joint_motor(sim_proto_state_t *st, const dxm_frame_t *in, sim_frame_t *out)
{
    dxm_joint_motor_t m;
    if (dxm_unpack_joint_motor(in, &m)) return 0;
    int j = in->id - DXM_ID_JOINT_MOTOR_BASE;
    st->motor_faults[j - 1] = (uint8_t)((m.overcurrent ? FAULT_OVERCURRENT : 0) | (m.driver_fault ? FAULT_DRIVER : 0));
    out[0] = frame(SIM_VENDOR_ID_DRIVE + (uint32_t)j, 7, 0);
    uint8_t *d = out[0].data;
    put_le(d, (uint32_t)to_int(m.current_ma * 2.0, INT16_MIN, INT16_MAX), 2);
    put_le(d + 2, float_bits((float)(sim_actuators[j - 1].motor_torque_max_nm / 10.0 * m.current_ma * 1e-3)), 4);
    d[6] = (uint8_t)to_int(m.winding_temp_e1c * 0.1 + 50.0, 0, 255);
    return 1;
}

/* PRESSURE -> ENV page 1 (absolute pressure, 0.01 bar: gauge = raw 0.01 - 1.01325 bar, and
 * the sensor state) and page 2 (oil temperature in 0.01 K), big-endian. */
static int vendor_pressure(const dxm_frame_t *in, sim_frame_t *out)
{
    dxm_pressure_t p;
    if (dxm_unpack_pressure(in, &p)) return 0;
    out[0] = frame(SIM_VENDOR_ID_ENV, 8, 0);
    out[0].data[0] = 1;
    put_be(out[0].data + 1, (uint32_t)to_int(p.pressure_kpa + 101.325, 0, 0xFFFFFF), 3);
    out[0].data[4] = (uint8_t)((p.sensor_fault ? 2 : p.over_range ? 1 : 0) << 6);
    out[1] = frame(SIM_VENDOR_ID_ENV, 8, 0);
    out[1].data[0] = 2;
    put_be(out[1].data + 1, (uint32_t)to_int(p.oil_temp_e2c + 27315.0, 0, 0xFFFF), 2);
    return 2;
}

/* HEARTBEAT -> ALIVE_n: NMT boot-up, operational, pre-operational, stopped as 0, 1, 2, 3. */
static int vendor_heartbeat(const dxm_frame_t *in, sim_frame_t *out)
{
    dxm_heartbeat_t hb;
    if (dxm_unpack_heartbeat(in, &hb)) return 0;
    out[0] = frame(SIM_VENDOR_ID_ALIVE + (uint32_t)(in->id - DXM_ID_HEARTBEAT_BASE), 1, 1);
    out[0].data[0] = hb.nmt_state == DXM_NMT_BOOTUP        ? 0
                     : hb.nmt_state == DXM_NMT_OPERATIONAL ? 1
                     : hb.nmt_state == DXM_NMT_STOPPED     ? 3
                                                           : 2;
    return 1;
}

static int translate_vendor(sim_proto_state_t *st, const dxm_frame_t *in, sim_frame_t *out)
{
    switch (dxm_classify(in->id).kind) {
    case DXM_KIND_SYNC: out[0] = sim_frame_from_dxm(in); return 1; /* the controller's CYCLE */
    case DXM_KIND_HEARTBEAT: return vendor_heartbeat(in, out);
    case DXM_KIND_JOINT_STATE: return vendor_joint_state(st, in, out);
    case DXM_KIND_JOINT_MOTOR: return vendor_joint_motor(st, in, out);
    case DXM_KIND_PRESSURE: return vendor_pressure(in, out);
    default: return 0;
    }
}

int sim_proto_translate(sim_proto_t proto, sim_proto_state_t *st, const dxm_frame_t *in, sim_frame_t *out)
{
    switch (proto) {
    case SIM_PROTO_CANOPEN: return translate_canopen(st, in, out);
    case SIM_PROTO_VENDOR: return translate_vendor(st, in, out);
    default: out[0] = sim_frame_from_dxm(in); return 1;
    }
}
