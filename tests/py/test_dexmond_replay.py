"""dexmond on the recordings without a bus: `--replay --fast --exit-at-end` into an LCM
file provider (file://...?mode=w, every message kept), decoded with the generated Python
types and checked against independent sources: faults.expected (what the simulator
injected), `dexmon eval` (the model CLI) and a paced replay of the same log."""
import json
import os
import re
import subprocess
import sys

import lcm
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OUT = os.environ.get("OUT", "build/default")
DEXMOND = os.path.join(ROOT, OUT, "bin", "dexmond")
DEXMON = os.path.join(ROOT, OUT, "bin", "dexmon")
DATA = os.path.join(ROOT, "tests", "data")
sys.path.insert(0, os.path.join(ROOT, "build", "lcm", "python"))
from dexmon import actuator_health_t, alarm_t, dexterity_t, joint_state_t, monitor_status_t  # noqa: E402

TYPES = {"DEXMON_DEXTERITY": dexterity_t, "DEXMON_STATUS": monitor_status_t,
         "DEXMON_ALARM": alarm_t, "DEXMON_JOINT_STATE": joint_state_t, "DEXMON_ACTUATOR": actuator_health_t}
EPOCH_US = 1765000000000000  # tests/data/README.md: sim time 0


def run_replay(tmp_path, log, *extra, name="out"):
    path = tmp_path / f"{name}.lcm"
    cmd = [DEXMOND, "--replay", log, "--exit-at-end", "--lcm-url", f"file://{path}?mode=w", *extra]
    p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    msgs = []
    for ev in lcm.EventLog(str(path), "r"):
        m = TYPES[ev.channel].decode(ev.data)
        for k in m.__slots__:  # lcm-gen's Python decodes boolean arrays as one-shot map objects
            if isinstance(getattr(m, k), map):
                setattr(m, k, list(getattr(m, k)))
        msgs.append((ev.channel, m))
    return msgs, p.stderr


def flat(m, skip=("eval_time_us", "eval_time_p50_us")):
    def norm(v):
        return tuple(norm(x) for x in v) if isinstance(v, (list, tuple, map)) else v
    return tuple((k, norm(getattr(m, k))) for k in m.__slots__ if k not in skip)


@pytest.fixture(scope="module")
def faults(tmp_path_factory):
    return run_replay(tmp_path_factory.mktemp("faults"), os.path.join(DATA, "faults.log.gz"), "--fast")


def parse_expected():
    ids, events = {}, []
    for line in open(os.path.join(DATA, "faults.expected")):
        f = line.split()
        if not f or f[0].startswith("#"):
            continue
        kv = dict(x.split("=", 1) for x in f[1:] if "=" in x)
        if f[0] == "frames_id":
            ids[int(kv["id"], 16)] = int(kv["n"])
        elif f[0] in ("crc", "drop", "repeat", "silent", "sync_missing", "encoder_fault", "pressure_fault"):
            events.append((f[0], kv))
        elif f[0] == "frames":
            ids["total"] = int(f[1])
    return ids, events


def test_dexmond_replay_faults_counts(faults):
    """Final STATUS per-id verdict counts equal what faults.expected says was injected. Lost
    frames are inferred from counters, so a run of n missing frames reads as n mod 15
    (alive counter 0..14) or n mod 240 (SYNC counter 1..240): computed here per event."""
    msgs, _ = faults
    ids, events = parse_expected()
    st = [m for c, m in msgs if c == "DEXMON_STATUS"][-1]
    row = {st.can_id[i]: i for i in range(st.num_ids)}
    want = {k: dict(crc=0, rep=0, lost=0, some=0) for k in row}

    def lost(cid, n):
        mod = 240 if cid == 0x080 else 15
        if cid >= 0x700 or n % mod == 0:  # HEARTBEAT has no counter
            return
        want[cid]["lost"] += n % mod
        want[cid]["some"] += 1

    for kind, kv in events:
        if kind == "crc":
            cid, n = int(kv["id"], 16), int(kv["applied"])
            want[cid]["crc"] += n
            lost(cid, n)  # a dropped frame never moves the E2E state
        elif kind == "drop":
            lost(int(kv["id"], 16), int(kv["applied"]))
        elif kind == "repeat":
            want[int(kv["id"], 16)]["rep"] += int(kv["applied"])
        elif kind == "silent":
            node = int(kv["node"])
            if node == 16:
                lost(0x190, int(kv["data"]))
            else:
                lost(0x180 + node, int(kv["data"]))
                lost(0x280 + node, int(kv["motor"]))
        elif kind == "sync_missing":
            lost(0x080, int(kv["applied"]))
    assert st.frames_total == ids["total"] == 221167
    assert st.frames_unknown_id == 0 and st.malformed_lines == 0
    for cid, i in row.items():
        total = (st.frames_ok[i] + st.frames_ok_some_lost[i] + st.frames_repeated[i]
                 + st.frames_wrong_crc[i] + st.frames_invalid[i])
        assert total == ids[cid], hex(cid)
        got = dict(crc=st.frames_wrong_crc[i], rep=st.frames_repeated[i], lost=st.frames_lost[i],
                   some=st.frames_ok_some_lost[i])
        assert got == want[cid], hex(cid)
        assert st.frames_invalid[i] == 0
    # spot values that follow from the scenario alone
    assert st.frames_wrong_crc[row[0x181]] == 5 and st.frames_repeated[row[0x183]] == 3
    assert st.frames_lost[row[0x080]] == 50 + 1000 % 240
    assert list(st.node_nmt_state) == [5] * 7 and not any(st.node_lost)


