/* Unit test of dxm_frames: the header's worked examples, every frame kind packed and unpacked
 * at the edges of its fields (bytes written out by hand from doc/PROTOCOL.md), errors, classify,
 * CRC-8/SAE-J1850 against the catalogue and AUTOSAR check values, and the unit helpers. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "dxm_frames.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define N(a) (sizeof(a) / sizeof((a)[0]))

static dxm_frame_t mk(uint16_t id, uint8_t dlc, const uint8_t *data)
{
    dxm_frame_t f = {id, dlc, {0}};
    memcpy(f.data, data, dlc);
    return f;
}

static void assert_frame(const dxm_frame_t *f, uint16_t id, uint8_t dlc, const uint8_t *data)
{
    assert_int_equal(f->id, id);
    assert_int_equal(f->dlc, dlc);
    assert_memory_equal(f->data, data, dlc);
    for (int i = dlc; i < 8; i++) assert_int_equal(f->data[i], 0);
}

/* ---- CRC ---- */

static void test_frames_crc8_check_values(void **state)
{
    (void)state;
    /* CRC catalogue check value, and the AUTOSAR SWS CRC Library table for CRC8 (SAE J1850). */
    static const struct {
        const char *hex;
        uint8_t crc;
    } cases[] = {
        {"313233343536373839", 0x4B}, /* "123456789" */
        {"00000000", 0x59},           {"F20183", 0x37}, {"0FAA0055", 0x79}, {"00FF5511", 0xB8},
        {"332255AABBCCDDEEFF", 0xCB}, {"926B55", 0x8C}, {"FFFFFFFF", 0x74}, {"", 0x00},
    };
    for (size_t i = 0; i < N(cases); i++) {
        uint8_t buf[16];
        size_t n = strlen(cases[i].hex) / 2;
        for (size_t k = 0; k < n; k++) {
            unsigned v;
            sscanf(cases[i].hex + 2 * k, "%2x", &v);
            buf[k] = (uint8_t)v;
        }
        assert_int_equal(dxm_crc8(buf, n), cases[i].crc);
    }
    assert_int_equal(dxm_crc8((const uint8_t *)"123456789", 9), 0x4B);
}

static void test_frames_crc_covers_data_id(void **state)
{
    (void)state;
    /* Frame CRC = CRC over id low, id high, bytes 0..6 (computed by the plain CRC here). */
    dxm_frame_t f = mk(0x181, 8, (const uint8_t[]){0, 0, 4, 0, 0x39, 0x30, 0x23, 0});
    uint8_t buf[9] = {0x81, 0x01, 0, 0, 4, 0, 0x39, 0x30, 0x23};
    assert_int_equal(dxm_frame_crc(&f), dxm_crc8(buf, 9));
    assert_int_equal(dxm_frame_crc(&f), 0xC9);
    f.id = 0x182; /* same data on another id gives another CRC */
    assert_int_not_equal(dxm_frame_crc(&f), 0xC9);
    f.data[7] = 0xAA; /* byte 7 is not covered */
    f.id = 0x181;
    assert_int_equal(dxm_frame_crc(&f), 0xC9);
}

/* The frame CRC by table lookups (dxm_crc8_pow.h) against the plain byte-at-a-time CRC over
 * the nine bytes: every value of every byte (the others pseudo-random), then random frames. */
static void test_frames_crc_lookup_equals_bytewise(void **state)
{
    (void)state;
    uint32_t x = 12345u;
    for (int n = 0; n < 9 * 256 + 200000; n++) {
        uint8_t buf[10] = {0}; /* buf[9]: data[7], the CRC's own byte */
        for (int k = 0; k < 9; k++) {
            x = x * 1664525u + 1013904223u;
            buf[k] = (uint8_t)(x >> 24);
        }
        if (n < 9 * 256) buf[n / 256] = (uint8_t)(n % 256);
        dxm_frame_t f = mk((uint16_t)(buf[0] | buf[1] << 8), 8, buf + 2);
        if (dxm_frame_crc(&f) != dxm_crc8(buf, 9))
            fail_msg("frame %d: id 0x%04X: lookup 0x%02X, bytewise 0x%02X", n, f.id, dxm_frame_crc(&f),
                     dxm_crc8(buf, 9));
    }
}

/* ---- header examples ---- */

