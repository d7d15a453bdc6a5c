/* Scenario parser: one line at a time, whitespace-separated fields, '#' starts a comment. */
#define _POSIX_C_SOURCE 200809L /* open(O_CLOEXEC), fstat */
#include "sim_scenario.h"

#include <errno.h>
#include <fcntl.h>
#include <stddef.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "dxm_frames.h"
#include "sim_dyn.h"
#include "sim_kin.h"

#define MAX_FIELDS 16
#define MAX_LINE 512

static const char *const event_names[SIM_EV_KIND_COUNT] = {
    "move",           "dash",         "fast_test",        "crc", "drop", "repeat", "silent", "encoder_fault",
    "pressure_fault", "sync_missing", "viscosity_factor",
};

const char *sim_event_name(sim_event_kind_t kind)
{
    return (unsigned)kind < SIM_EV_KIND_COUNT ? event_names[kind] : "?";
}

void sim_scenario_defaults(sim_scenario_t *sc)
{
    static const double q_typ[SIM_JOINTS] = {0, 30, -30, 0, 45, 0};
    memset(sc, 0, sizeof *sc);
    sc->duration_us = 10 * 1000000LL;
    sc->seed = 1;
    sc->sync_period_us = 2000;
    sc->tick_us = 100;
    sc->bitrate_bps = 1000000;
    sc->oil = SIM_OIL_HYDRAULIC_22;
    sc->encoder_noise_counts = 0.5;
    sc->accel_limit_rad_s2 = 2.0;
    memcpy(sc->posture_deg, q_typ, sizeof q_typ);
    sc->pressure_noise_pa = 5e3;
    sc->temperature_noise_c = 0.01;
    sc->viscosity_factor = 1.0;
    memcpy(sc->seal_friction_nm, sim_seal_friction_default_nm, sizeof sc->seal_friction_nm);
    sc->current_noise_a = SIM_CURRENT_NOISE_DEFAULT_A;
    sc->torque_constant_scale = 1.0;
}

typedef struct {
    const char *file;
    int line;
    char *err;
    size_t err_len;
} ctx_t;

static int fail(const ctx_t *c, int code, const char *field, const char *fmt, ...)
{
    char what[256];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    if (c->err && c->err_len) snprintf(c->err, c->err_len, "%s:%d: field '%s': %s", c->file, c->line, field, what);
    return code;
}

static int get_double(const ctx_t *c, const char *tok, const char *field, double lo, double hi, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(tok, &end);
    if (end == tok || *end != '\0' || errno == ERANGE || !isfinite(v))
        return fail(c, SIM_ERR_SYNTAX, field, "expected a number, got '%s'", tok);
    if (v < lo || v > hi) return fail(c, SIM_ERR_RANGE, field, "%s is outside [%g, %g]", tok, lo, hi);
    *out = v;
    return SIM_OK;
}

static int get_uint(const ctx_t *c, const char *tok, const char *field, unsigned long long lo, unsigned long long hi,
                    unsigned long long *out)
{
    char *end;
    errno = 0;
    if (tok[0] == '-' || tok[0] == '+')
        return fail(c, SIM_ERR_SYNTAX, field, "expected an unsigned integer, got '%s'", tok);
    unsigned long long v = strtoull(tok, &end, 0); /* 0x.. hex or decimal */
    if (end == tok || *end != '\0' || errno == ERANGE)
        return fail(c, SIM_ERR_SYNTAX, field, "expected an unsigned integer, got '%s'", tok);
    if (v < lo || v > hi) return fail(c, SIM_ERR_RANGE, field, "%s is outside [%llu, %llu]", tok, lo, hi);
    *out = v;
    return SIM_OK;
}

/* Seconds -> microseconds, rounded to the microsecond. */
static int get_time_us(const ctx_t *c, const char *tok, const char *field, double lo_s, double hi_s, int64_t *out)
{
    double s;
    int rc = get_double(c, tok, field, lo_s, hi_s, &s);
    if (rc == SIM_OK) *out = (int64_t)llround(s * 1e6);
    return rc;
}

static int want_fields(const ctx_t *c, int n, int min, int max, const char *name, const char *usage)
{
    if (n < min) return fail(c, SIM_ERR_SYNTAX, name, "missing field(s), usage: %s", usage);
    if (n > max) return fail(c, SIM_ERR_SYNTAX, name, "too many fields, usage: %s", usage);
    return SIM_OK;
}