def t_s(m):
    return (m.utime - EPOCH_US) / 1e6


def test_dexmond_replay_heartbeat_ages(faults):
    """STATUS's node_heartbeat_age_s is, at every STATUS, the time since that node's last
    HEARTBEAT in the log (0x700 + node id; the scenario corrupts none, it drops one of node 5's
    and silences node 2 for a while), to the microsecond; -1 before the node's first."""
    import gzip
    msgs, _ = faults
    beats = {}
    with gzip.open(os.path.join(DATA, "faults.log.gz"), "rt") as f:
        for line in f:
            t, _, frame = line.split()
            cid = int(frame.split("#")[0], 16)
            if 0x701 <= cid <= 0x77F:
                sec, us = t[1:-1].split(".")
                beats.setdefault(cid - 0x700, []).append(int(sec) * 1000000 + int(us))
    statuses = [m for c, m in msgs if c == "DEXMON_STATUS"]
    worst, silent2 = 0.0, 0.0
    for st in statuses:
        for n, node in enumerate(st.node_id):
            before = [b for b in beats[node] if b <= st.utime]
            want = (st.utime - before[-1]) * 1e-6 if before else -1.0
            worst = max(worst, abs(st.node_heartbeat_age_s[n] - want))
            if node == 2:
                silent2 = max(silent2, st.node_heartbeat_age_s[n])
    print(f"{len(statuses)} STATUS: worst age error {worst:.2e} s; node 2's oldest heartbeat {silent2:.2f} s")
    assert len(statuses) >= 60 and worst < 1.5e-6 and silent2 > 3.0


def test_dexmond_replay_faults_invalid_while_stale(faults):
    """While an input is stale or faulted every DEXTERITY is invalid with the reason bit;
    outside the fault windows (after the recovery margin) every one is valid."""
    msgs, _ = faults
    dex = [m for c, m in msgs if c == "DEXMON_DEXTERITY"]
    ids, events = parse_expected()
    JOINT_STALE, ENC, P_STALE, P_FAULT, PARTIAL, NODE_LOST = 1, 2, 4, 8, 16, 64
    windows = []  # (from, to, bits that must be set)
    for kind, kv in events:
        a, b = float(kv.get("first_s", 0)), float(kv.get("last_s", 0))
        if kind == "encoder_fault":
            windows.append((a + 0.001, b, ENC))
        elif kind == "pressure_fault":
            windows.append((a + 0.020, b, P_FAULT))  # the faulted frame arrives within 20 ms
        elif kind == "silent" and kv["node"] == "2":
            windows.append((a + 0.007, b, JOINT_STALE | PARTIAL))
            windows.append((a + 3.0, b, NODE_LOST))  # last HEARTBEAT before a: lost 3 s later at most
        elif kind == "silent" and kv["node"] == "16":
            windows.append((a + 0.100, b, P_STALE))
    for a, b, bits in windows:
        sel = [m for m in dex if a <= t_s(m) <= b]
        assert sel, (a, b)
        for m in sel:
            assert not m.valid and (m.invalid_reasons & bits) == bits, (t_s(m), m.invalid_reasons, bits)
    # before the first fault (after the start-up NO_DATA sets) all valid
    quiet = [m for m in dex if 0.1 < t_s(m) < 4.99]
    assert quiet and all(m.valid and m.invalid_reasons == 0 for m in quiet)
    # the 2 s without SYNC: no sample set forms, yet DEXTERITY goes on every 100 ms, invalid
    gap = [m for m in dex if 36.1 < t_s(m) < 37.9]
    assert 15 <= len(gap) <= 19 and all(not m.valid and m.invalid_reasons & JOINT_STALE for m in gap)
    alarms = {(m.name, m.instance, m.state) for c, m in msgs if c == "DEXMON_ALARM"}
    assert ("NODE_LOST", 2, 1) in alarms and ("SENSOR_STALE", 2, 1) in alarms
    assert ("SENSOR_STALE", 16, 1) in alarms and ("NODE_LOST", 4, 1) not in alarms


def test_dexmond_replay_fast_equals_paced(faults, tmp_path):
    """Time is the frames' timestamps: --speed 30 gives the same messages as --fast (all but
    the measured evaluation times)."""
    fast, _ = faults
    paced, _ = run_replay(tmp_path, os.path.join(DATA, "faults.log.gz"), "--speed", "30", name="paced")
    assert len(fast) == len(paced)
    assert sum(1 for c, _ in fast if c != "DEXMON_ACTUATOR") == 58305  # the sets, STATUS, ALARM (repeats included)
    for (c1, m1), (c2, m2) in zip(fast, paced):
        assert c1 == c2 and flat(m1) == flat(m2)