static void test_frames_header_examples(void **state)
{
    (void)state;
    dxm_frame_t f;
    /* 080#01 */
    dxm_sync_t s = {1}, s2;
    assert_int_equal(dxm_pack_sync(&s, &f), 0);
    assert_frame(&f, 0x080, 1, (const uint8_t[]){0x01});
    assert_int_equal(dxm_unpack_sync(&f, &s2), 0);
    assert_int_equal(s2.counter, 1);
    /* 181#00000400393023C9 */
    dxm_joint_state_t js = {262144, 12345, 3, false, true, false, false, 0}, js2;
    assert_int_equal(dxm_pack_joint_state(1, &js, &f), 0);
    assert_frame(&f, 0x181, 8, (const uint8_t[]){0, 0, 4, 0, 0x39, 0x30, 0x23, 0xC9});
    assert_int_equal(dxm_unpack_joint_state(&f, &js2), 0);
    assert_int_equal(js2.position_counts, 262144);
    assert_int_equal(js2.velocity_e4rad_s, 12345);
    assert_int_equal(js2.counter, 3);
    assert_true(js2.motor_enabled && !js2.encoder_fault && !js2.over_temperature && !js2.limit_switch);
    assert_int_equal(js2.crc, 0xC9);
    assert_true(fabs(dxm_counts_to_rad(js2.position_counts) - M_PI / 2) < 1e-15);
    assert_true(fabs(dxm_velocity_to_rad_s(js2.velocity_e4rad_s) - 1.2345) < 1e-12);
    /* 281#D2047B00C501055B */
    dxm_joint_motor_t jm = {1234, 123, 453, 5, false, false, 0}, jm2;
    assert_int_equal(dxm_pack_joint_motor(1, &jm, &f), 0);
    assert_frame(&f, 0x281, 8, (const uint8_t[]){0xD2, 0x04, 0x7B, 0, 0xC5, 0x01, 0x05, 0x5B});
    assert_int_equal(dxm_unpack_joint_motor(&f, &jm2), 0);
    assert_int_equal(jm2.current_ma, 1234);
    assert_int_equal(jm2.speed_e1rad_s, 123);
    assert_int_equal(jm2.winding_temp_e1c, 453);
    assert_int_equal(jm2.counter, 5);
    /* 190#A0860100F811076F */
    dxm_pressure_t p = {100000, 4600, 7, false, false, 0}, p2;
    assert_int_equal(dxm_pack_pressure(&p, &f), 0);
    assert_frame(&f, 0x190, 8, (const uint8_t[]){0xA0, 0x86, 0x01, 0, 0xF8, 0x11, 0x07, 0x6F});
    assert_int_equal(dxm_unpack_pressure(&f, &p2), 0);
    assert_int_equal(p2.pressure_kpa, 100000);
    assert_int_equal(p2.oil_temp_e2c, 4600);
    assert_true(fabs(dxm_kpa_to_pa(p2.pressure_kpa) - 100e6) < 1e-6);
    /* 701#05 */
    dxm_heartbeat_t h = {DXM_NMT_OPERATIONAL}, h2;
    assert_int_equal(dxm_pack_heartbeat(1, &h, &f), 0);
    assert_frame(&f, 0x701, 1, (const uint8_t[]){0x05});
    assert_int_equal(dxm_unpack_heartbeat(&f, &h2), 0);
    assert_int_equal(h2.nmt_state, 5);
}

/* ---- edges of range ---- */

