/* SocketCAN output (Linux): CAN_RAW socket, absolute-deadline sleeps on CLOCK_MONOTONIC. */
#define _GNU_SOURCE
#include "sim_socketcan.h"

#include <errno.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <stdio.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

static int64_t mono_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000000LL + ts.tv_nsec;
}

int sim_socketcan_open(sim_socketcan_t *out, const char *iface, double speed)
{
    memset(out, 0, sizeof *out);
    out->fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
    if (out->fd < 0) {
        int e = errno;
        fprintf(stderr, "dexmon-sim: --iface %s: socket(PF_CAN): %s\n", iface, strerror(e));
        return -e;
    }
    struct ifreq ifr;
    memset(&ifr, 0, sizeof ifr);
    snprintf(ifr.ifr_name, sizeof ifr.ifr_name, "%s", iface);
    struct sockaddr_can addr;
    memset(&addr, 0, sizeof addr);
    addr.can_family = AF_CAN;
    if (ioctl(out->fd, SIOCGIFINDEX, &ifr) < 0) {
        int e = errno;
        fprintf(stderr, "dexmon-sim: --iface %s: no such CAN interface: %s\n", iface, strerror(e));
        close(out->fd);
        out->fd = -1;
        return -e;
    }
    addr.can_ifindex = ifr.ifr_ifindex;
    if (bind(out->fd, (struct sockaddr *)&addr, sizeof addr) < 0) {
        int e = errno;
        fprintf(stderr, "dexmon-sim: --iface %s: bind: %s\n", iface, strerror(e));
        close(out->fd);
        out->fd = -1;
        return -e;
    }
    out->speed = speed;
    out->start_ns = mono_ns();
    return 0;
}

int sim_socketcan_emit(void *ctx, int64_t t_us, const sim_frame_t *frame)
{
    sim_socketcan_t *s = ctx;
    int64_t due = s->start_ns + (int64_t)((double)t_us * 1000.0 / s->speed);
    if (due > mono_ns()) {
        struct timespec ts = {(time_t)(due / 1000000000LL), (long)(due % 1000000000LL)};
        while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL) == EINTR) {
        }
    }
    struct can_frame cf;
    memset(&cf, 0, sizeof cf);
    cf.can_id = frame->ext ? (frame->id & CAN_EFF_MASK) | CAN_EFF_FLAG : frame->id;
    cf.can_dlc = frame->dlc;
    memcpy(cf.data, frame->data, frame->dlc);
    for (;;) {
        ssize_t n = write(s->fd, &cf, sizeof cf);
        if (n == (ssize_t)sizeof cf) break;
        if (n < 0 && (errno == ENOBUFS || errno == EAGAIN || errno == EINTR)) {
            s->retries++;
            struct timespec w = {0, 100000}; /* queue full: wait 100 us */
            nanosleep(&w, NULL);
            continue;
        }
        fprintf(stderr, "dexmon-sim: write to CAN socket: %s\n", n < 0 ? strerror(errno) : "short write");
        return -1;
    }
    s->written++;
    return 0;
}

void sim_socketcan_close(sim_socketcan_t *s)
{
    if (s->fd >= 0) close(s->fd);
    s->fd = -1;
}
