/* sim: the plant simulator core: six joint nodes and the pressure node (the real firmware)
 * over sim HALs, the topside SYNC, the bus, fault injection and the count of what was injected. */
#ifndef SIM_H
#define SIM_H

#include <stdint.h>
#include <stdio.h>

#include "dxm_frames.h"
#include "dxm_joint_node.h"
#include "dxm_pressure_node.h"
#include "sim_bus.h"
#include "sim_plant.h"
#include "sim_proto.h"
#include "sim_rng.h"
#include "sim_scenario.h"

/* Receives every frame when it has been sent on the bus (t_us: sim time of its last bit).
 * Return 0 to go on; a negative value stops sim_run with SIM_ERR_IO. */
typedef int (*sim_emit_fn)(void *ctx, int64_t t_us, const sim_frame_t *frame);

/* Raw encoder reading at joint angle 0 (node cfg.encoder_offset_counts), per joint. */
extern const uint32_t sim_encoder_offset_counts[SIM_JOINTS];

#define SIM_MAX_EXT_IDS 32 /* distinct extended ids counted (the vendor bus has 13) */

struct sim;
typedef struct {
    struct sim *sim;
    int station; /* 1..6 joint nodes, 7 pressure node */
} sim_hal_ctx_t;

/* What one scenario event did, for the expected-counts file. */
typedef struct {
    uint32_t applied;          /* CRC/DROP/REPEAT: frames affected; SYNC_MISSING: SYNCs not sent;
                                *_FAULT: frames sent with the fault bit; SILENT: frames kept off */
    uint32_t by_id[3];         /* SILENT: 0 JOINT_STATE or PRESSURE, 1 JOINT_MOTOR, 2 HEARTBEAT
                                * (the node's own frames, whatever the bus protocol makes of them) */
    int64_t first_us, last_us; /* first and last affected frame or SYNC time, -1 if none */
} sim_event_result_t;

typedef struct sim {
    const sim_scenario_t *sc;
    int64_t now_us;
    sim_plant_t plant;
    sim_bus_t bus;
    dxm_joint_node_t joints[SIM_JOINTS];
    dxm_pressure_node_t pressure;
    dxm_pressure_node_cfg_t pressure_cfg;
    sim_hal_ctx_t hal_ctx[SIM_BUS_STATIONS];
    dxm_hal_t hal[SIM_BUS_STATIONS];
    sim_rng_t rng_encoder, rng_pressure, rng_temperature, rng_current;
    uint8_t sync_counter; /* last SYNC counter sent (1..240) */
    int next_motion_event;
    sim_event_result_t result[SIM_MAX_EVENTS];
    uint32_t remaining[SIM_MAX_EVENTS];   /* CRC/DROP/REPEAT: frames still to take */
    sim_proto_state_t proto;              /* the bus protocol's translation state */
    uint64_t frames_by_id[0x800];         /* standard frames that reached the bus */
    uint32_t ext_ids[SIM_MAX_EXT_IDS];    /* extended ids seen, in order of first sight */
    uint64_t ext_frames[SIM_MAX_EXT_IDS]; /* their frame counts */
    int n_ext_ids;
    uint32_t encoder_fault_frames[SIM_JOINTS]; /* all JOINT_STATE with encoder_fault */
    uint32_t sensor_fault_frames;              /* all PRESSURE with sensor_fault */
    uint32_t node_errors;                      /* node calls that returned an error */
    double max_speed_ratio;                    /* largest |q̇|/q̇_lim of the plant */
    sim_emit_fn emit;
    void *emit_ctx;
    int emit_failed;
} sim_t;

/* Run the whole scenario (sc->duration_us of sim time), calling emit for every frame.
 * 0, SIM_ERR_IO (emit failed), SIM_ERR_BUS (a transmit queue overflowed: bus overloaded),
 * DXM_ERR_* from a node init. */
int sim_run(sim_t *sim, const sim_scenario_t *sc, sim_emit_fn emit, void *emit_ctx);

/* Write the expected-counts file (format in README.md) for a finished run. */
int sim_write_expected(const sim_t *sim, FILE *out, const char *log_name);

/* Format one frame as a candump -l line "(sssssssss.uuuuuu) can0 181#0011223344556677\n"
 * (an extended id with 8 hex digits, 1C0A1001#...) at epoch_us + t_us into buf (at least
 * 64 bytes); returns its length. */
int sim_format_candump(char *buf, int64_t epoch_us, int64_t t_us, const char *iface, const sim_frame_t *frame);

#define SIM_LOG_EPOCH_US 1765000000000000LL /* 1765000000.000000 s */

#endif