static void test_frames_joint_state_edges(void **state)
{
    (void)state;
    static const struct {
        uint8_t joint;
        dxm_joint_state_t in;
        uint8_t bytes[7]; /* without the CRC */
    } cases[] = {
        {1, {INT32_MIN, INT16_MIN, 0, false, false, false, false, 0}, {0x00, 0x00, 0x00, 0x80, 0x00, 0x80, 0x00}},
        {2, {INT32_MAX, INT16_MAX, 14, true, true, true, true, 0}, {0xFF, 0xFF, 0xFF, 0x7F, 0xFF, 0x7F, 0xFE}},
        {3, {-1, -1, 1, true, false, false, false, 0}, {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0x11}},
        {4, {0, 0, 7, false, false, true, false, 0}, {0, 0, 0, 0, 0, 0, 0x47}},
        {5, {1048575, 1, 9, false, false, false, true, 0}, {0xFF, 0xFF, 0x0F, 0, 1, 0, 0x89}},
        {6, {-1048576, -2, 14, false, true, false, false, 0}, {0x00, 0x00, 0xF0, 0xFF, 0xFE, 0xFF, 0x2E}},
    };
    for (size_t i = 0; i < N(cases); i++) {
        dxm_frame_t f;
        dxm_joint_state_t out;
        assert_int_equal(dxm_pack_joint_state(cases[i].joint, &cases[i].in, &f), 0);
        assert_int_equal(f.id, 0x180 + cases[i].joint);
        assert_int_equal(f.dlc, 8);
        assert_memory_equal(f.data, cases[i].bytes, 7);
        assert_int_equal(f.data[7], dxm_frame_crc(&f));
        assert_int_equal(dxm_unpack_joint_state(&f, &out), 0);
        assert_int_equal(out.position_counts, cases[i].in.position_counts);
        assert_int_equal(out.velocity_e4rad_s, cases[i].in.velocity_e4rad_s);
        assert_int_equal(out.counter, cases[i].in.counter);
        assert_int_equal(out.encoder_fault, cases[i].in.encoder_fault);
        assert_int_equal(out.motor_enabled, cases[i].in.motor_enabled);
        assert_int_equal(out.over_temperature, cases[i].in.over_temperature);
        assert_int_equal(out.limit_switch, cases[i].in.limit_switch);
        assert_int_equal(out.crc, f.data[7]);
    }
}

static void test_frames_joint_motor_edges(void **state)
{
    (void)state;
    static const struct {
        uint8_t joint;
        dxm_joint_motor_t in;
        uint8_t bytes[7];
    } cases[] = {
        {1, {INT16_MIN, INT16_MIN, INT16_MIN, 0, false, false, 0}, {0x00, 0x80, 0x00, 0x80, 0x00, 0x80, 0x00}},
        {6, {INT16_MAX, INT16_MAX, INT16_MAX, 14, true, true, 0}, {0xFF, 0x7F, 0xFF, 0x7F, 0xFF, 0x7F, 0x3E}},
        {3, {-1, 0, 1, 2, true, false, 0}, {0xFF, 0xFF, 0, 0, 1, 0, 0x12}},
        {4, {0, -1, -400, 13, false, true, 0}, {0, 0, 0xFF, 0xFF, 0x70, 0xFE, 0x2D}},
    };
    for (size_t i = 0; i < N(cases); i++) {
        dxm_frame_t f;
        dxm_joint_motor_t out;
        assert_int_equal(dxm_pack_joint_motor(cases[i].joint, &cases[i].in, &f), 0);
        assert_int_equal(f.id, 0x280 + cases[i].joint);
        assert_memory_equal(f.data, cases[i].bytes, 7);
        assert_int_equal(f.data[7], dxm_frame_crc(&f));
        assert_int_equal(dxm_unpack_joint_motor(&f, &out), 0);
        assert_int_equal(out.current_ma, cases[i].in.current_ma);
        assert_int_equal(out.speed_e1rad_s, cases[i].in.speed_e1rad_s);
        assert_int_equal(out.winding_temp_e1c, cases[i].in.winding_temp_e1c);
        assert_int_equal(out.counter, cases[i].in.counter);
        assert_int_equal(out.overcurrent, cases[i].in.overcurrent);
        assert_int_equal(out.driver_fault, cases[i].in.driver_fault);
    }
}

