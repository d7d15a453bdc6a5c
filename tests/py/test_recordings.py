"""The bundled recordings (tests/data/*.log.gz, made by dexmon-sim from the scenario beside
each one) checked from outside the simulator: every line is a strict candump -l line that
decodes with cantools against firmware/protocol/dexmon.dbc; every protected frame's CRC,
recomputed here, passes except the injected ones, whose count per id equals faults.expected;
alive and SYNC counters advance, and every jump is explained by an injected event; recorded
joint speeds stay under the viscosity-limited boundary q̇_lim (doc/MODEL.md §4-5, computed here a
third time) for the recorded pressure and the plant's true viscosity factor; the pressure
plateaus are where the scenario says; the oil_* recordings take every joint both ways at
each of the scenario's speed fractions on every plateau (before and after a factor step);
and regenerating a recording gives the committed bytes (and the committed .expected files)."""
import functools
import gzip
import hashlib
import math
import os
import re
import subprocess

import cantools
import numpy as np
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OUT = os.environ.get("OUT", "build/default")
DATA = os.path.join(ROOT, "tests", "data")
DBC = os.path.join(ROOT, "firmware", "protocol", "dexmon.dbc")
SIM = os.path.join(ROOT, OUT, "bin", "dexmon-sim")
TANKS = ["tank_hydraulic_22", "tank_hydraulic_10", "tank_synthetic"]
OIL_RUNS = ["oil_nominal", "oil_cold", "oil_contamination", "oil_seal_j2"]
ALL = TANKS + ["faults"] + OIL_RUNS
EPOCH_S = 1765000000
LINE = re.compile(r"^\((\d{10})\.(\d{6})\) can0 ([0-9A-F]{3})#((?:[0-9A-F]{2}){0,8})$")
Q_TYP_RAD = np.radians([0, 30, -30, 0, 45, 0])

# Allowed excess of the recorded velocity (the node's 50 Hz low-pass of differentiated
# 20-bit encoder readings with 0.3 count noise, 1e-4 rad/s resolution) over q̇_lim.
SPEED_NOISE_RAD_S = 0.005
PLATEAU_TOL_KPA = 50        # recorded (2 Hz filtered, 5 kPa noise) vs scenario plateau
PLATEAU_SETTLE_S = 0.5      # pressure filter settling (tau = 80 ms) after a ramp ends
REST_TOL_RAD = 1e-4         # position at rest vs q_typ (0.3 count noise = 2e-6 rad)


# ---- independent references ---------------------------------------------------------

def crc8_sae_j1850(data, crc=0xFF):
    """CRC-8/SAE-J1850 from the catalogue parameters (poly 0x1D, init 0xFF, xorout 0xFF)."""
    for byte in data:
        crc ^= byte
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc ^ 0xFF


# doc/MODEL.md §4 Table 3 (cSt at 0/45/70/110 MPa, density) and §5 actuators (I, τ_max, q̇_rated).
OILS = {"hydraulic_22": (870, [157, 496, 857, 2250]), "hydraulic_10": (860, [50, 94, 135, 270]),
        "synthetic": (820, [4, 7, 11, 20]), "none": (0, None)}
TABLE_P_MPA = [0, 45, 70, 110]
ACTUATORS = [(160, 3.0, 0.37), (160, 6.0, 0.37), (160, 4.0, 0.37),
             (100, 1.5, 0.55), (100, 1.5, 0.55), (100, 0.8, 0.70)]
C_V = 0.12


def qd_lim(oil, p_mpa, factor=1.0):
    """q̇_lim for each joint (6-vector) at each pressure of the array p_mpa, for factor × the
    table's viscosity (scalar or one per pressure)."""
    p = np.maximum(np.asarray(p_mpa, dtype=float), 0.0)
    rho, nu = OILS[oil]
    if nu is None:
        mu = np.zeros_like(p)
    else:
        k = np.clip(np.searchsorted(TABLE_P_MPA, p, side="left") - 1, 0, 2)
        p0, p1 = np.take(TABLE_P_MPA, k), np.take(TABLE_P_MPA, k + 1)
        l0, l1 = np.log(np.take(nu, k)), np.log(np.take(nu, k + 1))
        mu = np.asarray(factor) * rho * np.exp(l0 + (p - p0) / (p1 - p0) * (l1 - l0)) * 1e-6
    out = []
    for ratio, tau, rated in ACTUATORS:
        omega0 = 1.15 * ratio * rated
        out.append(np.minimum(rated, tau / (tau / omega0 + C_V * mu) / ratio))
    return np.stack(out, axis=-1)