static int get_posture(const ctx_t *c, char **tok, double q_deg[SIM_JOINTS])
{
    static const char *const names[SIM_JOINTS] = {"q1_deg", "q2_deg", "q3_deg", "q4_deg", "q5_deg", "q6_deg"};
    for (int j = 0; j < SIM_JOINTS; j++) {
        double lo = sim_q_min_rad[j] * 180.0 / 3.14159265358979323846;
        double hi = sim_q_max_rad[j] * 180.0 / 3.14159265358979323846;
        int rc = get_double(c, tok[j], names[j], -1e9, 1e9, &q_deg[j]);
        if (rc) return rc;
        if (q_deg[j] < lo - 1e-9 || q_deg[j] > hi + 1e-9)
            return fail(c, SIM_ERR_RANGE, names[j], "%s is outside [%g, %g] (Table 1 joint limits)", tok[j], lo, hi);
    }
    return SIM_OK;
}

static int add_point(const ctx_t *c, sim_point_t *pts, int *n, const char *name, int64_t t_us, double value)
{
    if (*n >= SIM_MAX_POINTS) return fail(c, SIM_ERR_FULL, name, "more than %d breakpoints", SIM_MAX_POINTS);
    if (*n > 0 && t_us <= pts[*n - 1].t_us)
        return fail(c, SIM_ERR_ORDER, "t_s", "breakpoint times must increase (previous %.6f s)",
                    pts[*n - 1].t_us * 1e-6);
    pts[*n].t_us = t_us;
    pts[*n].value = value;
    (*n)++;
    return SIM_OK;
}