static void test_frames_pressure_edges(void **state)
{
    (void)state;
    static const struct {
        dxm_pressure_t in;
        uint8_t bytes[7];
    } cases[] = {
        {{0, INT16_MIN, 0, false, false, 0}, {0, 0, 0, 0, 0x00, 0x80, 0x00}},
        {{UINT32_MAX, INT16_MAX, 14, true, true, 0}, {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0x7F, 0x3E}},
        {{120000, -1, 3, true, false, 0}, {0xC0, 0xD4, 0x01, 0x00, 0xFF, 0xFF, 0x13}},
        {{127500, 2500, 4, false, true, 0}, {0x0C, 0xF2, 0x01, 0x00, 0xC4, 0x09, 0x24}},
    };
    for (size_t i = 0; i < N(cases); i++) {
        dxm_frame_t f;
        dxm_pressure_t out;
        assert_int_equal(dxm_pack_pressure(&cases[i].in, &f), 0);
        assert_int_equal(f.id, 0x190);
        assert_memory_equal(f.data, cases[i].bytes, 7);
        assert_int_equal(f.data[7], dxm_frame_crc(&f));
        assert_int_equal(dxm_unpack_pressure(&f, &out), 0);
        assert_int_equal(out.pressure_kpa, cases[i].in.pressure_kpa);
        assert_int_equal(out.oil_temp_e2c, cases[i].in.oil_temp_e2c);
        assert_int_equal(out.counter, cases[i].in.counter);
        assert_int_equal(out.sensor_fault, cases[i].in.sensor_fault);
        assert_int_equal(out.over_range, cases[i].in.over_range);
    }
}

static void test_frames_sync_heartbeat_edges(void **state)
{
    (void)state;
    static const struct {
        uint8_t counter;
        int rc;
    } syncs[] = {{0, DXM_ERR_RANGE}, {1, 0}, {2, 0}, {239, 0}, {240, 0}, {241, DXM_ERR_RANGE}, {255, DXM_ERR_RANGE}};
    for (size_t i = 0; i < N(syncs); i++) {
        dxm_sync_t s = {syncs[i].counter}, out = {0};
        dxm_frame_t f;
        assert_int_equal(dxm_pack_sync(&s, &f), syncs[i].rc);
        f = mk(0x080, 1, &syncs[i].counter); /* the same value arriving on the bus */
        assert_int_equal(dxm_unpack_sync(&f, &out), syncs[i].rc);
        assert_int_equal(out.counter, syncs[i].counter);
    }
    static const struct {
        uint8_t node, state;
        int rc;
    } hbs[] = {{1, 0x00, 0},
               {6, 0x04, 0},
               {16, 0x05, 0},
               {3, 0x7F, 0},
               {0, 0x05, DXM_ERR_ID},
               {7, 0x05, DXM_ERR_ID},
               {15, 0x05, DXM_ERR_ID},
               {17, 0x05, DXM_ERR_ID},
               {1, 0x01, DXM_ERR_RANGE},
               {1, 0xFF, DXM_ERR_RANGE}};
    for (size_t i = 0; i < N(hbs); i++) {
        dxm_heartbeat_t h = {hbs[i].state};
        dxm_frame_t f;
        assert_int_equal(dxm_pack_heartbeat(hbs[i].node, &h, &f), hbs[i].rc);
        if (hbs[i].rc == 0) {
            assert_frame(&f, (uint16_t)(0x700 + hbs[i].node), 1, &hbs[i].state);
            dxm_heartbeat_t out;
            assert_int_equal(dxm_unpack_heartbeat(&f, &out), 0);
            assert_int_equal(out.nmt_state, hbs[i].state);
        }
    }
    dxm_frame_t bad = mk(0x701, 1, (const uint8_t[]){0x02});
    dxm_heartbeat_t out;
    assert_int_equal(dxm_unpack_heartbeat(&bad, &out), DXM_ERR_RANGE);
    assert_int_equal(out.nmt_state, 0x02);
}

