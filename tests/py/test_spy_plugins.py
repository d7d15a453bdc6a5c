"""The dexmon lcm-spy plugins in lcm-spy itself (make spy's command line, under Xvfb, on a
private udpm port), fed known messages published here 20 times a second, each stamped with
the time it is sent as a live dexmond stamps them (views whose messages stop, STALE, are
test_spy_stale.py's), each plugin opened from its channel's context menu (xdotool): the
gauge's band indicator shows the band colour of the published I_mean against the published
thresholds (not the YAML's defaults), an invalid dexterity_t shows INVALID's colour, the
alarm list shows the expected rows in ISA-18.2 order by their priority and state markers, the
bus view its bus state and per-id health squares. Screenshots: build/spy_plugins/*.png."""
import os
import sys
import threading
import time

import lcm
import pytest

pytestmark = pytest.mark.no_san  # lcm-spy (Java) and its plugins: no program of $OUT

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from spy_harness import BUILD, ROOT, Spy, squares, until  # noqa: E402

sys.path.insert(0, os.path.join(ROOT, "build", "lcm", "python"))
from dexmon import alarm_t, dexterity_t, monitor_status_t  # noqa: E402

# spy/src/dexmon/spy/Palette.java
OK, WARNING, CRITICAL, ADVISORY, INVALID, UNKNOWN = 0x00B050, 0xFFA000, 0xE00000, 0x00A0E0, 0x8000A0, 0x808080
SHELVED, SUPPRESSED, UNACKED, ACKED = 0x40C0C0, 0xB0B0B0, 0xFF00FF, 0x004080
SHOTS = os.path.join(ROOT, BUILD, "spy_plugins")
T0_US = int(time.time() * 1e6)  # the alarms changed this long before the test's start


def dexterity(i_mean, valid, warning=0.42, critical=0.20):
    d = dexterity_t()
    d.utime, d.valid, d.invalid_reasons = T0_US, valid, 0 if valid else dexterity_t.INVALID_NODE_LOST
    d.sync_counter, d.pressure_mpa, d.depth_m, d.oil_temperature_c, d.oil = 7, 45.0, 4500.0, 2.0, "hydraulic_22"
    d.viscosity_cst, d.viscosity_pa_s, d.viscosity_table_pa_s, d.viscosity_ratio = 480.0, 0.42, 0.42, 1.0
    d.num_joints = 6
    d.tau_v_nm, d.tau_vref_nm, d.qd_lim_rad_s = [1.0] * 6, [2.0] * 6, [1.5] * 6
    d.tau_mod_nm = [200.0, 350.0, 280.0, 60.0, 8.0, 30.0]
    d.tau_mod_dry_nm = [360.0, 603.0, 455.0, 112.0, 111.0, 60.0]
    d.axis_accel_m_s2 = [0.8, 2.0, 4.5]
    d.axis_dir = [[1.0, 0.0, 0.0], [0.0, 0.7071, 0.7071], [0.0, -0.7071, 0.7071]]
    d.centre_m_s2, d.v_max_m_s, d.dis_m = [0.0, 0.0, -1.0], [0.3, 0.5, 0.9], [0.2, 0.35, 0.6]
    d.i_mean_m, d.i_mean_table_m = i_mean, i_mean
    d.manipulability_m3, d.condition_number, d.eval_time_us = 0.01, 5.0, 20.0
    d.dexterity_low_warning_m, d.dexterity_low_critical_m, d.dexterity_low_deadband_m = warning, critical, 0.02
    d.torque_bound_fraction = 0.10
    return d


def alarm(code, inst, name, sev, state, seq, age_s):
    a = alarm_t()
    a.utime, a.seq, a.code, a.name, a.instance = T0_US - int(age_s * 1e6), seq, code, name, inst
    a.severity, a.state, a.active, a.value, a.threshold, a.unit = sev, state, True, 0.1, 0.2, "m"
    a.text, a.operator_id = f"{name}: test", "alice" if state == alarm_t.STATE_ACKED else ""
    return a


# Published alarms, and the rows the list must show: (priority marker, state marker), top down.
ALARMS = [alarm(1, 1, "DEXTERITY_LOW", 2, alarm_t.STATE_ACKED, 1, 50),
          alarm(8, -1, "DEPTH_RATING", 3, alarm_t.STATE_UNACKED, 2, 5),
          alarm(2, 5, "TORQUE_BOUND_EXHAUSTED", 2, alarm_t.STATE_SHELVED, 3, 20),
          alarm(9, -1, "NEAR_SINGULAR", 1, alarm_t.STATE_UNACKED, 4, 1),
          alarm(3, 2, "SENSOR_STALE", 2, alarm_t.STATE_NORMAL, 5, 2),  # normal: no row
          alarm(2, 4, "TORQUE_BOUND_EXHAUSTED", 2, alarm_t.STATE_UNACKED, 6, 30)]
ROWS = [(CRITICAL, UNACKED), (WARNING, UNACKED), (WARNING, ACKED), (SUPPRESSED, SHELVED), (ADVISORY, UNACKED)]


