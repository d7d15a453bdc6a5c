/* The simulator's event loop: bus frame ends, SYNC instants and plant ticks in time order.
 * Bus faults act where a node's frame meets the bus (after its can_send); sensor faults
 * act inside the HAL the node reads through. */
#include "sim.h"

#include <math.h>
#include <string.h>

#define TWO_PI 6.283185307179586476925
#define STATION_PRESSURE 7
/* The current noise has a stream of its own ("current" in ASCII mixed into the seed), so that
 * the other streams, and with them every other frame, do not depend on it. */
#define SIM_RNG_CURRENT_SALT 0x63757272656E74ULL

const uint32_t sim_encoder_offset_counts[SIM_JOINTS] = {104857, 314572, 524288, 733001, 943718, 52428};

/* ---- fault windows and bus-boundary injection ---------------------------------------- */

static int in_window(const sim_event_t *ev, int64_t t_us)
{
    return t_us >= ev->t_us && t_us < ev->t_us + ev->duration_us;
}

static void note(sim_event_result_t *r, int64_t t_us)
{
    if (r->applied == 0) r->first_us = t_us;
    r->last_us = t_us;
    r->applied++;
}

/* Which scenario event (if any) applies to a bus event kind at t for this id/node. */
static int active_event(const sim_t *sim, sim_event_kind_t kind, int key, int64_t t_us)
{
    const sim_scenario_t *sc = sim->sc;
    for (int i = 0; i < sc->n_events; i++) {
        const sim_event_t *ev = &sc->events[i];
        if (ev->kind != kind || ev->t_us > t_us) continue;
        switch (kind) {
        case SIM_EV_CRC:
        case SIM_EV_DROP:
        case SIM_EV_REPEAT:
            if (ev->can_id == key && sim->remaining[i] > 0) return i;
            break;
        case SIM_EV_SILENT:
        case SIM_EV_ENCODER_FAULT:
            if (ev->node == key && in_window(ev, t_us)) return i;
            break;
        case SIM_EV_PRESSURE_FAULT:
        case SIM_EV_SYNC_MISSING:
            if (in_window(ev, t_us)) return i;
            break;
        default: break;
        }
    }
    return -1;
}

static int node_of_station(int station) { return station == STATION_PRESSURE ? (int)DXM_NODE_PRESSURE : station; }

/* Count fault bits a node put into its frames, against the event window that explains them. */
static void count_fault_bits(sim_t *sim, int station, const dxm_frame_t *f)
{
    dxm_class_t cls = dxm_classify(f->id);
    if (cls.kind == DXM_KIND_JOINT_STATE) {
        dxm_joint_state_t js;
        if (dxm_unpack_joint_state(f, &js) == 0 && js.encoder_fault) {
            sim->encoder_fault_frames[cls.index - 1]++;
            int i = active_event(sim, SIM_EV_ENCODER_FAULT, station, sim->now_us);
            if (i >= 0) note(&sim->result[i], sim->now_us);
        }
    } else if (cls.kind == DXM_KIND_PRESSURE) {
        dxm_pressure_t pr;
        if (dxm_unpack_pressure(f, &pr) == 0 && pr.sensor_fault) {
            sim->sensor_fault_frames++;
            int i = active_event(sim, SIM_EV_PRESSURE_FAULT, 0, sim->now_us);
            if (i >= 0) note(&sim->result[i], sim->now_us);
        }
    }
}

/* The dexmon frame on the bus with the scenario's drop / crc / repeat applied. */
static int dexmon_to_bus(sim_t *sim, int station, const dxm_frame_t *frame)
{
    int64_t t = sim->now_us;
    int i;
    if ((i = active_event(sim, SIM_EV_DROP, frame->id, t)) >= 0) {
        sim->remaining[i]--;
        note(&sim->result[i], t);
        return 0;
    }
    sim_frame_t f = sim_frame_from_dxm(frame);
    if ((i = active_event(sim, SIM_EV_CRC, frame->id, t)) >= 0) {
        sim->remaining[i]--;
        note(&sim->result[i], t);
        f.data[7] ^= 0x5A; /* any non-zero XOR makes the CRC wrong */
    }
    int copies = 1;
    if ((i = active_event(sim, SIM_EV_REPEAT, frame->id, t)) >= 0) {
        sim->remaining[i]--;
        note(&sim->result[i], t);
        copies = 2;
    }
    for (int c = 0; c < copies; c++) {
        int rc = sim_bus_queue(&sim->bus, station, &f, t);
        if (rc) return rc;
    }
    return 0;
}