static void test_frames_pack_unpack_errors(void **state)
{
    (void)state;
    dxm_frame_t f;
    dxm_joint_state_t js = {0};
    dxm_joint_motor_t jm = {0};
    dxm_pressure_t p = {0};
    assert_int_equal(dxm_pack_joint_state(0, &js, &f), DXM_ERR_ID);
    assert_int_equal(dxm_pack_joint_state(7, &js, &f), DXM_ERR_ID);
    assert_int_equal(dxm_pack_joint_motor(0, &jm, &f), DXM_ERR_ID);
    assert_int_equal(dxm_pack_joint_motor(7, &jm, &f), DXM_ERR_ID);
    js.counter = jm.counter = p.counter = 15;
    assert_int_equal(dxm_pack_joint_state(1, &js, &f), DXM_ERR_RANGE);
    assert_int_equal(dxm_pack_joint_motor(1, &jm, &f), DXM_ERR_RANGE);
    assert_int_equal(dxm_pack_pressure(&p, &f), DXM_ERR_RANGE);
    assert_int_equal(dxm_pack_joint_state(1, NULL, &f), DXM_ERR_NULL);
    assert_int_equal(dxm_pack_pressure(&p, NULL), DXM_ERR_NULL);
    assert_int_equal(dxm_pack_sync(NULL, &f), DXM_ERR_NULL);
    assert_int_equal(dxm_pack_heartbeat(1, NULL, &f), DXM_ERR_NULL);

    static const struct {
        uint16_t id;
        uint8_t dlc;
        int rc_state, rc_motor, rc_press;
    } rx[] = {
        {0x181, 8, 0, DXM_ERR_ID, DXM_ERR_ID},           {0x186, 8, 0, DXM_ERR_ID, DXM_ERR_ID},
        {0x187, 8, DXM_ERR_ID, DXM_ERR_ID, DXM_ERR_ID},  {0x180, 8, DXM_ERR_ID, DXM_ERR_ID, DXM_ERR_ID},
        {0x181, 7, DXM_ERR_DLC, DXM_ERR_ID, DXM_ERR_ID}, {0x283, 8, DXM_ERR_ID, 0, DXM_ERR_ID},
        {0x283, 0, DXM_ERR_ID, DXM_ERR_DLC, DXM_ERR_ID}, {0x190, 8, DXM_ERR_ID, DXM_ERR_ID, 0},
        {0x190, 1, DXM_ERR_ID, DXM_ERR_ID, DXM_ERR_DLC},
    };
    for (size_t i = 0; i < N(rx); i++) {
        dxm_frame_t in = {rx[i].id, rx[i].dlc, {0}};
        assert_int_equal(dxm_unpack_joint_state(&in, &js), rx[i].rc_state);
        assert_int_equal(dxm_unpack_joint_motor(&in, &jm), rx[i].rc_motor);
        assert_int_equal(dxm_unpack_pressure(&in, &p), rx[i].rc_press);
    }
    dxm_frame_t s0 = {0x080, 0, {0}}, s2 = {0x080, 2, {1}}, hb2 = {0x701, 2, {5}};
    dxm_sync_t so;
    dxm_heartbeat_t ho;
    assert_int_equal(dxm_unpack_sync(&s0, &so), DXM_ERR_DLC);
    assert_int_equal(dxm_unpack_sync(&s2, &so), DXM_ERR_DLC);
    assert_int_equal(dxm_unpack_heartbeat(&hb2, &ho), DXM_ERR_DLC);
    assert_int_equal(dxm_unpack_sync(NULL, &so), DXM_ERR_NULL);
    assert_int_equal(dxm_unpack_joint_state(&s0, NULL), DXM_ERR_NULL);
}

static void test_frames_classify(void **state)
{
    (void)state;
    static const struct {
        uint16_t id;
        dxm_kind_t kind;
        uint8_t index;
        uint8_t dlc;
    } cases[] = {
        {0x080, DXM_KIND_SYNC, 0, 1},        {0x181, DXM_KIND_JOINT_STATE, 1, 8}, {0x183, DXM_KIND_JOINT_STATE, 3, 8},
        {0x186, DXM_KIND_JOINT_STATE, 6, 8}, {0x281, DXM_KIND_JOINT_MOTOR, 1, 8}, {0x286, DXM_KIND_JOINT_MOTOR, 6, 8},
        {0x190, DXM_KIND_PRESSURE, 16, 8},   {0x701, DXM_KIND_HEARTBEAT, 1, 1},   {0x706, DXM_KIND_HEARTBEAT, 6, 1},
        {0x710, DXM_KIND_HEARTBEAT, 16, 1},  {0x000, DXM_KIND_UNKNOWN, 0, 0},     {0x180, DXM_KIND_UNKNOWN, 0, 0},
        {0x187, DXM_KIND_UNKNOWN, 0, 0},     {0x280, DXM_KIND_UNKNOWN, 0, 0},     {0x287, DXM_KIND_UNKNOWN, 0, 0},
        {0x700, DXM_KIND_UNKNOWN, 0, 0},     {0x707, DXM_KIND_UNKNOWN, 0, 0},     {0x70F, DXM_KIND_UNKNOWN, 0, 0},
        {0x711, DXM_KIND_UNKNOWN, 0, 0},     {0x191, DXM_KIND_UNKNOWN, 0, 0},     {0x081, DXM_KIND_UNKNOWN, 0, 0},
        {0x7FF, DXM_KIND_UNKNOWN, 0, 0},
    };
    for (size_t i = 0; i < N(cases); i++) {
        dxm_class_t c = dxm_classify(cases[i].id);
        assert_int_equal(c.kind, cases[i].kind);
        assert_int_equal(c.index, cases[i].index);
        assert_int_equal(dxm_kind_dlc(c.kind), cases[i].dlc);
        assert_int_equal(dxm_kind_protected(c.kind), cases[i].dlc == 8);
        /* an id is in the monitor's list exactly when it is classified, at its own slot */
        const int slot = dxm_id_slot(cases[i].id);
        assert_int_equal(slot >= 0, c.kind != DXM_KIND_UNKNOWN);
        if (slot >= 0) assert_int_equal(dxm_protocol_ids[slot], cases[i].id);
    }
    for (unsigned s = 0; s < DXM_NUM_IDS; s++) assert_int_equal(dxm_id_slot(dxm_protocol_ids[s]), (int)s);
    for (unsigned n = 0; n < DXM_NUM_NODES; n++) assert_int_equal(dxm_node_slot(dxm_node_ids[n]), (int)n);
    assert_int_equal(dxm_node_slot(0), -1);
    assert_int_equal(dxm_node_slot(7), -1);
    assert_int_equal(dxm_node_slot(17), -1);
    assert_int_equal(dxm_id_slot(0x181u | 0x80000000u), -1);
}

