/* sim_socketcan: the real-time output edge of dexmon-sim: frames written to a SocketCAN
 * interface at the sim time they end on the bus, divided by a speed factor. */
#ifndef SIM_SOCKETCAN_H
#define SIM_SOCKETCAN_H

#include <stdint.h>

#include "sim_bus.h"

typedef struct {
    int fd;
    double speed;     /* 1 = real time, 10 = ten times faster */
    int64_t start_ns; /* CLOCK_MONOTONIC at sim time 0 */
    uint64_t written;
    uint64_t retries; /* ENOBUFS waits (interface queue full) */
} sim_socketcan_t;

/* Open and bind a raw CAN socket on iface. 0, or -errno (message to stderr names iface). */
int sim_socketcan_open(sim_socketcan_t *out, const char *iface, double speed);
/* sim_emit_fn: wait until start + t_us / speed, then write the frame. */
int sim_socketcan_emit(void *ctx, int64_t t_us, const sim_frame_t *frame);
void sim_socketcan_close(sim_socketcan_t *s);

#endif
