/* dexmon-sim: run the node firmware over the simulated plant of a scenario file and write
 * the bus as a candump -l log (as fast as possible) or onto a SocketCAN interface (paced). */
#define _GNU_SOURCE
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sim.h"
#include "sim_socketcan.h"

static const char usage[] =
    "usage: dexmon-sim SCENARIO (--log FILE|- | --iface IFACE) [--speed X] [--seed N]\n"
    "                  [--duration S] [--protocol P] [--expected FILE] [--quiet]\n"
    "  --log FILE      candump -l log (timestamps from 1765000000.000000, interface can0)\n"
    "  --iface IFACE   write to a SocketCAN interface in real time (--speed X: X times faster)\n"
    "  --seed N        override the scenario's seed;  --duration S  override duration_s\n"
    "  --protocol P    override the scenario's protocol: dexmon, canopen or vendor\n"
    "  --expected FILE what was injected (counts per fault event), see firmware/sim/README.md\n"
    "each option at most once, none with an empty value\n"
    "exit status: 0 done, 1 run-time failure, 2 bad arguments or scenario file\n";

typedef struct {
    FILE *f;
    char buf[1 << 16];
    size_t len;
} log_sink_t;

static int log_emit(void *ctx, int64_t t_us, const sim_frame_t *frame)
{
    log_sink_t *s = ctx;
    if (s->len > sizeof s->buf - 64) {
        if (fwrite(s->buf, 1, s->len, s->f) != s->len) return -1;
        s->len = 0;
    }
    s->len += (size_t)sim_format_candump(s->buf + s->len, SIM_LOG_EPOCH_US, t_us, "can0", frame);
    return 0;
}

/* An option seen for the first time (bit in *seen), with a non-empty value if it takes one. */
static int once(unsigned *seen, unsigned bit, const char *opt, const char *v)
{
    if (*seen & bit) {
        fprintf(stderr, "dexmon-sim: %s given twice (each option at most once)\n", opt);
        return -1;
    }
    *seen |= bit;
    if (v && !*v) {
        fprintf(stderr, "dexmon-sim: %s: empty value\n", opt);
        return -1;
    }
    return 0;
}

static int parse_number(const char *opt, const char *v, double lo, double hi, double *out)
{
    char *end;
    errno = 0;
    double d = v ? strtod(v, &end) : 0;
    if (!v || end == v || *end || errno || !isfinite(d) || d < lo || d > hi) {
        fprintf(stderr, "dexmon-sim: %s: expected a number in [%g, %g], got '%s'\n", opt, lo, hi, v ? v : "");
        return -1;
    }
    *out = d;
    return 0;
}

/* A motor asked for more than its peak torque: said even under --quiet (the plant does not clip). */
static void report_peak_torque(const char *scenario, const sim_plant_t *pl)
{
    for (int j = 0; j < SIM_JOINTS; j++)
        if (pl->max_torque_ratio[j] > 1.0)
            fprintf(stderr,
                    "dexmon-sim: %s: warning: joint %d's motor torque reached %.2f x its peak torque "
                    "(%.3f A; not clipped)\n",
                    scenario, j + 1, pl->max_torque_ratio[j], pl->max_current_a[j]);
}