/* A frame leaving a station: silent, then (dexmon) drop / crc / repeat or the frames of the
 * scenario's protocol, then the transmit queue. The translation runs for a silent node too:
 * the node runs on, and so do its drive state, counters and EMCY state. */
static int to_bus(sim_t *sim, int station, const dxm_frame_t *frame)
{
    int64_t t = sim->now_us;
    sim_frame_t out[SIM_PROTO_MAX_OUT];
    int n = sim->sc->protocol == SIM_PROTO_DEXMON ? 0 : sim_proto_translate(sim->sc->protocol, &sim->proto, frame, out);
    int i = station ? active_event(sim, SIM_EV_SILENT, node_of_station(station), t) : -1;
    if (i >= 0) {
        dxm_kind_t k = dxm_classify(frame->id).kind;
        note(&sim->result[i], t);
        sim->result[i].by_id[k == DXM_KIND_JOINT_MOTOR ? 1 : k == DXM_KIND_HEARTBEAT ? 2 : 0]++;
        return 0; /* the node believes it sent it */
    }
    count_fault_bits(sim, station, frame);
    if (sim->sc->protocol == SIM_PROTO_DEXMON) return dexmon_to_bus(sim, station, frame);
    for (int k = 0; k < n; k++) {
        int rc = sim_bus_queue(&sim->bus, station, &out[k], t);
        if (rc) return rc;
    }
    return 0;
}

/* ---- the HAL the nodes see ------------------------------------------------------------ */

static int hal_can_send(void *ctx, const dxm_frame_t *frame)
{
    sim_hal_ctx_t *c = ctx;
    return to_bus(c->sim, c->station, frame);
}

static int hal_encoder_read(void *ctx, uint32_t *counts)
{
    sim_hal_ctx_t *c = ctx;
    sim_t *sim = c->sim;
    int j = c->station - 1;
    if (active_event(sim, SIM_EV_ENCODER_FAULT, c->station, sim->now_us) >= 0)
        return -1; /* the encoder does not answer */
    double q = sim_plant_q_at(&sim->plant, j, sim->now_us);
    double x =
        q / TWO_PI * (double)DXM_ENCODER_COUNTS + sim->sc->encoder_noise_counts * sim_rng_gauss(&sim->rng_encoder);
    int64_t n = (int64_t)llround(x) + (int64_t)sim_encoder_offset_counts[j];
    int64_t m = (int64_t)DXM_ENCODER_COUNTS;
    *counts = (uint32_t)(((n % m) + m) % m);
    return 0;
}

static int hal_drive_read(void *ctx, dxm_drive_sample_t *out)
{
    sim_hal_ctx_t *c = ctx;
    const sim_plant_t *pl = &c->sim->plant;
    int j = c->station - 1;
    memset(out, 0, sizeof *out);
    double i = pl->current_a[j] + c->sim->sc->current_noise_a * sim_rng_gauss(&c->sim->rng_current);
    out->current_a = (float)i;
    out->speed_rad_s = (float)(sim_actuators[j].ratio * pl->qd_rad_s[j]);
    out->winding_temp_c = (float)pl->winding_temp_c[j];
    out->enabled = true;
    out->overcurrent = fabs(out->current_a) > 1.2 * SIM_PEAK_CURRENT_A;
    return 0;
}

/* Transducer: I = 4 + 16 p / 120 MPa, saturating at 3.8 and 20.5 mA (NE43 measuring band);
 * a pressure_fault forces 2.0 mA (low) or 22.0 mA (high). */
static double transducer_ma(sim_t *sim)
{
    int i = active_event(sim, SIM_EV_PRESSURE_FAULT, 0, sim->now_us);
    if (i >= 0) return sim->sc->events[i].high ? 22.0 : 2.0;
    double p = sim->plant.p_pa + sim->sc->pressure_noise_pa * sim_rng_gauss(&sim->rng_pressure);
    double ma = 4.0 + 16.0 * p / 120e6;
    return ma < 3.8 ? 3.8 : ma > 20.5 ? 20.5 : ma;
}