static int parse_event(const ctx_t *c, sim_scenario_t *sc, char **f, int n)
{
    /* f[0] = "at", f[1] = t_s, f[2] = event, f[3..] = arguments */
    int rc;
    if (n < 3) return fail(c, SIM_ERR_SYNTAX, n < 2 ? "t_s" : "event", "missing, usage: at <t_s> <event> <args>");
    if (sc->n_events >= SIM_MAX_EVENTS) return fail(c, SIM_ERR_FULL, "at", "more than %d events", SIM_MAX_EVENTS);
    sim_event_t ev;
    memset(&ev, 0, sizeof ev);
    ev.line = c->line;
    ev.speed_fraction = 1.0;
    if ((rc = get_time_us(c, f[1], "t_s", 0, 1e6, &ev.t_us))) return rc;
    int kind = -1;
    for (int k = 0; k < SIM_EV_KIND_COUNT; k++)
        if (strcmp(f[2], event_names[k]) == 0) kind = k;
    if (kind < 0) return fail(c, SIM_ERR_SYNTAX, "event", "unknown event '%s'", f[2]);
    ev.kind = (sim_event_kind_t)kind;
    char **a = f + 3;
    int na = n - 3;
    unsigned long long u;
    switch (ev.kind) {
    case SIM_EV_MOVE:
        if ((rc = want_fields(c, na, 6, 7, "move", "at <t_s> move <q1..q6_deg> [speed_fraction]"))) return rc;
        if ((rc = get_posture(c, a, ev.q_deg))) return rc;
        if (na == 7 && (rc = get_double(c, a[6], "speed_fraction", 1e-3, 1.0, &ev.speed_fraction))) return rc;
        break;
    case SIM_EV_DASH:
        if ((rc = want_fields(c, na, 4, 5, "dash", "at <t_s> dash <dx> <dy> <dz> <duration_s> [speed_fraction]")))
            return rc;
        for (int k = 0; k < 3; k++) {
            static const char *const nm[3] = {"dx", "dy", "dz"};
            if ((rc = get_double(c, a[k], nm[k], -1e3, 1e3, &ev.dir[k]))) return rc;
        }
        if (ev.dir[0] == 0 && ev.dir[1] == 0 && ev.dir[2] == 0)
            return fail(c, SIM_ERR_RANGE, "dx", "direction (0, 0, 0) has no direction");
        if ((rc = get_time_us(c, a[3], "duration_s", 1e-3, 3600, &ev.duration_us))) return rc;
        if (na == 5 && (rc = get_double(c, a[4], "speed_fraction", 1e-3, 1.0, &ev.speed_fraction))) return rc;
        break;
    case SIM_EV_FAST_TEST:
        if ((rc = want_fields(c, na, 0, 2, "fast_test", "at <t_s> fast_test [dash_s [slot_s]]"))) return rc;
        ev.dash_us = 1000000;
        ev.duration_us = 3000000;
        if (na >= 1 && (rc = get_time_us(c, a[0], "dash_s", 1e-3, 60, &ev.dash_us))) return rc;
        if (na >= 2 && (rc = get_time_us(c, a[1], "slot_s", 1e-3, 600, &ev.duration_us))) return rc;
        if (ev.duration_us <= ev.dash_us) return fail(c, SIM_ERR_RANGE, "slot_s", "must be longer than dash_s");
        break;
    case SIM_EV_CRC:
    case SIM_EV_DROP:
    case SIM_EV_REPEAT: {
        const char *usage = "at <t_s> crc|drop|repeat <can_id> <count>";
        if ((rc = want_fields(c, na, 2, 2, event_names[ev.kind], usage))) return rc;
        if ((rc = get_uint(c, a[0], "can_id", 0, 0x7FF, &u))) return rc;
        dxm_class_t cls = dxm_classify((uint16_t)u);
        if (cls.kind == DXM_KIND_UNKNOWN)
            return fail(c, SIM_ERR_RANGE, "can_id", "0x%03llX is not a frame of the arm's bus", u);
        if (cls.kind == DXM_KIND_SYNC)
            return fail(c, SIM_ERR_RANGE, "can_id", "SYNC 0x080 is the controller's: use sync_missing");
        if (ev.kind == SIM_EV_CRC && !dxm_kind_protected(cls.kind))
            return fail(c, SIM_ERR_RANGE, "can_id", "0x%03llX has no CRC (only JOINT_STATE, JOINT_MOTOR, PRESSURE)", u);
        ev.can_id = (uint16_t)u;
        if ((rc = get_uint(c, a[1], "count", 1, 1000000, &u))) return rc;
        ev.count = (uint32_t)u;
        break;
    }
    case SIM_EV_SILENT:
        if ((rc = want_fields(c, na, 2, 2, "silent", "at <t_s> silent <node 1..6|16> <duration_s>"))) return rc;
        if ((rc = get_uint(c, a[0], "node", 1, 16, &u))) return rc;
        if (u > 6 && u != 16) return fail(c, SIM_ERR_RANGE, "node", "%llu is not a node (1..6 joints, 16 pressure)", u);
        ev.node = (uint8_t)u;
        if ((rc = get_time_us(c, a[1], "duration_s", 1e-6, 3600, &ev.duration_us))) return rc;
        break;
    case SIM_EV_ENCODER_FAULT:
        if ((rc = want_fields(c, na, 2, 2, "encoder_fault", "at <t_s> encoder_fault <joint 1..6> <duration_s>")))
            return rc;
        if ((rc = get_uint(c, a[0], "joint", 1, 6, &u))) return rc;
        ev.node = (uint8_t)u;
        if ((rc = get_time_us(c, a[1], "duration_s", 1e-6, 3600, &ev.duration_us))) return rc;
        break;
    case SIM_EV_PRESSURE_FAULT:
        if ((rc = want_fields(c, na, 2, 2, "pressure_fault", "at <t_s> pressure_fault low|high <duration_s>")))
            return rc;
        if (strcmp(a[0], "low") == 0)
            ev.high = 0;
        else if (strcmp(a[0], "high") == 0)
            ev.high = 1;
        else
            return fail(c, SIM_ERR_SYNTAX, "band", "expected 'low' or 'high', got '%s'", a[0]);
        if ((rc = get_time_us(c, a[1], "duration_s", 1e-6, 3600, &ev.duration_us))) return rc;
        break;
    case SIM_EV_SYNC_MISSING:
        if ((rc = want_fields(c, na, 1, 1, "sync_missing", "at <t_s> sync_missing <duration_s>"))) return rc;
        if ((rc = get_time_us(c, a[0], "duration_s", 1e-6, 3600, &ev.duration_us))) return rc;
        break;
    case SIM_EV_VISCOSITY_FACTOR:
        if ((rc = want_fields(c, na, 1, 1, "viscosity_factor", "at <t_s> viscosity_factor <factor>"))) return rc;
        if ((rc = get_double(c, a[0], "factor", SIM_FACTOR_MIN, SIM_FACTOR_MAX, &ev.factor))) return rc;
        break;
    default: break;
    }
    /* insert sorted by time, after equal times (stable) */
    int i = sc->n_events;
    while (i > 0 && sc->events[i - 1].t_us > ev.t_us) {
        sc->events[i] = sc->events[i - 1];
        i--;
    }
    sc->events[i] = ev;
    sc->n_events++;
    return SIM_OK;
}

