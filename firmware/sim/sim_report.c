/* The expected-counts sidecar of a run: one `key=value` line per injected event. */
#include <inttypes.h>

#include "sim.h"

static double sec(int64_t t_us) { return (double)t_us * 1e-6; }

/* The plant's own truth (doc/MODEL.md §9): what an estimator run on the log should recover. */
static void write_plant(const sim_scenario_t *sc, FILE *out)
{
    fprintf(out, "plant oil=%s viscosity_temperature_correction=%s viscosity_factor=%.9g", sim_oil_name(sc->oil),
            sc->viscosity_temp_correction ? "on" : "off", sc->viscosity_factor);
    for (int j = 0; j < SIM_JOINTS; j++)
        fprintf(out, "%s%.9g", j ? "," : " seal_friction_nm=", sc->seal_friction_nm[j]);
    for (int j = 0; j < SIM_JOINTS; j++)
        fprintf(out, "%s%.9g", j ? "," : " torque_constant_nm_a=", sim_plant_torque_constant_nm_a(sc, j));
    fprintf(out, " current_noise_a=%.9g\n", sc->current_noise_a);
}

/* Extended ids (vendor protocol) in increasing order, 8 hex digits as candump writes them. */
static void write_ext_ids(const sim_t *sim, FILE *out)
{
    uint32_t last = 0;
    for (int done = 0; done < sim->n_ext_ids; done++) {
        int best = -1;
        for (int k = 0; k < sim->n_ext_ids; k++)
            if ((done == 0 || sim->ext_ids[k] > last) && (best < 0 || sim->ext_ids[k] < sim->ext_ids[best])) best = k;
        last = sim->ext_ids[best];
        fprintf(out, "frames_id id=0x%08X n=%" PRIu64 "\n", last, sim->ext_frames[best]);
    }
}

int sim_write_expected(const sim_t *sim, FILE *out, const char *log_name)
{
    const sim_scenario_t *sc = sim->sc;
    fprintf(out, "# dexmon-sim: what was injected into %s (format: firmware/sim/README.md)\n",
            log_name ? log_name : "the log");
    fprintf(out, "seed %" PRIu64 "\n", sc->seed);
    fprintf(out, "epoch_s %lld.%06lld\n", SIM_LOG_EPOCH_US / 1000000, SIM_LOG_EPOCH_US % 1000000);
    fprintf(out, "duration_s %.6f\n", sec(sc->duration_us));
    write_plant(sc, out);
    if (sc->protocol != SIM_PROTO_DEXMON) fprintf(out, "protocol %s\n", sim_proto_name(sc->protocol));
    uint64_t total = 0;
    for (int id = 0; id < 0x800; id++) total += sim->frames_by_id[id];
    for (int k = 0; k < sim->n_ext_ids; k++) total += sim->ext_frames[k];
    fprintf(out, "frames %" PRIu64 "\n", total);
    for (int id = 0; id < 0x800; id++)
        if (sim->frames_by_id[id]) fprintf(out, "frames_id id=0x%03X n=%" PRIu64 "\n", id, sim->frames_by_id[id]);
    write_ext_ids(sim, out);
    for (int i = 0; i < sc->n_events; i++) {
        const sim_event_t *ev = &sc->events[i];
        const sim_event_result_t *r = &sim->result[i];
        switch (ev->kind) {
        case SIM_EV_CRC:
        case SIM_EV_DROP:
        case SIM_EV_REPEAT:
            fprintf(out, "%s id=0x%03X t_s=%.6f count=%u", sim_event_name(ev->kind), ev->can_id, sec(ev->t_us),
                    ev->count);
            break;
        case SIM_EV_SILENT:
            fprintf(out, "silent node=%u t_s=%.6f duration_s=%.6f data=%u motor=%u heartbeat=%u", ev->node,
                    sec(ev->t_us), sec(ev->duration_us), r->by_id[0], r->by_id[1], r->by_id[2]);
            break;
        case SIM_EV_ENCODER_FAULT:
            fprintf(out, "encoder_fault joint=%u t_s=%.6f duration_s=%.6f", ev->node, sec(ev->t_us),
                    sec(ev->duration_us));
            break;
        case SIM_EV_PRESSURE_FAULT:
            fprintf(out, "pressure_fault band=%s t_s=%.6f duration_s=%.6f", ev->high ? "high" : "low", sec(ev->t_us),
                    sec(ev->duration_us));
            break;
        case SIM_EV_SYNC_MISSING:
            fprintf(out, "sync_missing t_s=%.6f duration_s=%.6f", sec(ev->t_us), sec(ev->duration_us));
            break;
        case SIM_EV_VISCOSITY_FACTOR: /* plant truth, nothing applied to frames */
            fprintf(out, "viscosity_factor t_s=%.6f factor=%.9g line=%d\n", sec(ev->t_us), ev->factor, ev->line);
            continue;
        default: continue; /* motion events inject nothing */
        }
        fprintf(out, " applied=%u first_s=%.6f last_s=%.6f line=%d\n", r->applied,
                r->first_us < 0 ? -1.0 : sec(r->first_us), r->last_us < 0 ? -1.0 : sec(r->last_us), ev->line);
    }
    fprintf(out, "total encoder_fault_frames=%u,%u,%u,%u,%u,%u sensor_fault_frames=%u\n", sim->encoder_fault_frames[0],
            sim->encoder_fault_frames[1], sim->encoder_fault_frames[2], sim->encoder_fault_frames[3],
            sim->encoder_fault_frames[4], sim->encoder_fault_frames[5], sim->sensor_fault_frames);
    return ferror(out) ? SIM_ERR_IO : SIM_OK;
}
