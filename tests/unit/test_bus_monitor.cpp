/* Unit test of the bus monitor with dexmon's adapter, on frames packed with the firmware
 * codecs: exact E2E verdict counts per id on a stream with injected CRC errors, losses,
 * repeats, wrong lengths, an unknown id and an error frame. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cstdint>
extern "C" {
#include <cmocka.h>
}

#include "dexmon/adapter/dexmon_adapter.hpp"
#include "dexmon/state/bus_monitor.hpp"
#include "dexmon_frames.hpp"

using namespace dexmon::state;
using dexmon::can::Frame;
using dexmon::test::Bus;
using dexmon::test::T0;

namespace {

// E2E verdict counts per id, exact, on a synthetic stream with injected faults.
void test_bus_monitor_e2e_counts(void** state)
{
    (void)state;
    dexmon::adapter::DexmonAdapter bus;
    BusMonitor mon(bus);
    Bus b;
    int64_t t = T0;
    auto feed = [&](Frame f) { (void)mon.on_frame(f); };
    // 0x181: 100 frames; frame 10 CRC corrupted, 20 and 21 dropped, 30 sent twice, 40 counter 15
    for (int k = 0; k < 100; ++k) {
        Frame f = b.js_f(1, k, 0, t += 100);
        if (k == 20 || k == 21) continue;
        if (k == 10) f.data[7] ^= 0x01;
        if (k == 40) {
            dxm_frame_t d{uint16_t(f.id), f.dlc, {}};
            for (int i = 0; i < 8; ++i) d.data[i] = f.data[i];
            dxm_frame_set_counter(&d, 15);
            for (int i = 0; i < 8; ++i) f.data[i] = d.data[i];
        }
        feed(f);
        if (k == 30) feed(f);
    }
    // 0x190: 50 frames, one with DLC 7
    for (int k = 0; k < 50; ++k) {
        Frame f = b.pr_f(1000, 0, t += 100);
        if (k == 7) f.dlc = 7;
        feed(f);
    }
    // SYNC: 1..240, then 1,2: counter 5 lost, counter 9 repeated, one SYNC with DLC 2
    for (int k = 0; k < 242; ++k) {
        Frame f = b.sync_f(t += 100);
        if (f.data[0] == 5) continue;
        feed(f);
        if (f.data[0] == 9) feed(f);
        if (f.data[0] == 100) {
            Frame g = f;
            g.dlc = 2;
            feed(g);
        }
    }
    // HEARTBEAT 0x705: 3 good, 1 unknown NMT state
    for (int k = 0; k < 3; ++k) feed(b.hb_f(5, t += 100));
    Frame bad = b.hb_f(5, t += 100);
    bad.data[0] = 0x42;
    feed(bad);
    // an unknown id and an error frame
    Frame u;
    u.id = 0x555;
    u.dlc = 0;
    u.rx_us = t;
    feed(u);
    Frame e;
    e.is_error = true;
    e.id = 0x40; // CAN_ERR_BUSOFF
    e.rx_us = t;
    feed(e);

    const auto& c = mon.counts();
    const IdCounts& j1 = c[size_t(dxm_id_slot(0x181))];
    // 98 sent (100 - 2 dropped) + 1 repeat = 99 frames judged:
    // WRONG_CRC 1 (k=10), INVALID 1 (k=40), REPEATED 1 (k=30 again),
    // OK_SOME_LOST: k=11 (10 never accepted: lost 1), k=22 (20, 21: lost 2), k=41 (40: lost 1)
    assert_int_equal(j1.wrong_crc, 1);
    assert_int_equal(j1.invalid, 1);
    assert_int_equal(j1.repeated, 1);
    assert_int_equal(j1.ok_some_lost, 3);
    assert_int_equal(j1.lost, 4);
    assert_int_equal(j1.ok, 99 - 1 - 1 - 1 - 3);
    const IdCounts& p = c[size_t(dxm_id_slot(0x190))];
    assert_int_equal(p.invalid, 1);
    assert_int_equal(p.ok_some_lost, 1); // the frame after the DLC-7 one (its counter skipped)
    assert_int_equal(p.lost, 1);
    assert_int_equal(p.ok, 48);
    const IdCounts& s = c[0];
    // 242 SYNC sent, one skipped, counter 9 twice, counter 100 with DLC 2 once more
    assert_int_equal(s.ok, 242 - 1 - 1); // all but the skipped one and the one after it
    assert_int_equal(s.ok_some_lost, 1);
    assert_int_equal(s.lost, 1);
    assert_int_equal(s.repeated, 1);
    assert_int_equal(s.invalid, 1);
    const IdCounts& hb = c[size_t(dxm_id_slot(0x705))];
    assert_int_equal(hb.ok, 3);
    assert_int_equal(hb.invalid, 1);
    assert_int_equal(mon.frames_unknown_id(), 1);
    assert_int_equal(mon.error_frames(), 1);
    assert_int_equal(int(mon.bus_state()), int(BusState::BUS_OFF));
    assert_int_equal(mon.frames_total(), 99 + 50 + (241 + 1 + 1) + 4 + 1 + 1);
    // E2E_ERRORS counts every drop and every inferred loss
    assert_int_equal(mon.e2e_errors(), (1 + 1 + 1 + 4) + (1 + 1) + (1 + 1 + 1) + 1); // + the bad HEARTBEAT
    // other ids untouched
    assert_int_equal(c[size_t(dxm_id_slot(0x186))].ok, 0);
}

} // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bus_monitor_e2e_counts),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
