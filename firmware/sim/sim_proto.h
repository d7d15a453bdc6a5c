/* sim_proto: the frames the simulated arm puts on its bus in one of three protocols: its own
 * (dexmon), CANopen (CiA 402 drives, a CiA 404 pressure device) or a vendor's DBC.
 *
 * The node firmware always speaks dexmon; each frame it sends is re-encoded here, at the
 * node's transmit path, into the chosen protocol (README.md "Bus protocols"). So the plant and
 * the random draws are the same in all three, and so are the sample instants except at a SYNC
 * that waits for a longer burst of the previous period. Worked example (candump notation):
 * joint 1 at 262144 counts (pi/2) and 0.5 rad/s, motor enabled, alive counter 3:
 *   dexmon   181#000004008813230F          JOINT_STATE
 *   canopen  181#370200008002              TPDO1: statusword 0x0237 (operation enabled),
 *                                          0x6064 = 262144 * 160 = 41943040 increments
 *            381#E4B7CB00                  TPDO3: 0x606C = 13350884 increments/s
 *   vendor   1C0A1001#42B4000037F42004     JNT1_STATE: 90.0 deg (float32 big-endian),
 *                                          14324 * 0.002 deg/s, ACTIVE, counter 0, XOR 4 */
#ifndef SIM_PROTO_H
#define SIM_PROTO_H

#include <stdint.h>

#include "dxm_frames.h"
#include "sim_bus.h"
#include "sim_oil.h"

typedef enum { SIM_PROTO_DEXMON = 0, SIM_PROTO_CANOPEN, SIM_PROTO_VENDOR, SIM_PROTO_COUNT } sim_proto_t;

/* "dexmon", "canopen", "vendor" -> enum; -1 if unknown. */
int sim_proto_from_name(const char *name);
const char *sim_proto_name(sim_proto_t proto);

/* ---- CANopen (examples/canopen/: the EDS and DCF files) ------------------------- */
#define SIM_CO_ENCODER_INC 1048576u  /* 0x608F: increments per motor revolution (2^20) */
#define SIM_CO_RATED_CURRENT_MA 5000 /* 0x6075: per-mille base of 0x6078 */
#define SIM_CO_ID_EMCY 0x080u        /* + node id */
#define SIM_CO_ID_TPDO1 0x180u       /* + node id: 0x6041 + 0x6064 (joints), 0x9130.1/.2 (pressure) */
#define SIM_CO_ID_TPDO2 0x280u       /* + node id: 0x6078 + 0x6077 every 10th SYNC; 0x6150.1/.2 */
#define SIM_CO_ID_TPDO3 0x380u       /* + node id: 0x606C */
/* CiA 402 emergency codes for the node's fault flags (error register in brackets). */
#define SIM_CO_EMCY_ENCODER 0x7305u     /* incremental sensor 1 fault (0x21) */
#define SIM_CO_EMCY_OVERCURRENT 0x2310u /* continuous over current (0x03) */
#define SIM_CO_EMCY_DRIVER 0x1000u      /* generic error (0x01) */
#define SIM_CO_EMCY_RESET 0x0000u       /* error reset / no error: all faults gone */

/* 0x6091 gear ratio (motor revolutions per joint revolution) and 0x6076 motor rated torque
 * (mN·m = the nominal K_t · 0x6075) of a joint 0..5. */
uint32_t sim_co_gear_ratio(int joint_index);
uint32_t sim_co_rated_torque_mnm(int joint_index);

/* ---- vendor (examples/dbc/vendor_arm.dbc) ------------------------------------------- */
#define SIM_VENDOR_ID_STATE 0x1C0A1000u /* + joint, extended, every SYNC */
#define SIM_VENDOR_ID_DRIVE 0x4A0u      /* + joint, every 10th SYNC */
#define SIM_VENDOR_ID_ENV 0x5F0u        /* multiplexed: page 1 pressure, page 2 oil temperature */
#define SIM_VENDOR_ID_ALIVE 0x1C0AF000u /* + node id, extended, 1 s */

/* What the translation remembers between frames (all zero at power-up). */
typedef struct {
    uint8_t cia402[SIM_JOINTS];       /* CiA 402 state of each drive */
    uint8_t faults[SIM_JOINTS];       /* fault bits the last EMCY reported */
    uint8_t motor_faults[SIM_JOINTS]; /* overcurrent / driver fault of the last JOINT_MOTOR */
    uint8_t vendor_seq[SIM_JOINTS];   /* JNTn_STATE rolling counter 0..15 */
    uint8_t sync_counter;             /* last SYNC counter, for EMCY's manufacturer bytes */
} sim_proto_state_t;

#define SIM_PROTO_MAX_OUT 6

/* The frames of proto for one frame the controller or a node sends in the arm's own protocol
 * (SYNC, JOINT_STATE, JOINT_MOTOR, PRESSURE, HEARTBEAT); returns how many (0..
 * SIM_PROTO_MAX_OUT) were written to out. dexmon gives the frame itself; an unknown id none. */
int sim_proto_translate(sim_proto_t proto, sim_proto_state_t *st, const dxm_frame_t *in, sim_frame_t *out);

#endif
