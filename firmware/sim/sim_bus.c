/* Bus timing. A frame's bit stream SOF, 11-bit id, RTR, IDE, r0 (extended: SOF, 11 base
 * bits, SRR, IDE, 18 bits, RTR, r1, r0), DLC, data, CRC-15 is stuffed (a complement bit
 * after 5 equal bits), then CRC delimiter, ACK slot, ACK delimiter, 7 EOF and
 * 3 intermission bits (13, never stuffed) follow. */
#include "sim_bus.h"

#include <string.h>

#include "sim_scenario.h"

sim_frame_t sim_frame_from_dxm(const dxm_frame_t *f)
{
    sim_frame_t out;
    memset(&out, 0, sizeof out);
    out.id = f->id;
    out.dlc = f->dlc;
    memcpy(out.data, f->data, sizeof out.data);
    return out;
}

int sim_frame_to_dxm(const sim_frame_t *f, dxm_frame_t *out)
{
    if (f->ext || f->id > 0x7FF) return -1;
    memset(out, 0, sizeof *out);
    out->id = (uint16_t)f->id;
    out->dlc = f->dlc;
    memcpy(out->data, f->data, sizeof out->data);
    return 0;
}

void sim_bus_init(sim_bus_t *bus, uint32_t bitrate_bps)
{
    memset(bus, 0, sizeof *bus);
    bus->bitrate_bps = bitrate_bps;
    bus->in_flight = -1;
}

int sim_bus_queue(sim_bus_t *bus, int station, const sim_frame_t *frame, int64_t now_us)
{
    sim_txq_t *q = &bus->st[station];
    if (q->len == SIM_BUS_QUEUE) {
        bus->overflows++;
        return SIM_ERR_BUS;
    }
    sim_queued_t *e = &q->q[(q->head + q->len) % SIM_BUS_QUEUE];
    e->frame = *frame;
    e->ready_us = now_us;
    q->len++;
    return SIM_OK;
}

static int put_bits(uint8_t *bits, int n, uint32_t v, int width)
{
    for (int i = width - 1; i >= 0; i--) bits[n++] = (v >> i) & 1;
    return n;
}

int sim_bus_frame_bits(const sim_frame_t *frame)
{
    uint8_t bits[1 + 32 + 3 + 4 + 64 + 15];
    int n = 0;
    bits[n++] = 0; /* SOF */
    if (frame->ext) {
        n = put_bits(bits, n, frame->id >> 18, 11);
        bits[n++] = 1; /* SRR */
        bits[n++] = 1; /* IDE */
        n = put_bits(bits, n, frame->id & 0x3FFFF, 18);
        bits[n++] = 0; /* RTR */
        bits[n++] = 0; /* r1 */
    } else {
        n = put_bits(bits, n, frame->id, 11);
        bits[n++] = 0; /* RTR */
        bits[n++] = 0; /* IDE */
    }
    bits[n++] = 0; /* r0 */
    n = put_bits(bits, n, frame->dlc, 4);
    for (int b = 0; b < frame->dlc && b < 8; b++) n = put_bits(bits, n, frame->data[b], 8);
    uint16_t crc = 0; /* CRC-15/CAN, polynomial 0x4599 */
    for (int k = 0; k < n; k++) {
        int nxt = bits[k] ^ ((crc >> 14) & 1);
        crc = (uint16_t)((crc << 1) & 0x7FFF);
        if (nxt) crc ^= 0x4599;
    }
    for (int i = 14; i >= 0; i--) bits[n++] = (crc >> i) & 1;
    int stuffed = 0, run = 0, last = -1;
    for (int k = 0; k < n; k++) {
        if (bits[k] == last)
            run++;
        else {
            last = bits[k];
            run = 1;
        }
        if (run == 5) { /* stuff bit of the other level starts a new run */
            stuffed++;
            last = !last;
            run = 1;
        }
    }
    return n + stuffed + 13;
}

int sim_bus_pending(const sim_bus_t *bus)
{
    for (int s = 0; s < SIM_BUS_STATIONS; s++)
        if (bus->st[s].len) return 1;
    return 0;
}

/* The arbitration field as one number, lower wins: 11 base bits, then RTR/SRR and IDE
 * (0 0 for a standard frame, 1 1 for an extended one), then the 18 extension bits. */
static uint64_t arbitration_key(const sim_frame_t *f)
{
    if (!f->ext) return (uint64_t)f->id << 20;
    return ((uint64_t)(f->id >> 18) << 20) | (3u << 18) | (f->id & 0x3FFFF);
}

void sim_bus_begin(sim_bus_t *bus, int64_t start_us)
{
    int best = -1;
    uint64_t best_key = 0;
    for (int s = 0; s < SIM_BUS_STATIONS; s++) {
        const sim_txq_t *q = &bus->st[s];
        if (q->len == 0) continue;
        uint64_t key = arbitration_key(&q->q[q->head].frame);
        if (best < 0 || key < best_key) {
            best = s;
            best_key = key;
        }
    }
    if (best < 0) return;
    const sim_frame_t *f = &bus->st[best].q[bus->st[best].head].frame;
    int64_t ns = (int64_t)sim_bus_frame_bits(f) * 1000000000LL / bus->bitrate_bps;
    int64_t dur_us = (ns + 999) / 1000; /* whole microseconds, rounded up */
    if (dur_us < 1) dur_us = 1;
    bus->in_flight = best;
    bus->end_us = start_us + dur_us;
    bus->busy_ns += (uint64_t)ns;
}

int sim_bus_complete(sim_bus_t *bus, sim_frame_t *frame)
{
    int s = bus->in_flight;
    sim_txq_t *q = &bus->st[s];
    *frame = q->q[q->head].frame;
    q->head = (q->head + 1) % SIM_BUS_QUEUE;
    q->len--;
    bus->in_flight = -1;
    bus->free_us = bus->end_us;
    bus->frames++;
    return s;
}