int main(int argc, char **argv)
{
    static sim_scenario_t sc;
    static sim_t sim;
    static log_sink_t log_sink;
    const char *scenario = NULL, *log_path = NULL, *iface = NULL, *expected = NULL, *protocol = NULL;
    double speed = 1.0, seed = -1, duration = -1;
    int quiet = 0;
    unsigned seen = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (strcmp(a, "--log") == 0 && v) {
            if (once(&seen, 1, a, v)) return 2;
            log_path = v;
            i++;
        } else if (strcmp(a, "--iface") == 0 && v) {
            if (once(&seen, 2, a, v)) return 2;
            iface = v;
            i++;
        } else if (strcmp(a, "--expected") == 0 && v) {
            if (once(&seen, 4, a, v)) return 2;
            expected = v;
            i++;
        } else if (strcmp(a, "--speed") == 0) {
            if (once(&seen, 8, a, NULL) || parse_number(a, v, 1e-3, 1e6, &speed)) return 2;
            i++;
        } else if (strcmp(a, "--seed") == 0) {
            if (once(&seen, 16, a, NULL)) return 2;
            if (parse_number(a, v, 0, 9007199254740992.0, &seed) || seed != floor(seed)) {
                if (seed != floor(seed)) fprintf(stderr, "dexmon-sim: --seed: expected an integer\n");
                return 2;
            }
            i++;
        } else if (strcmp(a, "--duration") == 0) {
            if (once(&seen, 32, a, NULL) || parse_number(a, v, 1e-3, 1e6, &duration)) return 2;
            i++;
        } else if (strcmp(a, "--protocol") == 0 && v) {
            if (once(&seen, 128, a, v)) return 2;
            if (sim_proto_from_name(v) < 0) {
                fprintf(stderr, "dexmon-sim: --protocol: expected dexmon, canopen or vendor, got '%s'\n", v);
                return 2;
            }
            protocol = v;
            i++;
        } else if (strcmp(a, "--quiet") == 0) {
            if (once(&seen, 64, a, NULL)) return 2;
            quiet = 1;
        } else if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) {
            fputs(usage, stdout);
            return 0;
        } else if (a[0] == '-' && a[1] == '-') {
            fprintf(stderr, "dexmon-sim: unknown or incomplete option '%s'\n%s", a, usage);
            return 2;
        } else if (!scenario) {
            scenario = a;
        } else {
            fprintf(stderr, "dexmon-sim: more than one scenario file ('%s')\n%s", a, usage);
            return 2;
        }
    }
    if (!scenario || (!log_path && !iface) || (log_path && iface)) {
        fprintf(stderr, "dexmon-sim: need a scenario and exactly one of --log, --iface\n%s", usage);
        return 2;
    }
    char err[512];
    if (sim_scenario_load(&sc, scenario, err, sizeof err)) {
        fprintf(stderr, "dexmon-sim: %s\n", err);
        return 2;
    }
    if (seed >= 0) sc.seed = (uint64_t)seed;
    if (duration > 0) sc.duration_us = (int64_t)llround(duration * 1e6);
    if (protocol) sc.protocol = (sim_proto_t)sim_proto_from_name(protocol);
    if (sim_scenario_check_protocol(&sc, scenario, err, sizeof err)) {
        fprintf(stderr, "dexmon-sim: %s (--protocol %s)\n", err, protocol);
        return 2;
    }

    int rc;
    sim_socketcan_t can;
    if (iface) {
        if (sim_socketcan_open(&can, iface, speed)) return 1;
        rc = sim_run(&sim, &sc, sim_socketcan_emit, &can);
        sim_socketcan_close(&can);
    } else {
        log_sink.f = strcmp(log_path, "-") == 0 ? stdout : fopen(log_path, "w");
        if (!log_sink.f) {
            fprintf(stderr, "dexmon-sim: --log %s: %s\n", log_path, strerror(errno));
            return 1;
        }
        rc = sim_run(&sim, &sc, log_emit, &log_sink);
        if (rc == 0 && log_sink.len && fwrite(log_sink.buf, 1, log_sink.len, log_sink.f) != log_sink.len)
            rc = SIM_ERR_IO;
        if (log_sink.f != stdout ? fclose(log_sink.f) : fflush(stdout)) rc = rc ? rc : SIM_ERR_IO;
    }
    if (rc) {
        fprintf(stderr, "dexmon-sim: %s: run failed (%d%s)\n", scenario, rc,
                rc == SIM_ERR_BUS  ? ": a transmit queue overflowed, the bus is overloaded; raise bitrate_bps"
                : rc == SIM_ERR_IO ? ": output could not be written"
                                   : "");
        return 1;
    }
    if (expected) {
        FILE *f = fopen(expected, "w");
        const char *name = log_path ? strrchr(log_path, '/') : NULL;
        if (!f || sim_write_expected(&sim, f, name ? name + 1 : log_path) || fclose(f)) {
            fprintf(stderr, "dexmon-sim: --expected %s: cannot write\n", expected);
            return 1;
        }
    }
    if (!quiet) {
        uint64_t frames = sim.bus.frames;
        fprintf(stderr,
                "dexmon-sim: %s: %.3f s simulated, %" PRIu64 " frames, bus load %.1f %%, "
                "max |q̇|/q̇_lim %.4f, node errors %u\n",
                scenario, sc.duration_us * 1e-6, frames,
                100.0 * (double)sim.bus.busy_ns / ((double)sc.duration_us * 1e3), sim.max_speed_ratio, sim.node_errors);
        fprintf(stderr, "dexmon-sim: %s: max |current| per joint (A):", scenario);
        for (int j = 0; j < SIM_JOINTS; j++) fprintf(stderr, " %.3f", sim.plant.max_current_a[j]);
        fputc('\n', stderr);
    }
    report_peak_torque(scenario, &sim.plant);
    return 0;
}