/* PT100, IEC 60751 Callendar-Van Dusen: R = R0 (1 + A T + B T^2 + C (T - 100) T^3 [T < 0]). */
static double pt100_ohm(double t_c)
{
    const double a = 3.9083e-3, b = -5.775e-7, c = -4.183e-12;
    double r = 1.0 + a * t_c + b * t_c * t_c;
    if (t_c < 0) r += c * (t_c - 100.0) * t_c * t_c * t_c;
    return 100.0 * r;
}

static int hal_adc_read(void *ctx, uint8_t channel, uint32_t *code)
{
    sim_hal_ctx_t *c = ctx;
    sim_t *sim = c->sim;
    const dxm_pressure_node_cfg_t *cfg = &sim->pressure_cfg;
    double full = ldexp(1.0, cfg->adc_bits);
    double x;
    if (channel == cfg->pressure_channel) /* loop current through the shunt vs. the reference */
        x = transducer_ma(sim) * 1e-3 * cfg->shunt_ohm / cfg->adc_vref_v * full;
    else if (channel == cfg->temperature_channel) { /* ratiometric against the reference resistor */
        double t = sim->plant.temp_c + sim->sc->temperature_noise_c * sim_rng_gauss(&sim->rng_temperature);
        x = pt100_ohm(t) / cfg->pt100_ref_ohm * full;
    } else
        return -1;
    x = floor(x + 0.5);
    if (x < 0) x = 0;
    if (x > full - 1) x = full - 1;
    *code = (uint32_t)x;
    return 0;
}

/* ---- the loop ----------------------------------------------------------------------- */

static void call_result(sim_t *sim, int rc)
{
    if (rc) sim->node_errors++;
}

static void send_sync(sim_t *sim)
{
    sim->sync_counter = (uint8_t)(sim->sync_counter >= DXM_SYNC_COUNTER_MAX ? 1 : sim->sync_counter + 1);
    int i = active_event(sim, SIM_EV_SYNC_MISSING, 0, sim->now_us);
    if (i >= 0) { /* the controller's SYNC timer runs on, but nothing is sent */
        note(&sim->result[i], sim->now_us);
        return;
    }
    dxm_sync_t s = {sim->sync_counter};
    dxm_frame_t f;
    dxm_pack_sync(&s, &f);
    if (to_bus(sim, 0, &f)) sim->node_errors++;
}

static void deliver(sim_t *sim, const sim_frame_t *f)
{
    dxm_frame_t sync;
    if (f->id != DXM_ID_SYNC || sim_frame_to_dxm(f, &sync)) return; /* the nodes only listen to SYNC */
    sim_plant_sample(&sim->plant, sim->now_us);                     /* the drives sample where the encoders do */
    for (int j = 0; j < SIM_JOINTS; j++)
        call_result(sim, dxm_joint_node_on_frame(&sim->joints[j], &sync, (uint64_t)sim->now_us));
}

/* Frames per id that reached the bus (extended ids in a short table of their own). */
static void count_frame(sim_t *sim, const sim_frame_t *f)
{
    if (!f->ext) {
        sim->frames_by_id[f->id & 0x7FF]++;
        return;
    }
    int k = 0;
    while (k < sim->n_ext_ids && sim->ext_ids[k] != f->id) k++;
    if (k == SIM_MAX_EXT_IDS) return;
    if (k == sim->n_ext_ids) sim->ext_ids[sim->n_ext_ids++] = f->id;
    sim->ext_frames[k]++;
}

static void tick(sim_t *sim)
{
    const sim_scenario_t *sc = sim->sc;
    sim_plant_step(&sim->plant, sim->now_us);
    while (sim->next_motion_event < sc->n_events && sc->events[sim->next_motion_event].t_us <= sim->now_us)
        sim_plant_command(&sim->plant, &sc->events[sim->next_motion_event++]);
    for (int j = 0; j < SIM_JOINTS; j++) call_result(sim, dxm_joint_node_tick(&sim->joints[j], (uint64_t)sim->now_us));
    call_result(sim, dxm_pressure_node_tick(&sim->pressure, (uint64_t)sim->now_us));
}

