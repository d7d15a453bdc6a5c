/* dxm_frames: pure pack/unpack of the arm's CAN frames (doc/PROTOCOL.md), CRC-8/SAE-J1850
 * with the data id, frame classification and physical-unit helpers. No heap, no I/O.
 *
 * Worked example frames (candump notation, id#data), each one a test case:
 *   080#01                 SYNC, counter 1
 *   181#00000400393023C9   JOINT_STATE joint 1: position 262144 counts (= pi/2 rad),
 *                          velocity 12345 (= 1.2345 rad/s), counter 3, motor_enabled,
 *                          CRC 0xC9 over 81 01 00 00 04 00 39 30 23
 *   281#D2047B00C501055B   JOINT_MOTOR joint 1: 1234 mA, 123 (= 12.3 rad/s at the motor),
 *                          453 (= 45.3 degC), counter 5, no fault bits, CRC 0x5B
 *   190#A0860100F811076F   PRESSURE: 100000 kPa (= 100 MPa), 4600 (= 46.00 degC), counter 7
 *   701#05                 HEARTBEAT node 1, NMT operational
 *
 * Bit layout of the three protected frames: byte 6 bits 0..3 = alive counter (0..14),
 * bits 4..7 = flags (bit 52, 53, 54, 55 of the frame), byte 7 = CRC. Multi-byte fields are
 * little-endian. pack_* write the counter given in the struct and compute the CRC;
 * unpack_* check id and DLC only (the CRC and counter are judged by dxm_e2e). */
#ifndef DXM_FRAMES_H
#define DXM_FRAMES_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Every function returning int returns 0 or one of these. */
typedef enum {
    DXM_OK = 0,
    DXM_ERR_NULL = -1,   /* a pointer argument is NULL */
    DXM_ERR_ID = -2,     /* CAN id is not of the kind asked for, or joint/node index out of range */
    DXM_ERR_DLC = -3,    /* frame length differs from the kind's DLC */
    DXM_ERR_RANGE = -4,  /* a field outside its range: alive counter > 14, SYNC counter 0 or
                            > 240, unknown NMT state */
    DXM_ERR_HAL = -5,    /* a HAL call failed (node code; see dxm_hal.h) */
    DXM_ERR_CONFIG = -6, /* invalid node configuration (node code) */
    DXM_ERR_STATE = -7   /* call not allowed in the node's current state (node code) */
} dxm_err_t;

typedef struct {
    uint16_t id;     /* 11-bit identifier */
    uint8_t dlc;     /* 0..8 */
    uint8_t data[8]; /* bytes past dlc are zero after pack */
} dxm_frame_t;

/* Identifiers and sizes (doc/PROTOCOL.md "Frames"). */
#define DXM_ID_SYNC 0x080u
#define DXM_ID_JOINT_STATE_BASE 0x180u /* + joint 1..6 */
#define DXM_ID_JOINT_MOTOR_BASE 0x280u /* + joint 1..6 */
#define DXM_ID_PRESSURE 0x190u
#define DXM_ID_HEARTBEAT_BASE 0x700u /* + node id */
#define DXM_NUM_JOINTS 6u
#define DXM_NODE_PRESSURE 0x10u
#define DXM_DLC_SYNC 1u
#define DXM_DLC_PROTECTED 8u /* JOINT_STATE, JOINT_MOTOR, PRESSURE */
#define DXM_DLC_HEARTBEAT 1u
#define DXM_SYNC_COUNTER_MAX 240u /* SYNC counter runs 1..240 */
#define DXM_COUNTER_MAX 14u       /* alive counter runs 0..14; 15 is invalid */
#define DXM_COUNTER_INVALID 15u
#define DXM_SYNC_PERIOD_US 2000u
#define DXM_MOTOR_EVERY_N_SYNC 10u
#define DXM_PRESSURE_PERIOD_US 20000u
#define DXM_HEARTBEAT_PERIOD_US 1000000u
#define DXM_ENCODER_BITS 20u
#define DXM_ENCODER_COUNTS (1ul << DXM_ENCODER_BITS) /* counts per joint turn */

/* CiA 301 NMT states as sent in HEARTBEAT. */
typedef enum {
    DXM_NMT_BOOTUP = 0x00,
    DXM_NMT_STOPPED = 0x04,
    DXM_NMT_OPERATIONAL = 0x05,
    DXM_NMT_PRE_OPERATIONAL = 0x7F
} dxm_nmt_state_t;