@pytest.mark.no_san
def test_recordings_references():
    """The references above against their own check values."""
    assert crc8_sae_j1850(b"123456789") == 0x4B
    # doc/MODEL.md §5 by hand: 22# at 0 MPa, joint 1 -> 0.310140 rad/s; 110 MPa -> 0.0672125
    lim = qd_lim("hydraulic_22", [0.0, 110.0, 57.5])
    assert abs(lim[0, 0] - 0.310140) < 2e-6 and abs(lim[1, 0] - 0.0672125) < 2e-6
    assert abs(lim[2, 1] - 0.240080) < 2e-6
    assert np.allclose(qd_lim("none", [50.0])[0], [r for _, _, r in ACTUATORS])


# ---- reading ------------------------------------------------------------------------

def scenario(name):
    """The scenario file's oil, pressure breakpoints [(t_s, p_mpa)] and events [(t_s, words)]."""
    oil, points, events = "hydraulic_22", [], []
    with open(os.path.join(DATA, name + ".scenario")) as f:
        for line in f:
            w = line.split("#")[0].split()
            if not w:
                continue
            if w[0] == "oil":
                oil = w[1]
            elif w[0] == "pressure":
                points.append((float(w[1]), float(w[2])))
            elif w[0] == "at":
                events.append((float(w[1]), w[2:]))
    return oil, points, events


def factor_at(name, t):
    """The plant's true viscosity factor (scenario key and timed steps) at each time of t."""
    base, steps = 1.0, []
    with open(os.path.join(DATA, name + ".scenario")) as f:
        for line in f:
            w = line.split("#")[0].split()
            if w[:1] == ["viscosity_factor"]:
                base = float(w[1])
            elif w[:1] == ["at"] and w[2] == "viscosity_factor":
                steps.append((float(w[1]), float(w[3])))
    out = np.full(np.shape(t), base)
    for t_step, f in sorted(steps):
        out[np.asarray(t) >= t_step] = f
    return out


@functools.lru_cache(maxsize=None)
def db():
    return cantools.database.load_file(DBC)


class Recording:
    """Every frame of a log, decoded with cantools into column arrays."""

    def __init__(self, name):
        path = os.path.join(DATA, name + ".log.gz")
        self.name = name
        self.bad_lines = []
        t, ids, datas, crc_ok, decoded = [], [], [], [], []
        protected = set(range(0x181, 0x187)) | set(range(0x281, 0x287)) | {0x190}
        database = db()
        with gzip.open(path, "rt", newline="\n") as f:
            for n, line in enumerate(f, 1):
                m = LINE.match(line.rstrip("\n"))
                if not m:
                    self.bad_lines.append((n, line))
                    continue
                can_id, data = int(m.group(3), 16), bytes.fromhex(m.group(4))
                try:  # strict: wrong length or an unknown id raises
                    sig = database.decode_message(can_id, data, decode_choices=False, scaling=True)
                except Exception as e:  # noqa: BLE001 - report the line
                    self.bad_lines.append((n, f"{line.strip()}: {e}"))
                    continue
                t.append(int(m.group(1)) - EPOCH_S + int(m.group(2)) * 1e-6)
                ids.append(can_id)
                datas.append(data.ljust(8, b"\0"))
                crc_ok.append(can_id not in protected or
                              crc8_sae_j1850(bytes([can_id & 0xFF, can_id >> 8]) + data[:7]) == data[7])
                decoded.append(sig)
        self.t = np.array(t)
        self.id = np.array(ids, dtype=np.int32)
        self.data = np.frombuffer(b"".join(datas), dtype=np.uint8).reshape(-1, 8)
        self.crc_ok = np.array(crc_ok)
        self.counter = np.array([s.get("counter", -1) for s in decoded], dtype=np.int32)
        self.sig = {}
        for key in ("position", "velocity", "pressure", "encoder_fault", "sensor_fault",
                    "motor_current", "oil_temperature"):
            self.sig[key] = np.array([float(s.get(key, np.nan)) for s in decoded])

    def of(self, can_id):
        return np.nonzero(self.id == can_id)[0]