/* Keys with one number: range, and the factor from the file's unit to the field's. */
static const struct {
    const char *key;
    double lo, hi, scale;
    size_t offset;
} number_keys[] = {
    {"encoder_noise_counts", 0, 1000, 1, offsetof(sim_scenario_t, encoder_noise_counts)},
    {"accel_limit_rad_s2", 1e-3, 1000, 1, offsetof(sim_scenario_t, accel_limit_rad_s2)},
    {"pressure_noise_kpa", 0, 10000, 1e3, offsetof(sim_scenario_t, pressure_noise_pa)},
    {"temperature_noise_c", 0, 10, 1, offsetof(sim_scenario_t, temperature_noise_c)},
    {"viscosity_factor", SIM_FACTOR_MIN, SIM_FACTOR_MAX, 1, offsetof(sim_scenario_t, viscosity_factor)},
    {"current_noise_a", 0, 1, 1, offsetof(sim_scenario_t, current_noise_a)},
    {"torque_constant_scale", 0.5, 2, 1, offsetof(sim_scenario_t, torque_constant_scale)},
};
static const char *const other_keys[] = {"duration_s",
                                         "seed",
                                         "sync_period_us",
                                         "tick_us",
                                         "bitrate_bps",
                                         "protocol",
                                         "oil",
                                         "viscosity_temperature_correction"};

static int is_value_key(const char *key)
{
    for (size_t k = 0; k < sizeof number_keys / sizeof number_keys[0]; k++)
        if (strcmp(key, number_keys[k].key) == 0) return 1;
    for (size_t k = 0; k < sizeof other_keys / sizeof other_keys[0]; k++)
        if (strcmp(key, other_keys[k]) == 0) return 1;
    return 0;
}

static int parse_value_key(const ctx_t *c, sim_scenario_t *sc, const char *key, const char *v)
{
    unsigned long long u;
    double d;
    int rc;
    for (size_t k = 0; k < sizeof number_keys / sizeof number_keys[0]; k++)
        if (strcmp(key, number_keys[k].key) == 0) {
            if ((rc = get_double(c, v, key, number_keys[k].lo, number_keys[k].hi, &d))) return rc;
            *(double *)((char *)sc + number_keys[k].offset) = d * number_keys[k].scale;
            return SIM_OK;
        }
    if (strcmp(key, "duration_s") == 0) return get_time_us(c, v, key, 1e-3, 1e6, &sc->duration_us);
    if (strcmp(key, "seed") == 0) {
        rc = get_uint(c, v, key, 0, UINT64_MAX, &u);
        sc->seed = u;
        return rc;
    }
    if (strcmp(key, "sync_period_us") == 0) {
        rc = get_uint(c, v, key, 100, 1000000, &u);
        sc->sync_period_us = (int64_t)u;
        return rc;
    }
    if (strcmp(key, "tick_us") == 0) {
        rc = get_uint(c, v, key, 10, 10000, &u);
        sc->tick_us = (int64_t)u;
        return rc;
    }
    if (strcmp(key, "bitrate_bps") == 0) {
        rc = get_uint(c, v, key, 10000, 100000000, &u);
        sc->bitrate_bps = (uint32_t)u;
        return rc;
    }
    if (strcmp(key, "protocol") == 0) {
        int proto = sim_proto_from_name(v);
        if (proto < 0) return fail(c, SIM_ERR_RANGE, key, "unknown protocol '%s' (dexmon, canopen, vendor)", v);
        sc->protocol = (sim_proto_t)proto;
        return SIM_OK;
    }
    if (strcmp(key, "oil") == 0) {
        int oil = sim_oil_from_name(v);
        if (oil < 0)
            return fail(c, SIM_ERR_RANGE, key, "unknown oil '%s' (hydraulic_22, hydraulic_10, synthetic, none)", v);
        sc->oil = (sim_oil_t)oil;
        return SIM_OK;
    }
    if (strcmp(key, "viscosity_temperature_correction") == 0) {
        if (strcmp(v, "on") == 0)
            sc->viscosity_temp_correction = 1;
        else if (strcmp(v, "off") == 0)
            sc->viscosity_temp_correction = 0;
        else
            return fail(c, SIM_ERR_SYNTAX, key, "expected 'on' or 'off', got '%s'", v);
        return SIM_OK;
    }
    return fail(c, SIM_ERR_SYNTAX, key, "unknown key");
}

