/* sim_scenario: the plant simulator's scenario file (format in README.md): `key value`
 * lines, `pressure`/`temperature` breakpoints and timed `at <t_s> <event> <args>` lines. */
#ifndef SIM_SCENARIO_H
#define SIM_SCENARIO_H

#include <stddef.h>
#include <stdint.h>

#include "sim_oil.h"
#include "sim_proto.h"

#define SIM_MAX_POINTS 64
#define SIM_MAX_EVENTS 256

/* Every function returning int returns 0 or one of these. */
typedef enum {
    SIM_OK = 0,
    SIM_ERR_IO = -1,     /* file cannot be opened or read, or output cannot be written */
    SIM_ERR_SYNTAX = -2, /* unknown key/event, missing or extra field, bad number */
    SIM_ERR_RANGE = -3,  /* a value outside its documented range */
    SIM_ERR_FULL = -4,   /* more than SIM_MAX_POINTS breakpoints or SIM_MAX_EVENTS events */
    SIM_ERR_ORDER = -5,  /* breakpoint times not strictly increasing */
    SIM_ERR_BUS = -6     /* a node's transmit queue overflowed (bus overloaded) */
} sim_err_t;

typedef enum {
    SIM_EV_MOVE,             /* point-to-point move to q_deg at speed_fraction of q̇_lim */
    SIM_EV_DASH,             /* tool along dir as fast as allowed for duration, then stop */
    SIM_EV_FAST_TEST,        /* dashes along +x -x +y -y +z -z, each slot_s, back between */
    SIM_EV_CRC,              /* corrupt the CRC byte of the next count frames of can_id */
    SIM_EV_DROP,             /* drop the next count frames of can_id */
    SIM_EV_REPEAT,           /* send each of the next count frames of can_id twice */
    SIM_EV_SILENT,           /* node's frames do not reach the bus for duration */
    SIM_EV_ENCODER_FAULT,    /* joint's encoder_read fails for duration */
    SIM_EV_PRESSURE_FAULT,   /* transducer current out of NE43 band (low/high) for duration */
    SIM_EV_SYNC_MISSING,     /* controller sends no SYNC for duration */
    SIM_EV_VISCOSITY_FACTOR, /* the plant's true viscosity factor becomes factor from t on */
    SIM_EV_KIND_COUNT
} sim_event_kind_t;

typedef struct {
    sim_event_kind_t kind;
    int64_t t_us;             /* start time */
    int64_t duration_us;      /* DASH, FAST_TEST (slot), SILENT, *_FAULT, SYNC_MISSING */
    int64_t dash_us;          /* FAST_TEST: dash length in each slot */
    uint16_t can_id;          /* CRC, DROP, REPEAT */
    uint32_t count;           /* CRC, DROP, REPEAT */
    uint8_t node;             /* SILENT: 1..6 or 16; ENCODER_FAULT: joint 1..6 */
    uint8_t high;             /* PRESSURE_FAULT: 1 = high band (> 21 mA), 0 = low (< 3.6 mA) */
    double q_deg[SIM_JOINTS]; /* MOVE */
    double dir[3];            /* DASH */
    double speed_fraction;    /* MOVE, DASH: 0 < f <= 1 of q̇_lim */
    double factor;            /* VISCOSITY_FACTOR */
    int line;                 /* line in the scenario file, for messages */
} sim_event_t;

typedef struct {
    int64_t t_us;
    double value; /* pressure in Pa or temperature in °C */
} sim_point_t;

typedef struct {
    int64_t duration_us;
    uint64_t seed;
    int64_t sync_period_us;
    int64_t tick_us;
    uint32_t bitrate_bps;
    sim_proto_t protocol; /* the frames the arm puts on its bus */
    sim_oil_t oil;
    int viscosity_temp_correction;
    double encoder_noise_counts; /* standard deviation of the encoder reading */
    double accel_limit_rad_s2;
    double posture_deg[SIM_JOINTS]; /* start posture */
    double pressure_noise_pa;       /* transducer noise, standard deviation */
    double temperature_noise_c;     /* PT100 noise, standard deviation */
    /* The plant's own truth (doc/MODEL.md §9), apart from the monitor's configuration: */
    double viscosity_factor;             /* μ_true = factor · μ_table(p, T) until a step event */
    double seal_friction_nm[SIM_JOINTS]; /* f_c at the joint */
    double current_noise_a;              /* current sensor noise, standard deviation */
    double torque_constant_scale;        /* K_t against the nominal τ_mot_max / 10 A */
    int n_pressure, n_temperature, n_events;
    sim_point_t pressure[SIM_MAX_POINTS];    /* value in Pa */
    sim_point_t temperature[SIM_MAX_POINTS]; /* value in °C */
    sim_event_t events[SIM_MAX_EVENTS];      /* sorted by t_us, file order kept on ties */
} sim_scenario_t;

/* The defaults of every key (README.md). */
void sim_scenario_defaults(sim_scenario_t *sc);
/* Parse scenario text (NUL-terminated) into sc (starting from the defaults). On error,
 * err receives "<file_name>:<line>: field '<field>': <what>" and the error is returned. */
int sim_scenario_parse(sim_scenario_t *sc, const char *text, const char *file_name, char *err, size_t err_len);
/* The scenario's events against its protocol: crc, drop and repeat name frames of the arm's
 * own protocol, so they need protocol dexmon. SIM_ERR_RANGE with "<file_name>:<line>: field
 * 'can_id': ..." naming the first such event otherwise (sim_scenario_parse calls it; call it
 * again after changing sc->protocol). */
int sim_scenario_check_protocol(const sim_scenario_t *sc, const char *file_name, char *err, size_t err_len);
/* Read and parse a file; SIM_ERR_IO if it cannot be opened or read, is not a regular file
 * (a device, FIFO or directory is refused before a byte is read) or is larger than
 * SIM_SCENARIO_MAX_BYTES (the message names the file). */
#define SIM_SCENARIO_MAX_BYTES (256 * 1024)
int sim_scenario_load(sim_scenario_t *sc, const char *path, char *err, size_t err_len);

/* Piecewise-linear value of breakpoints at t_us (held before the first and after the last);
 * fallback if there are none. */
double sim_profile_at(const sim_point_t *pts, int n, int64_t t_us, double fallback);

/* Default current_noise_a: a drive's phase-current measurement, a few mA. */
#define SIM_CURRENT_NOISE_DEFAULT_A 0.005
/* Range of viscosity_factor (key and event). */
#define SIM_FACTOR_MIN 0.1
#define SIM_FACTOR_MAX 10.0
/* The plant's viscosity factor at t_us: that of the last viscosity_factor event at or before
 * t_us, else sc->viscosity_factor. */
double sim_viscosity_factor_at(const sim_scenario_t *sc, int64_t t_us);

/* Event name as written in the file ("move", "crc", ...). */
const char *sim_event_name(sim_event_kind_t kind);

#endif