typedef enum {
    DXM_KIND_UNKNOWN = 0,
    DXM_KIND_SYNC,
    DXM_KIND_JOINT_STATE,
    DXM_KIND_JOINT_MOTOR,
    DXM_KIND_PRESSURE,
    DXM_KIND_HEARTBEAT
} dxm_kind_t;

typedef struct {
    dxm_kind_t kind;
    uint8_t index; /* JOINT_STATE/MOTOR: joint 1..6; HEARTBEAT: node id 1..6 or 16;
                      PRESSURE: 16 (its node); SYNC, UNKNOWN: 0 */
} dxm_class_t;

/* What an id is: 0x183 -> {JOINT_STATE, 3}; 0x710 -> {HEARTBEAT, 16}; 0x707 -> UNKNOWN. */
dxm_class_t dxm_classify(uint16_t id);
/* The protocol's ids in the order a monitor counts them (monitor_status_t.can_id[]): SYNC,
 * JOINT_STATE 1..6, JOINT_MOTOR 1..6, PRESSURE, HEARTBEAT of nodes 1..6 and 16; and its nodes,
 * joints 1..6 then the pressure node. dxm_id_slot(0x190) = 13, dxm_node_slot(16) = 6; -1 for
 * an id or node outside the protocol. */
#define DXM_NUM_IDS 21u
#define DXM_NUM_NODES 7u
extern const uint16_t dxm_protocol_ids[DXM_NUM_IDS];
extern const uint8_t dxm_node_ids[DXM_NUM_NODES];
int dxm_id_slot(uint32_t id);
int dxm_node_slot(uint8_t node);

/* DLC of a kind (8, 1, ...); 0 for UNKNOWN. */
uint8_t dxm_kind_dlc(dxm_kind_t kind);
/* True for JOINT_STATE, JOINT_MOTOR and PRESSURE (counter + CRC). */
bool dxm_kind_protected(dxm_kind_t kind);

/* Raw-unit structs: the integers on the wire. */
typedef struct {
    uint8_t counter; /* 1..240 */
} dxm_sync_t;

typedef struct {
    int32_t position_counts;  /* 2*pi/2^20 rad per count, multi-turn */
    int16_t velocity_e4rad_s; /* 1e-4 rad/s */
    uint8_t counter;          /* 0..14 */
    bool encoder_fault;
    bool motor_enabled;
    bool over_temperature;
    bool limit_switch;
    uint8_t crc; /* filled by pack and unpack; ignored as input */
} dxm_joint_state_t;

typedef struct {
    int16_t current_ma;       /* 1e-3 A */
    int16_t speed_e1rad_s;    /* 0.1 rad/s at the motor shaft */
    int16_t winding_temp_e1c; /* 0.1 degC */
    uint8_t counter;          /* 0..14 */
    bool overcurrent;
    bool driver_fault;
    uint8_t crc;
} dxm_joint_motor_t;

typedef struct {
    uint32_t pressure_kpa; /* gauge, 1 kPa */
    int16_t oil_temp_e2c;  /* 0.01 degC */
    uint8_t counter;       /* 0..14 */
    bool sensor_fault;
    bool over_range;
    uint8_t crc;
} dxm_pressure_t;

typedef struct {
    uint8_t nmt_state; /* a dxm_nmt_state_t value */
} dxm_heartbeat_t;

/* CRC-8/SAE-J1850 (poly 0x1D, init 0xFF, xorout 0xFF, not reflected) of len bytes:
 * dxm_crc8("123456789", 9) == 0x4B. */
uint8_t dxm_crc8(const uint8_t *data, size_t len);
/* The frame CRC: over id low byte, id high byte, data[0..6]. */
uint8_t dxm_frame_crc(const dxm_frame_t *frame);
/* Alive counter of a protected frame (byte 6, bits 0..3). */
uint8_t dxm_frame_counter(const dxm_frame_t *frame);
/* Rewrite the counter (0..15, so a fault injector can send 15) and recompute the CRC of a
 * packed 8-byte frame. DXM_ERR_RANGE if counter > 15, DXM_ERR_DLC if dlc != 8. */
int dxm_frame_set_counter(dxm_frame_t *frame, uint8_t counter);
/* Recompute byte 7 (CRC) of a packed 8-byte frame, e.g. after editing a field. */
int dxm_frame_seal(dxm_frame_t *frame);