@functools.lru_cache(maxsize=None)
def recording(name):
    return Recording(name)


def expected():
    """faults.expected: list of (kind, {key: value})."""
    rows = []
    with open(os.path.join(DATA, "faults.expected")) as f:
        for line in f:
            w = line.split("#")[0].split()
            if w:
                rows.append((w[0], dict(kv.split("=", 1) for kv in w[1:] if "=" in kv), w[1:]))
    return rows


def expected_events(kind):
    return [kv for k, kv, _ in expected() if k == kind]


def pressure_at(rec, t):
    """The last valid recorded PRESSURE (kPa) before each time t: what a receiver knows."""
    idx = rec.of(0x190)
    good = idx[rec.crc_ok[idx] & (rec.sig["sensor_fault"][idx] == 0)]
    k = np.searchsorted(rec.t[good], t, side="right") - 1
    return np.where(k >= 0, rec.sig["pressure"][good][np.maximum(k, 0)], np.nan)


# ---- the tests ------------------------------------------------------------------------

@pytest.mark.no_san
@pytest.mark.parametrize("name", ALL)
def test_recordings_size_and_format(name):
    """gzip, well under 5 MB; strictly increasing timestamps; every line decodes."""
    size = os.path.getsize(os.path.join(DATA, name + ".log.gz"))
    assert size < 4.5e6, f"{name}.log.gz is {size} bytes"
    rec = recording(name)
    assert rec.bad_lines == [], f"{name}: lines not decoding: {rec.bad_lines[:5]}"
    assert len(rec.t) > 100000
    assert np.all(np.diff(rec.t) > 0), f"{name}: timestamps not increasing"
    # a frame of a 1 Mbit/s bus lasts >= 47 us (SOF..EOF): no two lines closer than that
    assert np.min(np.diff(rec.t)) >= 47e-6 - 1e-9


@pytest.mark.no_san
@pytest.mark.parametrize("name", ALL)
def test_recordings_crc(name):
    """CRC passes on every protected frame except the injected ones (exact count per id)."""
    rec = recording(name)
    bad = {int(i): int(n) for i, n in zip(*np.unique(rec.id[~rec.crc_ok], return_counts=True))}
    want = {}
    if name == "faults":
        for kv in expected_events("crc"):
            want[int(kv["id"], 16)] = want.get(int(kv["id"], 16), 0) + int(kv["applied"])
            assert kv["applied"] == kv["count"]
    assert bad == want


def counter_gaps(rec, can_id):
    """For the frames of can_id a receiver accepts (good CRC): (time, delta mod 15) for each
    step whose delta is not 1, and the number of exact duplicates (REPEATED)."""
    idx = rec.of(can_id)
    idx = idx[rec.crc_ok[idx]]
    c = rec.counter[idx]
    assert np.all((c >= 0) & (c <= 14)), f"0x{can_id:03X}: counter 15 or missing"
    delta = (np.diff(c) + 15) % 15
    dup = (delta == 0) & np.all(rec.data[idx[1:]] == rec.data[idx[:-1]], axis=1)
    assert np.all(dup == (delta == 0)), f"0x{can_id:03X}: repeated counter with new data"
    jumps = np.nonzero(delta > 1)[0]
    return [(rec.t[idx[k + 1]], int(delta[k])) for k in jumps], int(dup.sum())


