// Test helpers of the state layer: dexmon's frames packed with the firmware codecs, each id
// with the alive counter its node keeps (cmocka.h first: the packers assert they succeed).
#pragma once
#include <cstdint>

#include "dexmon/can/frame_source.hpp"
#include "dxm_frames.h"

namespace dexmon::test {

using can::Frame;

constexpr int64_t T0 = 1702460000000000; // us

inline Frame to_frame(const dxm_frame_t& d, int64_t t)
{
    Frame f;
    f.id = d.id;
    f.dlc = d.dlc;
    for (int i = 0; i < 8; ++i) f.data[i] = d.data[i];
    f.rx_us = t;
    return f;
}

// Per-id alive counters, as the nodes keep them.
struct Bus {
    uint8_t sync = 0;
    uint8_t js[7] = {}, jm[7] = {}, pr = 0;
    Frame sync_f(int64_t t)
    {
        sync = uint8_t(sync % 240 + 1);
        dxm_sync_t s{sync};
        dxm_frame_t d;
        assert_int_equal(dxm_pack_sync(&s, &d), 0);
        return to_frame(d, t);
    }
    Frame js_f(int j, int32_t counts, int16_t vel, int64_t t, bool enc_fault = false)
    {
        dxm_joint_state_t s{};
        s.position_counts = counts;
        s.velocity_e4rad_s = vel;
        s.counter = js[j];
        s.encoder_fault = enc_fault;
        s.motor_enabled = true;
        js[j] = dxm_counter_next(js[j]);
        dxm_frame_t d;
        assert_int_equal(dxm_pack_joint_state(uint8_t(j), &s, &d), 0);
        return to_frame(d, t);
    }
    Frame jm_f(int j, int16_t ma, int64_t t)
    {
        dxm_joint_motor_t m{};
        m.current_ma = ma;
        m.speed_e1rad_s = 100;
        m.winding_temp_e1c = 400;
        m.counter = jm[j];
        jm[j] = dxm_counter_next(jm[j]);
        dxm_frame_t d;
        assert_int_equal(dxm_pack_joint_motor(uint8_t(j), &m, &d), 0);
        return to_frame(d, t);
    }
    Frame pr_f(uint32_t kpa, int16_t temp, int64_t t, bool fault = false)
    {
        dxm_pressure_t p{};
        p.pressure_kpa = kpa;
        p.oil_temp_e2c = temp;
        p.counter = pr;
        p.sensor_fault = fault;
        pr = dxm_counter_next(pr);
        dxm_frame_t d;
        assert_int_equal(dxm_pack_pressure(&p, &d), 0);
        return to_frame(d, t);
    }
    Frame hb_f(int node, int64_t t)
    {
        dxm_heartbeat_t h{DXM_NMT_OPERATIONAL};
        dxm_frame_t d;
        assert_int_equal(dxm_pack_heartbeat(uint8_t(node), &h, &d), 0);
        return to_frame(d, t);
    }
};

} // namespace dexmon::test