static int parse_line(const ctx_t *c, sim_scenario_t *sc, char *line)
{
    char *hash = strchr(line, '#');
    if (hash) *hash = '\0';
    char *f[MAX_FIELDS + 1];
    int n = 0;
    for (char *tok = strtok(line, " \t\r\n"); tok; tok = strtok(NULL, " \t\r\n")) {
        if (n == MAX_FIELDS) return fail(c, SIM_ERR_SYNTAX, f[0], "more than %d fields", MAX_FIELDS);
        f[n++] = tok;
    }
    if (n == 0) return SIM_OK;
    const char *key = f[0];
    double d;
    int rc;
    if (strcmp(key, "at") == 0) return parse_event(c, sc, f, n);
    if (strcmp(key, "posture_deg") == 0) {
        if ((rc = want_fields(c, n - 1, 6, 6, key, "posture_deg <q1..q6_deg>"))) return rc;
        return get_posture(c, f + 1, sc->posture_deg);
    }
    if (strcmp(key, "pressure") == 0 || strcmp(key, "temperature") == 0) {
        int is_p = key[0] == 'p';
        if ((rc = want_fields(c, n - 1, 2, 2, key, is_p ? "pressure <t_s> <p_mpa>" : "temperature <t_s> <temp_c>")))
            return rc;
        int64_t t_us;
        if ((rc = get_time_us(c, f[1], "t_s", 0, 1e6, &t_us))) return rc;
        if (is_p) {
            if ((rc = get_double(c, f[2], "p_mpa", 0, 130, &d))) return rc;
            return add_point(c, sc->pressure, &sc->n_pressure, key, t_us, d * 1e6);
        }
        if ((rc = get_double(c, f[2], "temp_c", -20, 80, &d))) return rc;
        return add_point(c, sc->temperature, &sc->n_temperature, key, t_us, d);
    }
    if (strcmp(key, "seal_friction_nm") == 0) {
        if ((rc = want_fields(c, n - 1, 6, 6, key, "seal_friction_nm <f1..f6>"))) return rc;
        static const char *const names[SIM_JOINTS] = {"f1", "f2", "f3", "f4", "f5", "f6"};
        for (int j = 0; j < SIM_JOINTS; j++)
            if ((rc = get_double(c, f[1 + j], names[j], 0, 100, &sc->seal_friction_nm[j]))) return rc;
        return SIM_OK;
    }
    if (!is_value_key(key)) return fail(c, SIM_ERR_SYNTAX, key, "unknown key");
    if ((rc = want_fields(c, n - 1, 1, 1, key, "<key> <value>"))) return rc;
    return parse_value_key(c, sc, key, f[1]);
}

int sim_scenario_parse(sim_scenario_t *sc, const char *text, const char *file_name, char *err, size_t err_len)
{
    sim_scenario_defaults(sc);
    ctx_t c = {file_name ? file_name : "<scenario>", 0, err, err_len};
    const char *p = text;
    while (*p) {
        const char *eol = strchr(p, '\n');
        size_t len = eol ? (size_t)(eol - p) : strlen(p);
        c.line++;
        char line[MAX_LINE];
        if (len >= sizeof line) return fail(&c, SIM_ERR_SYNTAX, "line", "longer than %d characters", MAX_LINE - 1);
        memcpy(line, p, len);
        line[len] = '\0';
        int rc = parse_line(&c, sc, line);
        if (rc) return rc;
        p += len;
        if (*p == '\n') p++;
    }
    return sim_scenario_check_protocol(sc, c.file, err, err_len);
}