@pytest.mark.no_san
@pytest.mark.parametrize("name", ALL)
def test_recordings_counters(name):
    """Alive counters +1 per frame of each id, SYNC counters 1..240 +1 per SYNC; in faults
    every jump and duplicate is an injected event, with the size faults.expected states."""
    rec = recording(name)
    lost = {}     # id -> list of (t_s, frames lost) expected
    repeats = {}  # id -> count
    sync_gaps = []
    if name == "faults":
        for kind, kv, _ in expected():
            if kind in ("crc", "drop") and int(kv["id"], 16) < 0x700:
                lost.setdefault(int(kv["id"], 16), []).append((float(kv["first_s"]), int(kv["applied"])))
            elif kind == "repeat":
                repeats[int(kv["id"], 16)] = repeats.get(int(kv["id"], 16), 0) + int(kv["applied"])
            elif kind == "silent":
                node = int(kv["node"])
                ids = [0x190] if node == 16 else [0x180 + node, 0x280 + node]
                for can_id, n in zip(ids, (int(kv["data"]), int(kv["motor"]))):
                    lost.setdefault(can_id, []).append((float(kv["first_s"]), n))
            elif kind == "sync_missing":
                sync_gaps.append((float(kv["first_s"]), int(kv["applied"])))
    for can_id in list(range(0x181, 0x187)) + list(range(0x281, 0x287)) + [0x190]:
        gaps, dups = counter_gaps(rec, can_id)
        want = sorted(lost.get(can_id, []))
        assert len(gaps) == len(want), f"0x{can_id:03X}: counter jumps {gaps}, expected {want}"
        for (t_gap, delta), (t_ev, n) in zip(gaps, want):
            # n lost frames: the next accepted counter is n + 1 ahead (mod 15); the scenario
            # avoids n + 1 = 0 or 1 mod 15, which a 4-bit counter cannot show
            assert delta == (n + 1) % 15, \
                f"0x{can_id:03X}: jump of {delta} at {t_gap:.6f} s, {n} frames lost at {t_ev:.6f} s"
            assert 0 <= t_gap - t_ev < 5.0
        assert dups == repeats.get(can_id, 0), f"0x{can_id:03X}: {dups} repeated frames"
    # SYNC: 1..240, +1 each; after a sync_missing of n SYNCs the counter jumps by n + 1
    s = rec.of(0x080)
    c = rec.counter[s]
    assert c.min() >= 1 and c.max() <= 240 and c[0] == 1
    step = (np.diff(c) - 1) % 240 + 1
    jumps = [(rec.t[s[k + 1]], int(step[k])) for k in np.nonzero(step != 1)[0]]
    assert [j for _, j in jumps] == [n % 240 + 1 for _, n in sync_gaps]
    for (t_jump, _), (t_ev, n) in zip(jumps, sync_gaps):
        assert abs(t_jump - (t_ev + n * 0.002)) < 0.001
    period = np.diff(rec.t[s])
    assert abs(np.median(period) - 0.002) < 1e-6


@pytest.mark.no_san
@pytest.mark.parametrize("name", ALL)
def test_recordings_speed_bound(name):
    """Recorded |velocity| <= q̇_lim(recorded pressure, true viscosity factor) +
    SPEED_NOISE_RAD_S for every valid JOINT_STATE, and the fast moves do reach the boundary
    (the check is not vacuous; for oil_cold, a cold arm is slower than the table allows)."""
    rec = recording(name)
    oil, _, _ = scenario(name)
    reached = 0.0
    for j in range(6):
        idx = rec.of(0x181 + j)
        idx = idx[rec.crc_ok[idx] & (rec.sig["encoder_fault"][idx] == 0)]
        p_kpa = pressure_at(rec, rec.t[idx])
        ok = ~np.isnan(p_kpa)
        idx, p_kpa = idx[ok], p_kpa[ok]
        lim = qd_lim(oil, p_kpa / 1000.0, factor_at(name, rec.t[idx]))[:, j]
        v = np.abs(rec.sig["velocity"][idx])
        excess = v - lim
        k = int(np.argmax(excess))
        assert excess[k] <= SPEED_NOISE_RAD_S, \
            f"joint {j + 1}: |v| {v[k]:.4f} rad/s > q̇_lim {lim[k]:.4f} at {rec.t[idx[k]]:.4f} s, p {p_kpa[k]} kPa"
        reached = max(reached, float(np.max(v / lim)))
    assert reached > 0.97, f"no joint came near its boundary (max |v|/q̇_lim {reached:.3f})"