def test_dexmond_replay_plateaus_match_dexmon_eval(tmp_path):
    """At each pressure plateau's rest phase the published I_mean equals `dexmon eval` on
    the same published state (q, qd, qdd, pressure) to 1e-6 relative."""
    msgs, _ = run_replay(tmp_path, os.path.join(DATA, "tank_hydraulic_22.log.gz"), "--fast")
    js = {m.utime: m for c, m in msgs if c == "DEXMON_JOINT_STATE"}
    dex = [m for c, m in msgs if c == "DEXMON_DEXTERITY"]
    assert all(m.valid for m in dex[1:])
    # rest phases at q_typ (tests/data/README.md), their median against doc/MODEL.md §7 (the arm
    # holds still, but the estimated qdd is noisy, which moves I_mean a little at 70 MPa)
    for a, b, model_md in [(5.0, 10.0, 0.482), (37.0, 42.0, 0.384), (67.0, 72.0, 0.276), (99.0, 104.0, 0.122)]:
        rest = sorted(m.i_mean_m for m in dex if a <= t_s(m) <= b)
        assert abs(rest[len(rest) // 2] - model_md) < 0.003, (a, rest[len(rest) // 2])
    for t in (8.0, 40.0, 70.0, 102.0, 47.0):
        d = min(dex, key=lambda m: abs(t_s(m) - t))
        j = js[d.utime]
        fmt = lambda v: ",".join(repr(float(x)) for x in v)  # noqa: E731
        q_deg = [x * 180.0 / 3.141592653589793 for x in j.q_rad]
        p = subprocess.run([DEXMON, "eval", "--q", fmt(q_deg), "--qd", fmt(j.qd_rad_s), "--qdd", fmt(j.qdd_rad_s2),
                            "--pressure-mpa", repr(d.pressure_mpa), "--json"],
                           cwd=ROOT, capture_output=True, text=True, timeout=60)
        assert p.returncode == 0, p.stderr
        ref = json.loads(p.stdout)
        i_ref = ref["i_mean_m"] if "i_mean_m" in ref else ref["result"]["i_mean_m"]
        assert abs(d.i_mean_m - i_ref) <= 1e-6 * abs(i_ref), (t, d.i_mean_m, i_ref)


def test_dexmond_replay_bad_log(tmp_path):
    """Truncated, garbage, too long, bad-hex lines: counted, dropped, no crash; the FD, remote and
    29-bit frames among them are frames, counted as unknown ids."""
    msgs, err = run_replay(tmp_path, os.path.join(DATA, "bad_logs", "mixed.log.gz"), "--fast")
    st = [m for c, m in msgs if c == "DEXMON_STATUS"][-1]
    assert st.malformed_lines == 10 and st.frames_total == 8 and st.bus_errors == 1 and st.frames_unknown_id == 4
    # the logged bus-off error frame raised CAN_BUS_OFF at its own time; the data frame 3 ms
    # later shows the controller receiving again (ERROR_ACTIVE), the alarm waits its off-delay
    assert st.bus_state == 0
    bus_off = [m for c, m in msgs if c == "DEXMON_ALARM" and m.name == "CAN_BUS_OFF"]
    assert bus_off and bus_off[0].state == 1 and bus_off[0].utime == 1702460000013000
    assert len(re.findall(r"malformed line dropped", err)) == 10


def test_dexmond_bad_arguments_and_config(tmp_path):
    cfg = tmp_path / "deepsea_arm.yaml"
    text = open(os.path.join(ROOT, "host", "config", "deepsea_arm.yaml")).read()
    text = text.replace("efficiency:           [0.75", "efficiency:           [1.30")
    text = text.replace("urdf: deepsea_arm.urdf", "urdf: " + os.path.join(ROOT, "host", "config", "deepsea_arm.urdf"))
    cfg.write_text(text)
    cases = [
        ([], "give exactly one of --iface and --replay"),
        (["--replay", "x.log", "--iface", "vcan0"], "give exactly one"),
        (["--replay", "x.log", "--speed", "-1"], "--speed"),
        (["--replay", "x.log", "--speed", "2", "--fast"], "exclude each other"),
        (["--iface", "vcan0", "--fast"], "are for --replay"),
        (["--bogus"], "unknown argument '--bogus'"),
        (["--replay", os.path.join(DATA, "no_such.log")], "no_such.log: cannot open"),
        (["--replay", os.path.join(DATA, "faults.log.gz"), "--config", str(cfg)], "actuators.efficiency[0]"),
    ]
    for args, msg in cases:
        p = subprocess.run([DEXMOND, *args], cwd=ROOT, capture_output=True, text=True, timeout=30)
        assert p.returncode == 2, (args, p.stderr)
        assert msg in p.stderr, (args, p.stderr)
    assert str(cfg) in subprocess.run([DEXMOND, "--replay", "x", "--config", str(cfg)], cwd=ROOT,
                                      capture_output=True, text=True).stderr
    h = subprocess.run([DEXMOND, "--help"], capture_output=True, text=True)
    assert h.returncode == 0 and "--replay FILE" in h.stdout and "SIGHUP" in h.stdout