def status():
    s = monitor_status_t()
    s.utime, s.source, s.uptime_s = T0_US, "test", 10.0
    ids = [0x080, 0x181, 0x182, 0x701]
    s.num_ids, s.can_id = len(ids), ids
    s.frames_ok, s.frames_ok_some_lost = [100, 100, 100, 0], [0, 3, 0, 0]
    s.frames_lost, s.frames_repeated, s.frames_wrong_crc, s.frames_invalid = [0, 4, 0, 0], [0] * 4, [0, 0, 2, 0], [0] * 4
    s.bus_state = monitor_status_t.BUS_ERROR_ACTIVE
    s.num_nodes, s.node_id, s.node_nmt_state = 2, [1, 16], [5, 127]
    s.node_lost, s.node_awaited = [False, True], [False, False]
    s.node_heartbeat_age_s = [0.25, 3.5]
    s.journal_error = ""
    return s


class Publisher(threading.Thread):
    def __init__(self, url, msgs):
        super().__init__(daemon=True)
        self.lc, self.msgs, self.stop = lcm.LCM(url), msgs, threading.Event()

    def run(self):
        while not self.stop.wait(0.05):
            for ch, m in self.msgs():
                if not isinstance(m, alarm_t):  # an alarm's utime is its change's, repeated
                    m.utime = int(time.time() * 1e6)
                self.lc.publish(ch, m.encode())


@pytest.fixture
def spy(tmp_path):
    url = f"udpm://239.255.76.67:{7500 + os.getpid() % 90}?ttl=0"
    s = Spy(url, str(tmp_path))
    s.url = url
    os.makedirs(SHOTS, exist_ok=True)
    yield s
    s.close()


def start(url, dex):
    msgs = lambda: [("DEXMON_ALARM", a) for a in ALARMS] + [("DEXMON_DEXTERITY", dex), ("DEXMON_STATUS", status())]  # noqa
    p = Publisher(url, msgs)
    p.start()
    return p


@pytest.mark.parametrize("i_mean,valid,band", [(0.3841, True, WARNING), (0.48, False, INVALID)])
def test_spy_plugins_gauge_band(spy, i_mean, valid, band):
    """I_mean 0.3841 m is OK against the YAML's 0.30 m but WARNING against the published 0.42 m."""
    pub = start(spy.url, dexterity(i_mean, valid))
    try:
        win = spy.open_plugin(1, "DEXMON_DEXTERITY")
        png = os.path.join(SHOTS, f"dexterity_{'valid' if valid else 'invalid'}.png")
        until("the band indicator", lambda: squares(spy.shot(win, png), band, 60), 30)
        img = spy.shot(win, png)
        for other in {OK, WARNING, CRITICAL, INVALID, UNKNOWN} - {band}:
            assert not squares(img, other, 60), hex(other)
    finally:
        pub.stop.set()


def test_spy_plugins_alarm_rows(spy):
    pub = start(spy.url, dexterity(0.3, True))
    try:
        win = spy.open_plugin(0, "DEXMON_ALARM", size=(1020, 420))
        png = os.path.join(SHOTS, "alarms.png")

        def rows():
            img = spy.shot(win, png)
            marks = sorted((y, x, c) for c in (CRITICAL, WARNING, ADVISORY, SUPPRESSED, UNACKED, ACKED, SHELVED)
                           for x, y in squares(img, c, 18))
            by_y = {}
            for y, x, c in marks:
                by_y.setdefault(y, []).append((x, c))
            got = [tuple(c for _, c in sorted(v)) for _, v in sorted(by_y.items())]
            return got if len(got) == len(ROWS) else None
        assert until("five alarm rows", rows, 30) == ROWS
    finally:
        pub.stop.set()


def test_spy_plugins_bus_health(spy):
    pub = start(spy.url, dexterity(0.3, True))
    try:
        win = spy.open_plugin(2, "DEXMON_STATUS", size=(1020, 500))
        png = os.path.join(SHOTS, "status.png")
        # Per id: 0x080 ok, 0x181 lost (amber), 0x182 wrong CRC (red), 0x701 none (grey); nodes:
        # node 1 operational (green), node 16 lost (red). Waits for the whole picture (a view
        # just opened may be drawn in a frame not yet its size).
        def picture():
            img = spy.shot(win, png)
            ids = sorted(y for c in (OK, WARNING, CRITICAL, UNKNOWN) for x, y in squares(img, c, 14) if x < 40)
            nodes = sorted((y, c) for c in (OK, CRITICAL) for x, y in squares(img, c, 16) if x > 600)
            return (img, ids, nodes) if squares(img, OK, 40) and len(ids) == 4 and len(nodes) == 2 else None
        img, ids, nodes = until("the bus state square, 4 ids and 2 nodes", picture, 30)
        colours = [next(c for c in (OK, WARNING, CRITICAL, UNKNOWN) for x, yy in squares(img, c, 14)
                        if x < 40 and yy == y) for y in ids]
        assert colours == [OK, WARNING, CRITICAL, UNKNOWN]
        assert [c for _, c in nodes] == [OK, CRITICAL]
    finally:
        pub.stop.set()