def plateaus(points):
    """Consecutive breakpoints with the same pressure: [(t_start, t_end, p_mpa)]."""
    return [(a[0], b[0], a[1]) for a, b in zip(points, points[1:]) if a[1] == b[1]]


@pytest.mark.no_san
@pytest.mark.parametrize("name", TANKS)
def test_recordings_pressure_plateaus(name):
    """The scenario's plateaus are 0.01, 45, 70, 110 MPa; on each the recorded pressure sits
    at the plateau value, and for the first 10 s the arm rests at q_typ (evaluation window)."""
    rec = recording(name)
    _, points, events = scenario(name)
    pl = plateaus(points)
    assert [p for _, _, p in pl] == [0.01, 45, 70, 110]
    idx = rec.of(0x190)
    idx = idx[rec.crc_ok[idx]]
    for t0, t1, p_mpa in pl:
        sel = idx[(rec.t[idx] >= t0 + PLATEAU_SETTLE_S) & (rec.t[idx] <= t1)]
        assert len(sel) >= (t1 - t0 - PLATEAU_SETTLE_S) * 50 - 2
        err = np.abs(rec.sig["pressure"][sel] - p_mpa * 1000)
        assert err.max() <= PLATEAU_TOL_KPA, f"{p_mpa} MPa plateau: off by {err.max()} kPa"
        first_motion = min(t for t, _ in events if t >= t0)
        assert first_motion - t0 >= 10.0, f"rest on the {p_mpa} MPa plateau shorter than 10 s"
        for j in range(6):
            js = rec.of(0x181 + j)
            js = js[(rec.t[js] >= t0) & (rec.t[js] < t0 + 10.0)]
            assert np.abs(rec.sig["velocity"][js]).max() < SPEED_NOISE_RAD_S
            assert np.abs(rec.sig["position"][js] - Q_TYP_RAD[j]).max() < REST_TOL_RAD
    # outside the plateaus: the ramps go up, and the run ends at 115 MPa
    last = rec.sig["pressure"][idx[-1]]
    assert abs(last - 115000) <= PLATEAU_TOL_KPA