/* Pack: 0, DXM_ERR_NULL, DXM_ERR_ID (joint not 1..6, node not 1..6/16) or DXM_ERR_RANGE. */
int dxm_pack_sync(const dxm_sync_t *in, dxm_frame_t *out);
int dxm_pack_joint_state(uint8_t joint, const dxm_joint_state_t *in, dxm_frame_t *out);
int dxm_pack_joint_motor(uint8_t joint, const dxm_joint_motor_t *in, dxm_frame_t *out);
int dxm_pack_pressure(const dxm_pressure_t *in, dxm_frame_t *out);
int dxm_pack_heartbeat(uint8_t node, const dxm_heartbeat_t *in, dxm_frame_t *out);

/* Unpack: 0, DXM_ERR_NULL, DXM_ERR_ID (id of another kind), DXM_ERR_DLC; SYNC also
 * DXM_ERR_RANGE for counter 0 or > 240, HEARTBEAT for an unknown NMT state (out is still
 * filled). Protected frames: counter and crc are copied out unjudged (see dxm_e2e.h). */
int dxm_unpack_sync(const dxm_frame_t *in, dxm_sync_t *out);
int dxm_unpack_joint_state(const dxm_frame_t *in, dxm_joint_state_t *out);
int dxm_unpack_joint_motor(const dxm_frame_t *in, dxm_joint_motor_t *out);
int dxm_unpack_pressure(const dxm_frame_t *in, dxm_pressure_t *out);
int dxm_unpack_heartbeat(const dxm_frame_t *in, dxm_heartbeat_t *out);

/* Physical units <-> raw. To-raw conversions round to nearest (half away from zero) and
 * saturate at the field's limits (NaN gives 0). */
#define DXM_SCALE_POSITION_RAD (6.283185307179586476925 / 1048576.0) /* 2*pi/2^20 */
#define DXM_SCALE_VELOCITY_RAD_S 1e-4
#define DXM_SCALE_CURRENT_A 1e-3
#define DXM_SCALE_MOTOR_SPEED_RAD_S 0.1
#define DXM_SCALE_WINDING_TEMP_C 0.1
#define DXM_SCALE_OIL_TEMP_C 0.01
#define DXM_SCALE_PRESSURE_PA 1000.0 /* 1 kPa */

double dxm_counts_to_rad(int32_t counts);
int32_t dxm_rad_to_counts(double rad);
double dxm_velocity_to_rad_s(int16_t raw);
int16_t dxm_rad_s_to_velocity(double rad_s);
double dxm_current_to_a(int16_t raw);
int16_t dxm_a_to_current(double a);
double dxm_motor_speed_to_rad_s(int16_t raw);
int16_t dxm_rad_s_to_motor_speed(double rad_s);
double dxm_winding_temp_to_c(int16_t raw);
int16_t dxm_c_to_winding_temp(double c);
double dxm_oil_temp_to_c(int16_t raw);
int16_t dxm_c_to_oil_temp(double c);
double dxm_kpa_to_pa(uint32_t kpa);
uint32_t dxm_pa_to_kpa(double pa);
/* Generic forms: raw = round(value / scale), saturated. */
int16_t dxm_to_i16(double value, double scale);
int32_t dxm_to_i32(double value, double scale);
uint32_t dxm_to_u32(double value, double scale);

/* Next alive counter: 0,1,..,14,0,... */
static inline uint8_t dxm_counter_next(uint8_t counter)
{
    return (uint8_t)(counter >= DXM_COUNTER_MAX ? 0u : counter + 1u);
}

/* SYNC counter arithmetic: the counter runs 1..240 and wraps to 1 (CiA 301).
 * dxm_sync_next(239) = 240, dxm_sync_next(240) = 1;
 * dxm_sync_steps(240, 1) = 1, dxm_sync_steps(5, 5) = 0, dxm_sync_steps(1, 240) = 239. */
static inline uint8_t dxm_sync_next(uint8_t counter)
{
    return (uint8_t)(counter >= DXM_SYNC_COUNTER_MAX ? 1u : counter + 1u);
}
/* SYNC periods from counter `from` to counter `to` (both 1..240), 0..239: (to - from) mod 240. */
static inline unsigned dxm_sync_steps(unsigned from, unsigned to)
{
    return (to + DXM_SYNC_COUNTER_MAX - from) % DXM_SYNC_COUNTER_MAX;
}

#ifdef __cplusplus
}
#endif
#endif /* DXM_FRAMES_H */