int sim_scenario_check_protocol(const sim_scenario_t *sc, const char *file_name, char *err, size_t err_len)
{
    if (sc->protocol == SIM_PROTO_DEXMON) return SIM_OK;
    for (int i = 0; i < sc->n_events; i++) {
        const sim_event_t *ev = &sc->events[i];
        if (ev->kind != SIM_EV_CRC && ev->kind != SIM_EV_DROP && ev->kind != SIM_EV_REPEAT) continue;
        ctx_t c = {file_name ? file_name : "<scenario>", ev->line, err, err_len};
        return fail(&c, SIM_ERR_RANGE, "can_id", "%s names a frame of the dexmon protocol; not with protocol %s",
                    event_names[ev->kind], sim_proto_name(sc->protocol));
    }
    return SIM_OK;
}

/* A device, FIFO or directory is refused before a byte is read (a FIFO without a writer cannot
 * block the non-blocking open); a regular file of more than SIM_SCENARIO_MAX_BYTES too. */
static const char *not_regular(mode_t m)
{
    if (S_ISDIR(m)) return "a directory";
    if (S_ISCHR(m)) return "a character device";
    if (S_ISBLK(m)) return "a block device";
    if (S_ISFIFO(m)) return "a FIFO (named pipe)";
    if (S_ISSOCK(m)) return "a socket";
    return S_ISREG(m) ? NULL : "not a regular file";
}

int sim_scenario_load(sim_scenario_t *sc, const char *path, char *err, size_t err_len)
{
    static char buf[SIM_SCENARIO_MAX_BYTES + 1];
    int fd = path && *path ? open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY) : -1;
    if (fd < 0) {
        if (err && err_len)
            snprintf(err, err_len, "%s: cannot open: %s", path && *path ? path : "(empty path)",
                     path && *path ? strerror(errno) : "the scenario file name is empty");
        return SIM_ERR_IO;
    }
    struct stat st;
    const char *kind = fstat(fd, &st) == 0 ? not_regular(st.st_mode) : "not examinable";
    if (kind || st.st_size > SIM_SCENARIO_MAX_BYTES) {
        if (err && err_len) {
            if (kind)
                snprintf(err, err_len, "%s: is %s, not a regular file (a scenario must be a file)", path, kind);
            else
                snprintf(err, err_len, "%s: %lld bytes, more than the %d a scenario may have", path,
                         (long long)st.st_size, SIM_SCENARIO_MAX_BYTES);
        }
        close(fd);
        return SIM_ERR_IO;
    }
    size_t n = 0;
    ssize_t r = 0;
    while (n < sizeof buf && ((r = read(fd, buf + n, sizeof buf - n)) > 0 || (r < 0 && errno == EINTR)))
        if (r > 0) n += (size_t)r;
    const int read_errno = r < 0 ? errno : 0;
    close(fd);
    if (read_errno || n > SIM_SCENARIO_MAX_BYTES) {
        if (err && err_len) {
            if (read_errno)
                snprintf(err, err_len, "%s: cannot read: %s", path, strerror(read_errno));
            else
                snprintf(err, err_len, "%s: more than the %d bytes a scenario may have", path, SIM_SCENARIO_MAX_BYTES);
        }
        return SIM_ERR_IO;
    }
    buf[n] = '\0';
    if (memchr(buf, '\0', n)) {
        if (err && err_len) snprintf(err, err_len, "%s: contains a NUL byte; not a text file", path);
        return SIM_ERR_SYNTAX;
    }
    return sim_scenario_parse(sc, buf, path, err, err_len);
}

double sim_profile_at(const sim_point_t *pts, int n, int64_t t_us, double fallback)
{
    if (n == 0) return fallback;
    if (t_us <= pts[0].t_us) return pts[0].value;
    for (int i = 1; i < n; i++)
        if (t_us < pts[i].t_us) {
            double f = (double)(t_us - pts[i - 1].t_us) / (double)(pts[i].t_us - pts[i - 1].t_us);
            return pts[i - 1].value + f * (pts[i].value - pts[i - 1].value);
        }
    return pts[n - 1].value;
}

double sim_viscosity_factor_at(const sim_scenario_t *sc, int64_t t_us)
{
    double f = sc->viscosity_factor;
    for (int i = 0; i < sc->n_events && sc->events[i].t_us <= t_us; i++)
        if (sc->events[i].kind == SIM_EV_VISCOSITY_FACTOR) f = sc->events[i].factor;
    return f;
}