@pytest.mark.no_san
def test_recordings_faults_expected():
    """faults.expected against the log, counted here: frames per id, heartbeat and SYNC gaps,
    fault bits per window, and the scenario's requested sizes."""
    rec = recording("faults")
    rows = expected()
    top = {k: w for k, _, w in rows if k in ("seed", "frames", "duration_s")}
    assert int(top["frames"][0]) == len(rec.t)
    for kv in expected_events("frames_id"):
        assert len(rec.of(int(kv["id"], 16))) == int(kv["n"]), kv
    for kind in ("crc", "drop", "repeat"):
        for kv in expected_events(kind):
            assert kv["applied"] == kv["count"], kv
    # SYNC missing: one gap of (n + 1) periods per event, n = duration / 2 ms
    s = rec.of(0x080)
    gaps = np.diff(rec.t[s])
    big = sorted(np.round(gaps[gaps > 0.003] / 0.002).astype(int).tolist())
    want = sorted(int(kv["applied"]) + 1 for kv in expected_events("sync_missing"))
    assert big == want
    for kv in expected_events("sync_missing"):
        assert int(kv["applied"]) == round(float(kv["duration_s"]) / 0.002)
    # silent nodes: nothing of theirs in the window; heartbeats missing = the count stated
    n_hb = len(rec.of(0x701))  # node 1 is never faulted: boot-up + one a second
    assert n_hb == round(float(top["duration_s"][0]))
    missing = {n: 0 for n in (1, 2, 3, 4, 5, 6, 16)}
    for kv in expected_events("drop"):
        if int(kv["id"], 16) >= 0x700:
            missing[int(kv["id"], 16) - 0x700] += int(kv["applied"])
    for kv in expected_events("silent"):
        node, t0, dur = int(kv["node"]), float(kv["t_s"]), float(kv["duration_s"])
        ids = [0x190, 0x710] if node == 16 else [0x180 + node, 0x280 + node, 0x700 + node]
        for can_id in ids:
            t = rec.t[rec.of(can_id)]
            assert not np.any((t >= t0 + 0.001) & (t < t0 + dur)), f"node {node} not silent"
        missing[node] += int(kv["heartbeat"])
        if dur >= 1.0:  # a receiver sees no heartbeat for longer than the silence
            assert np.max(np.diff(rec.t[rec.of(0x700 + node)])) >= dur
    for node, n in missing.items():
        assert len(rec.of(0x700 + node)) == n_hb - n, f"heartbeats of node {node}"
    # encoder faults: JOINT_STATE frames with encoder_fault, inside the window only
    total = [0] * 6
    for kv in expected_events("encoder_fault"):
        j, t0, dur = int(kv["joint"]), float(kv["t_s"]), float(kv["duration_s"])
        idx = rec.of(0x180 + j)
        bits = rec.sig["encoder_fault"][idx] == 1
        inside = (rec.t[idx] >= t0) & (rec.t[idx] < t0 + dur + 0.001)
        assert int(np.sum(bits & inside)) == int(kv["applied"]) == round(dur / 0.002)
        total[j - 1] += int(kv["applied"])
    for j in range(6):
        assert int(np.sum(rec.sig["encoder_fault"][rec.of(0x181 + j)] == 1)) == total[j]
    # pressure sensor faults: PRESSURE frames with sensor_fault, inside the window only
    idx = rec.of(0x190)
    bits = rec.sig["sensor_fault"][idx] == 1
    n_total = 0
    for kv in expected_events("pressure_fault"):
        t0, dur = float(kv["t_s"]), float(kv["duration_s"])
        inside = (rec.t[idx] >= t0) & (rec.t[idx] < t0 + dur + 0.001)
        assert int(np.sum(bits & inside)) == int(kv["applied"]) == round(dur / 0.020)
        n_total += int(kv["applied"])
    assert int(bits.sum()) == n_total
    tot = [w for k, _, w in rows if k == "total"][0]
    assert tot[0] == "encoder_fault_frames=" + ",".join(map(str, total))
    assert tot[1] == f"sensor_fault_frames={n_total}"


@pytest.mark.parametrize("name", ALL)
def test_recordings_regenerate(name, tmp_path):
    """make recordings is reproducible: dexmon-sim gives the committed bytes (and, for
    faults, the committed expected counts)."""
    assert os.path.exists(SIM), f"{SIM} not built (make {OUT}/bin/dexmon-sim)"
    log, exp = tmp_path / f"{name}.log", tmp_path / f"{name}.expected"
    subprocess.run([SIM, os.path.join(DATA, name + ".scenario"), "--log", str(log),
                    "--expected", str(exp), "--quiet"], check=True)
    with gzip.open(os.path.join(DATA, name + ".log.gz"), "rb") as f:
        committed = hashlib.sha256(f.read()).hexdigest()
    assert hashlib.sha256(log.read_bytes()).hexdigest() == committed, \
        f"{name}: regenerated log differs from tests/data/{name}.log.gz: run make recordings"
    committed_expected = os.path.join(DATA, name + ".expected")
    if os.path.exists(committed_expected):
        with open(committed_expected, "rb") as f:
            assert exp.read_bytes() == f.read(), f"{name}.expected differs: run make recordings"
    assert os.path.exists(committed_expected) == (name == "faults" or name in OIL_RUNS)


# Excitation check: a band of ± OIL_BAND × q̇_lim around each speed fraction must hold at
# least OIL_MIN_S of JOINT_STATE samples, for each joint, direction and window.
OIL_FRACTIONS = (0.25, 0.5, 0.75, 1.0)
OIL_BAND = 0.05
OIL_MIN_S = 0.3


def oil_windows(name):
    """(t0, t1) windows that must each hold the whole excitation: the pressure plateaus, or,
    with a factor step, the motion before and after it."""
    _, points, events = scenario(name)
    steps = [t for t, w in events if w[0] == "viscosity_factor"]
    if steps:
        moves = [t for t, w in events if w[0] == "move"]
        return [(moves[0], steps[0]), (steps[0], float("inf"))]
    pl = plateaus(points)
    last = points[-1]
    return [(t0, t1) for t0, t1, _ in pl] + [(last[0], float("inf"))]