static int setup(sim_t *sim)
{
    const sim_scenario_t *sc = sim->sc;
    sim_plant_init(&sim->plant, sc);
    sim_bus_init(&sim->bus, sc->bitrate_bps);
    sim_rng_seed(&sim->rng_encoder, sc->seed * 3 + 0);
    sim_rng_seed(&sim->rng_pressure, sc->seed * 3 + 1);
    sim_rng_seed(&sim->rng_temperature, sc->seed * 3 + 2);
    sim_rng_seed(&sim->rng_current, sc->seed ^ SIM_RNG_CURRENT_SALT);
    for (int i = 0; i < sc->n_events; i++) {
        sim->remaining[i] = sc->events[i].count;
        sim->result[i].first_us = sim->result[i].last_us = -1;
    }
    for (int s = 1; s < SIM_BUS_STATIONS; s++) {
        sim->hal_ctx[s].sim = sim;
        sim->hal_ctx[s].station = s;
        dxm_hal_t *h = &sim->hal[s];
        memset(h, 0, sizeof *h);
        h->ctx = &sim->hal_ctx[s];
        h->can_send = hal_can_send;
        if (s == STATION_PRESSURE) {
            h->adc_read = hal_adc_read;
        } else {
            h->encoder_read = hal_encoder_read;
            h->drive_read = hal_drive_read;
        }
    }
    for (int j = 0; j < SIM_JOINTS; j++) {
        dxm_joint_node_cfg_t cfg;
        dxm_joint_node_default_cfg(&cfg, (uint8_t)(j + 1));
        cfg.encoder_offset_counts = sim_encoder_offset_counts[j];
        int rc = dxm_joint_node_init(&sim->joints[j], &sim->hal[j + 1], &cfg);
        if (rc) return rc;
    }
    dxm_pressure_node_default_cfg(&sim->pressure_cfg);
    return dxm_pressure_node_init(&sim->pressure, &sim->hal[STATION_PRESSURE], &sim->pressure_cfg);
}

int sim_run(sim_t *sim, const sim_scenario_t *sc, sim_emit_fn emit, void *emit_ctx)
{
    memset(sim, 0, sizeof *sim);
    sim->sc = sc;
    sim->emit = emit;
    sim->emit_ctx = emit_ctx;
    int rc = setup(sim);
    if (rc) return rc;
    int64_t next_tick = 0, next_sync = sc->sync_period_us, end = sc->duration_us;
    for (;;) {
        int64_t t_other = next_tick < next_sync ? next_tick : next_sync;
        if (sim->bus.in_flight < 0 && sim_bus_pending(&sim->bus)) {
            int64_t start = sim->bus.free_us > sim->now_us ? sim->bus.free_us : sim->now_us;
            if (start < t_other) { /* everything queued up to start is in: arbitrate */
                sim_bus_begin(&sim->bus, start);
                continue;
            }
        } else if (sim->bus.in_flight >= 0 && sim->bus.end_us <= t_other) {
            if (sim->bus.end_us > end) break;
            sim->now_us = sim->bus.end_us;
            sim_frame_t f;
            sim_bus_complete(&sim->bus, &f);
            count_frame(sim, &f);
            if (emit && emit(emit_ctx, sim->now_us, &f) < 0) return SIM_ERR_IO;
            deliver(sim, &f);
            continue;
        }
        if (t_other >= end) break;
        sim->now_us = t_other;
        if (next_sync == t_other) {
            send_sync(sim);
            next_sync += sc->sync_period_us;
        }
        if (next_tick == t_other) {
            tick(sim);
            next_tick += sc->tick_us;
        }
    }
    sim->max_speed_ratio = sim->plant.max_ratio;
    return sim->bus.overflows ? SIM_ERR_BUS : SIM_OK;
}

int sim_format_candump(char *buf, int64_t epoch_us, int64_t t_us, const char *iface, const sim_frame_t *frame)
{
    static const char hex[] = "0123456789ABCDEF";
    int64_t t = epoch_us + t_us;
    int n = sprintf(buf, frame->ext ? "(%lld.%06lld) %s %08X#" : "(%lld.%06lld) %s %03X#", (long long)(t / 1000000),
                    (long long)(t % 1000000), iface, (unsigned)frame->id);
    for (int i = 0; i < frame->dlc && i < 8; i++) {
        buf[n++] = hex[frame->data[i] >> 4];
        buf[n++] = hex[frame->data[i] & 15];
    }
    buf[n++] = '\n';
    buf[n] = '\0';
    return n;
}