static void test_frames_set_counter_and_seal(void **state)
{
    (void)state;
    dxm_frame_t f;
    dxm_joint_state_t js = {262144, 12345, 3, false, true, false, false, 0};
    assert_int_equal(dxm_pack_joint_state(1, &js, &f), 0);
    static const struct {
        uint8_t counter;
        int rc;
        uint8_t byte6, crc;
    } cases[] = {{4, 0, 0x24, 0x9A},
                 {6, 0, 0x26, 0xA0},
                 {8, 0, 0x28, 0x06},
                 {15, 0, 0x2F, 0x55},
                 {16, DXM_ERR_RANGE, 0x2F, 0x55}};
    for (size_t i = 0; i < N(cases); i++) {
        assert_int_equal(dxm_frame_set_counter(&f, cases[i].counter), cases[i].rc);
        assert_int_equal(f.data[6], cases[i].byte6);
        assert_int_equal(f.data[7], cases[i].crc);
    }
    assert_int_equal(dxm_frame_counter(&f), 15);
    f.data[0] ^= 1;
    assert_int_equal(dxm_frame_seal(&f), 0);
    assert_int_equal(f.data[7], dxm_frame_crc(&f));
    f.dlc = 1;
    assert_int_equal(dxm_frame_seal(&f), DXM_ERR_DLC);
    assert_int_equal(dxm_frame_set_counter(&f, 1), DXM_ERR_DLC);
    assert_int_equal(dxm_frame_seal(NULL), DXM_ERR_NULL);
    uint8_t c = 0;
    for (int i = 0; i < 30; i++) { /* 0..14, 0..14 */
        assert_int_equal(c, i % 15);
        c = dxm_counter_next(c);
    }
}

/* The SYNC counter's arithmetic against a counter walked one period at a time: the next
 * counter, and the periods between any two counters of a walk of up to two whole turns. */
static void test_frames_sync_counter_arithmetic(void **state)
{
    (void)state;
    static const struct {
        unsigned from, to, steps;
    } rows[] = {{1, 2, 1}, {239, 240, 1}, {240, 1, 1}, {5, 5, 0}, {1, 240, 239}, {240, 239, 239}, {200, 10, 50}};
    for (size_t i = 0; i < sizeof rows / sizeof rows[0]; i++)
        assert_int_equal(dxm_sync_steps(rows[i].from, rows[i].to), rows[i].steps);
    assert_int_equal(dxm_sync_next(239), 240);
    assert_int_equal(dxm_sync_next(240), 1);
    for (unsigned from = 1; from <= DXM_SYNC_COUNTER_MAX; from++) {
        uint8_t c = (uint8_t)from;
        for (unsigned n = 0; n < 2 * DXM_SYNC_COUNTER_MAX; n++) {
            assert_int_equal(dxm_sync_steps(from, c), n % DXM_SYNC_COUNTER_MAX);
            assert_true(c >= 1 && c <= DXM_SYNC_COUNTER_MAX);
            c = dxm_sync_next(c);
        }
    }
}