@pytest.mark.no_san
@pytest.mark.parametrize("name", OIL_RUNS)
def test_recordings_oil_excitation(name):
    """Every joint runs both ways at each speed fraction (of the true q̇_lim) in every window:
    what the viscosity estimator needs to tell b from f_c (doc/MODEL.md §9)."""
    rec = recording(name)
    oil, _, events = scenario(name)
    assert sorted({float(w[7]) for _, w in events if w[0] == "move"}) == list(OIL_FRACTIONS)
    windows = oil_windows(name)
    assert len(windows) == (2 if name == "oil_contamination" else 4)
    for j in range(6):
        idx = rec.of(0x181 + j)
        idx = idx[rec.crc_ok[idx]]
        t = rec.t[idx]
        lim = qd_lim(oil, pressure_at(rec, t) / 1000.0, factor_at(name, t))[:, j]
        ratio = rec.sig["velocity"][idx] / lim
        for t0, t1 in windows:
            inside = (t >= t0) & (t < t1)
            for f in OIL_FRACTIONS:
                for sign in (1, -1):
                    n = int(np.sum(inside & (np.abs(ratio - sign * f) < OIL_BAND)))
                    assert n >= OIL_MIN_S * 500, \
                        f"joint {j + 1}, {t0}-{t1} s: {n} samples at {sign * f:+} q̇_lim"


@pytest.mark.no_san
@pytest.mark.parametrize("name", OIL_RUNS)
def test_recordings_oil_truth(name):
    """The .expected file states the plant's truth the scenario sets (what an estimator must
    recover): viscosity factor and its step, seal friction, torque constants."""
    rows = {}
    with open(os.path.join(DATA, name + ".expected")) as f:
        for line in f:
            w = line.split()
            if w and w[0] in ("plant", "viscosity_factor"):
                rows.setdefault(w[0], []).append(dict(kv.split("=", 1) for kv in w[1:]))
    plant = rows["plant"][0]
    want_factor = {"oil_cold": "1.4"}.get(name, "1")
    want_fc = "5,10,5,2,2,1" if name == "oil_seal_j2" else "5,5,5,2,2,1"
    assert (plant["oil"], plant["viscosity_factor"], plant["seal_friction_nm"]) == ("hydraulic_22", want_factor,
                                                                                     want_fc)
    assert plant["torque_constant_nm_a"] == "0.3,0.6,0.4,0.15,0.15,0.08"  # τ_mot_max / 10 A
    steps = [(float(r["t_s"]), float(r["factor"])) for r in rows.get("viscosity_factor", [])]
    assert steps == ([(40.0, 1.8)] if name == "oil_contamination" else [])
    if steps:  # the step comes when the recorded pressure reaches 70 MPa
        rec = recording(name)
        assert abs(pressure_at(rec, np.array([steps[0][0] + 0.5]))[0] - 70000) < 1000


@pytest.mark.parametrize("text,where", [
    ("duration_s 10\noil water\n", ":2: field 'oil'"),
    ("at 1 crc 0x701 2\n", ":1: field 'can_id'"),
    ("pressure 1 10\npressure 0.5 20\n", ":2: field 't_s'"),
    ("seed 1\nseal_friction_nm 5 5 5 2 2 -1\n", ":2: field 'f6'"),
    ("at 40 viscosity_factor 20\n", ":1: field 'factor'"),
])
def test_recordings_sim_rejects_bad_scenario(text, where, tmp_path):
    """dexmon-sim on a bad scenario: exit 2, a message naming the file, line and field."""
    bad = tmp_path / "bad.scenario"
    bad.write_text(text)
    r = subprocess.run([SIM, str(bad), "--log", str(tmp_path / "x.log")], capture_output=True, text=True)
    assert r.returncode == 2
    assert f"{bad}{where}" in r.stderr, r.stderr
    r = subprocess.run([SIM, str(bad)], capture_output=True, text=True)  # no output chosen
    assert r.returncode == 2 and "exactly one of --log, --iface" in r.stderr
