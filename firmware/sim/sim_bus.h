/* sim_bus: a classic CAN bus at a given bit rate: one FIFO transmit queue per station,
 * arbitration by identifier (11- and 29-bit) among the queue heads, exact bit stuffing. */
#ifndef SIM_BUS_H
#define SIM_BUS_H

#include <stdint.h>

#include "dxm_frames.h"

#define SIM_BUS_STATIONS 8 /* 0 controller (SYNC), 1..6 joint nodes, 7 pressure node */
#define SIM_BUS_QUEUE 32   /* frames per station queue */

/* A frame on the simulated bus: standard (11-bit) or extended (29-bit) identifier. */
typedef struct {
    uint32_t id;     /* 11-bit, or 29-bit when ext */
    uint8_t dlc;     /* 0..8 */
    uint8_t data[8]; /* bytes past dlc are zero */
    uint8_t ext;     /* 1: extended identifier */
} sim_frame_t;

/* The same frame with an 11-bit id (the arm's own protocol). */
sim_frame_t sim_frame_from_dxm(const dxm_frame_t *f);
/* A dexmon frame back (0) from a standard frame; -1 for an extended one. */
int sim_frame_to_dxm(const sim_frame_t *f, dxm_frame_t *out);

typedef struct {
    sim_frame_t frame;
    int64_t ready_us; /* when it was queued */
} sim_queued_t;

typedef struct {
    sim_queued_t q[SIM_BUS_QUEUE];
    int head, len;
} sim_txq_t;

typedef struct {
    uint32_t bitrate_bps;
    sim_txq_t st[SIM_BUS_STATIONS];
    int in_flight;      /* station whose head is on the wire, or -1 */
    int64_t free_us;    /* bus idle from this time (end of the last frame) */
    int64_t end_us;     /* end of the frame in flight */
    uint64_t frames;    /* frames completed */
    uint64_t busy_ns;   /* time the bus was busy, for the load figure */
    uint32_t overflows; /* frames refused by a full queue */
} sim_bus_t;

void sim_bus_init(sim_bus_t *bus, uint32_t bitrate_bps);
/* Queue a frame of station at now_us. 0, or SIM_ERR_BUS when that queue is full. */
int sim_bus_queue(sim_bus_t *bus, int station, const sim_frame_t *frame, int64_t now_us);
/* True if some queue holds a frame. */
int sim_bus_pending(const sim_bus_t *bus);
/* Arbitrate at start_us (bus idle, something pending; every frame queued up to start_us is
 * in): the lowest id among the queue heads goes on the wire until bus->end_us. A standard
 * frame beats an extended one with the same 11 base bits (its RTR bit against the SRR). */
void sim_bus_begin(sim_bus_t *bus, int64_t start_us);
/* Take the frame in flight off the bus (at bus->end_us); returns its station. */
int sim_bus_complete(sim_bus_t *bus, sim_frame_t *frame);
/* Bits a data frame occupies on the wire, including stuff bits, ACK, EOF and the 3-bit
 * intermission (at least 47 + 8 dlc, extended 67 + 8 dlc; 080#01 takes 57 bits = 57 us at
 * 1 Mbit/s). */
int sim_bus_frame_bits(const sim_frame_t *frame);

#endif