static void test_frames_unit_helpers(void **state)
{
    (void)state;
    static const struct {
        double value, scale;
        int16_t raw;
    } i16[] = {
        {1.2345, 1e-4, 12345},   {-1.2345, 1e-4, -12345}, {0.00005, 1e-4, 1},     {-0.00005, 1e-4, -1},
        {0.000049, 1e-4, 0},     {3.2767, 1e-4, 32767},   {3.3, 1e-4, 32767},     {-3.2768, 1e-4, -32768},
        {-1e9, 1e-4, -32768},    {NAN, 1e-4, 0},          {INFINITY, 0.1, 32767}, {-INFINITY, 0.1, -32768},
        {45.25, 0.1, 453},       {-40.04, 0.1, -400},     {46.004, 0.01, 4600},   {-327.68, 0.01, -32768},
        {1.2344999, 1e-3, 1234}, {1.2345001, 1e-3, 1235},
    };
    for (size_t i = 0; i < N(i16); i++) assert_int_equal(dxm_to_i16(i16[i].value, i16[i].scale), i16[i].raw);
    assert_int_equal(dxm_rad_s_to_velocity(1.2345), 12345);
    assert_int_equal(dxm_a_to_current(-32.768), -32768);
    assert_int_equal(dxm_rad_s_to_motor_speed(12.3), 123);
    assert_int_equal(dxm_c_to_winding_temp(45.3), 453);
    assert_int_equal(dxm_c_to_oil_temp(-12.345), -1235); /* half away from zero (of the double) */
    assert_int_equal(dxm_rad_to_counts(M_PI / 2), 262144);
    assert_int_equal(dxm_rad_to_counts(-M_PI), -524288);
    assert_int_equal(dxm_rad_to_counts(2 * M_PI * 5000), INT32_MAX);
    assert_int_equal(dxm_rad_to_counts(-2 * M_PI * 5000), INT32_MIN);
    assert_int_equal(dxm_pa_to_kpa(100e6), 100000);
    assert_int_equal(dxm_pa_to_kpa(499.9), 0);
    assert_int_equal(dxm_pa_to_kpa(500.0), 1);
    assert_int_equal(dxm_pa_to_kpa(-5e3), 0);
    assert_int_equal(dxm_pa_to_kpa(1e13), UINT32_MAX);
    assert_int_equal(dxm_to_i32(-2.5, 1.0), -3);
    assert_int_equal(dxm_to_u32(2.5, 1.0), 3);
    /* raw -> physical is raw * scale (the DBC factor) */
    assert_true(dxm_counts_to_rad(1) == 2 * M_PI / 1048576.0);
    assert_true(fabs(dxm_counts_to_rad(INT32_MIN) + 12867.963509103793) < 1e-9);
    assert_true(dxm_velocity_to_rad_s(-32768) == -32768 * 1e-4);
    assert_true(dxm_current_to_a(1234) == 1234 * 1e-3);
    assert_true(dxm_motor_speed_to_rad_s(-7) == -7 * 0.1);
    assert_true(dxm_winding_temp_to_c(453) == 453 * 0.1);
    assert_true(dxm_oil_temp_to_c(4600) == 4600 * 0.01);
    assert_true(dxm_kpa_to_pa(UINT32_MAX) == 4294967295.0 * 1000.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_frames_crc8_check_values),
        cmocka_unit_test(test_frames_crc_covers_data_id),
        cmocka_unit_test(test_frames_crc_lookup_equals_bytewise),
        cmocka_unit_test(test_frames_header_examples),
        cmocka_unit_test(test_frames_joint_state_edges),
        cmocka_unit_test(test_frames_joint_motor_edges),
        cmocka_unit_test(test_frames_pressure_edges),
        cmocka_unit_test(test_frames_sync_heartbeat_edges),
        cmocka_unit_test(test_frames_pack_unpack_errors),
        cmocka_unit_test(test_frames_classify),
        cmocka_unit_test(test_frames_set_counter_and_seal),
        cmocka_unit_test(test_frames_sync_counter_arithmetic),
        cmocka_unit_test(test_frames_unit_helpers),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
