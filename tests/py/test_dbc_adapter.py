"""The DBC input adapter (host/include/dexmon/adapter/dbc_adapter.hpp) over a whole recording:
tests/data/proto_vendor.log.gz through examples/dbc/vendor_arm.dbc and vendor_arm_map.yaml
(tests/py/tools/dxm_adapter_dump.cpp prints each frame's verdict and readings, exact as hex
floats). Every reading equals what cantools decodes of the same frame, scaled to SI here
(math.radians, bar * 1e5), to the last bit; the readings answer the same SYNCs as the same
dive in dexmon's own protocol (proto_dexmon.log.gz, decoded by cantools against dexmon.dbc)
and equal its values within half a step of the vendor's encoding (test_sim_protocols'
bounds); flags, faults and heartbeats equal the dexmon recording's."""
import gzip
import json
import math
import os
import subprocess

import cantools
import numpy as np
import pytest

from test_sim_protocols import ENCODER_FAULT_JOINT, VELOCITY_MEMORY, Samples, compare, decode_dexmon, frames, half_step

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OUT = os.environ.get("OUT", "build/default")
TOOL = os.path.join(ROOT, OUT, "bin", "dxm_adapter_dump")
DBC = os.path.join(ROOT, "examples", "dbc", "vendor_arm.dbc")
MAP = os.path.join(ROOT, "examples", "dbc", "vendor_arm_map.yaml")
LOG = os.path.join(ROOT, "tests", "data", "proto_vendor.log.gz")
FLAGS = {"encoder_fault": 1, "motor_enabled": 2, "over_temperature": 4, "limit_switch": 8, "driver_fault": 32}
NMT = {"BOOT": 0, "RUN": 5, "IDLE": 127, "HALT": 4}


def dump(*args):
    assert os.path.exists(TOOL), f"{TOOL} not built (make {OUT}/bin/dxm_adapter_dump)"
    p = subprocess.run([TOOL, *args], capture_output=True, text=True)
    return p


def hexf(s):
    return float.fromhex(s)


@pytest.fixture(scope="module")
def run():
    p = dump("dbc", DBC, MAP, LOG)
    assert p.returncode == 0, p.stderr
    lines = p.stdout.splitlines()
    head, out = json.loads(lines[0]), [json.loads(x) for x in lines[1:]]
    return head, out, frames("vendor")


def expected_readings(db, fid, ext, data, env):
    """The readings of one frame from cantools' decoding, by the map's rules."""
    msg = db.get_message_by_frame_id(fid)
    assert msg.is_extended_frame == ext
    sig = msg.decode(data, decode_choices=False)
    n = msg.name
    if n == "CYCLE":
        return [("SYNC", 0, sig["cycle_no"])]
    if n.endswith("_STATE"):
        flags = (FLAGS["encoder_fault"] * sig["enc_fault"] + FLAGS["motor_enabled"] * (sig["drive_state"] == 2) +
                 FLAGS["over_temperature"] * sig["overtemp_warn"] + FLAGS["limit_switch"] * sig["limit_active"] +
                 FLAGS["driver_fault"] * sig["drive_fault"])
        return [("JOINT", int(n[3]), math.radians(sig["angle"]), math.radians(sig["speed"]), flags)]
    if n.endswith("_DRIVE"):
        return [("MOTOR", int(n[3]), sig["current"], 0.0, sig["winding_temp"])]
    if n == "ENV":
        env.update(sig)
        if "oil_temp" not in env or "pressure" not in env:
            return []
        return [("PRESSURE", env["pressure"] * 1e5, env["oil_temp"], int(env["sensor_state"] in (1, 2)))]
    assert n.startswith("ALIVE_")
    return [("NMT", NMT[str(msg.signals[0].choices[sig["node_state"]])])]


def got_readings(rec):
    out = []
    for r in rec["r"]:
        k = r["k"]
        if k == "SYNC":
            out.append((k, 0, r["c"]))
        elif k == "JOINT":
            out.append((k, r["j"], hexf(r["a"]), hexf(r["b"]), r["f"]))
            assert r["m"] == sum(FLAGS.values())
        elif k == "MOTOR":
            out.append((k, r["j"], hexf(r["a"]), hexf(r["b"]), hexf(r["cc"])))
        elif k == "PRESSURE":
            out.append((k, hexf(r["a"]), hexf(r["b"]), r["fault"]))
        else:
            out.append((k, r["nmt"]))
    return out


def test_dbc_adapter_equals_cantools(run):
    """Each of the recording's frames: the message cantools finds, verdict OK (the counters run
    +1, no frame is short), and the readings cantools' values give, equal to the last bit."""
    head, out, fr = run
    db = cantools.database.load_file(DBC)
    names = [m[2] for m in head["messages"]]
    assert len(out) == len(fr) == 91551
    env, kinds = {}, {}
    for i, ((t, fid, ext, data), rec) in enumerate(zip(fr, out)):
        assert rec["t"] == t
        assert names[rec["slot"]] == db.get_message_by_frame_id(fid).name, f"frame {i}"
        assert rec["v"] == "OK" and rec["lost"] == 0, f"frame {i}: {rec}"
        want = expected_readings(db, fid, ext, data, env)
        assert got_readings(rec) == want, f"frame {i} ({fid:X}#{data.hex()})"
        for w in want:
            kinds[w[0]] = kinds.get(w[0], 0) + 1
    print("readings:", kinds)
    assert kinds == {"SYNC": 11999, "JOINT": 69994, "MOTOR": 6994, "PRESSURE": 2399, "NMT": 164}
    assert head["nodes"] == [[j, f"JNT{j}", True] for j in range(1, 7)] + [[16, "ENV_SENSOR", True]]


def adapter_samples(run):
    """The adapter's readings as test_sim_protocols' Samples (keyed by the SYNC they answer);
    PRESSURE at page 2 of ENV, where the dexmon recording's PRESSURE frame is."""
    _, out, fr = run
    s = Samples()
    for (t, fid, _, data), rec in zip(fr, out):
        for r in rec["r"]:
            if r["k"] == "SYNC":
                s.sync_t.append(t)
            elif r["k"] == "JOINT":
                s.add(s.state, r["j"], t, {"q_rad": hexf(r["a"]), "qd_rad_s": hexf(r["b"]),
                                           "enabled": r["f"] >> 1 & 1, "fault": r["f"] & 1})
            elif r["k"] == "MOTOR":
                s.add(s.motor, r["j"], t, {"i_a": hexf(r["a"]), "winding_c": hexf(r["cc"])})
            elif r["k"] == "PRESSURE" and data[0] == 2:
                s.env.append((t, {"p_pa": hexf(r["a"]), "temp_c": hexf(r["b"]), "fault": r["fault"]}))
            elif r["k"] == "NMT":
                s.other.append((t, rec["node"], r["nmt"]))
    return s


@pytest.fixture(scope="module")
def samples(run):
    return adapter_samples(run), decode_dexmon()


@pytest.mark.parametrize("table,quantity,memory", [("state", "q_rad", 0), ("state", "qd_rad_s", VELOCITY_MEMORY),
                                                   ("motor", "i_a", 0)])
def test_dbc_adapter_joint_values_equal_truth(samples, table, quantity, memory):
    """The adapter's joint values answer the SYNCs dexmon's recording answers and equal its
    values within half a step of the vendor's encoding."""
    ours, ref = samples
    assert len(ours.sync_t) == len(ref.sync_t) == 11999
    res, n_moved = compare(ref, ours, table, quantity, memory)
    assert n_moved <= 24
    for j, n_all, n_cmp, x, y in res:
        bound = half_step("vendor", quantity, x, j) + 1e-12 * np.abs(x)
        d = np.abs(y - x)
        print(f"{quantity} joint {j}: {n_cmp}/{n_all} samples, max |diff| {d.max():.3g}, bound {bound.max():.3g}")
        assert n_cmp >= n_all - (memory + 1) * n_moved
        assert np.all(d <= bound), f"joint {j}: worst {d.max()}"


def dexmon_winding():
    """JOINT_MOTOR's winding temperature per joint and SYNC, cantools on the dexmon recording."""
    db = cantools.database.load_file(os.path.join(ROOT, "firmware", "protocol", "dexmon.dbc"))
    s = Samples()
    for t, fid, _, data in frames("dexmon"):
        if fid == 0x080:
            s.sync_t.append(t)
        elif 0x281 <= fid <= 0x286:
            s.add(s.motor, fid - 0x280, t, db.decode_message(fid, data)["winding_temperature"])
    return s


def test_dbc_adapter_flags_and_winding_equal_truth(samples):
    """encoder_fault at every sample as dexmon's (joint 3's fault 150 SYNCs), motor_enabled
    as dexmon's outside it;
    the winding temperature (whole degrees in the vendor's frame) within half a degree."""
    ours, ref = samples
    for j in range(1, 7):
        ks = sorted(ref.state[j])
        assert ks == sorted(ours.state[j])
        assert [ours.state[j][k]["fault"] for k in ks] == [ref.state[j][k]["fault"] for k in ks], f"joint {j}"
        # drive_state says FAULT, not ACTIVE, while a fault bit is set: motor_enabled is off there
        assert [ours.state[j][k]["enabled"] for k in ks] == [
            ref.state[j][k]["enabled"] and not ref.state[j][k]["fault"] for k in ks], f"joint {j}"
        assert sum(ours.state[j][k]["fault"] for k in ks) == (150 if j == ENCODER_FAULT_JOINT else 0)
    wind = dexmon_winding()
    worst = 0.0
    for j in range(1, 7):
        ks = sorted(wind.motor[j])
        assert ks == sorted(ours.motor[j])
        d = np.abs(np.array([ours.motor[j][k]["winding_c"] - wind.motor[j][k] for k in ks]))
        worst = max(worst, d.max())
    print(f"winding temperature: max |diff| {worst:.3g} degC")
    assert worst <= 0.5 + 1e-9


def test_dbc_adapter_environment_and_heartbeats_equal_truth(samples):
    """Pressure and oil temperature at each of dexmon's 20 ms samples within half a step of the
    vendor's encoding; the fault where dexmon's sensor_fault or over_range is; the NMT readings
    per node those of dexmon's heartbeats."""
    ours, ref = samples
    assert len(ours.env) == len(ref.env) == 24 * 50
    for q in ("p_pa", "temp_c"):
        x = np.array([v[q] for _, v in ref.env])
        y = np.array([v[q] for _, v in ours.env])
        bound = half_step("vendor", q, x, 0) + 1e-12 * np.abs(x)
        print(f"{q}: max |diff| {np.abs(y - x).max():.3g}, bound {bound.max():.3g}")
        assert np.all(np.abs(y - x) <= bound)
    db = cantools.database.load_file(os.path.join(ROOT, "firmware", "protocol", "dexmon.dbc"))
    faults = [int(s["sensor_fault"] or s["over_range"]) for t, fid, _, d in frames("dexmon") if fid == 0x190
              for s in [db.decode_message(fid, d)]]
    assert [v["fault"] for _, v in ours.env] == faults
    print(f"pressure faults: {sum(faults)} of {len(faults)} samples")
    hb = [(fid - 0x700, d[0]) for _, fid, d in ref.other if 0x700 <= fid <= 0x77F]
    node_ids = [1, 2, 3, 4, 5, 6, 16]
    assert [(node_ids[n], s) for _, n, s in ours.other] == hb


def sets(*args):
    p = dump("--sets", *args)
    assert p.returncode == 0, p.stderr
    return [json.loads(x) for x in p.stdout.splitlines()[1:]]


def test_dbc_adapter_sample_sets_equal_dexmon_adapter():
    """The sample sets a state::SampleAssembler closes from the DBC adapter's readings of the
    vendor recording and from the dexmon adapter's of the dexmon recording: as many, at the same
    SYNC instants (but the few that frame lengths moved), the same counters, completeness,
    joints present and stale, pressure stale and fault; q and qd within half a step of the
    vendor's encoding outside qd's memory of a moved SYNC, and q-double-dot within what that
    qd error can make of it (2 bound / dt through a low pass of gain 1). (Motor values and
    the pressure land in the set of their SYNC or the next as each protocol's arbitration
    orders its frames: their readings are compared above.)"""
    ours = sets("dbc", DBC, MAP, LOG)
    ref = sets("dexmon", os.path.join(ROOT, "tests", "data", "proto_dexmon.log.gz"))
    assert len(ours) == len(ref) == 11999
    same_t = np.array([a["t"] == b["t"] for a, b in zip(ours, ref)])
    assert (~same_t).sum() <= 24
    for k in ("c", "partial", "mask", "pstale", "pfault"):
        assert [a[k] for a in ours] == [b[k] for b in ref], k
    assert [[j[6] for j in a["j"]] for a in ours] == [[j[6] for j in b["j"]] for b in ref]
    print(f"sets: {len(ours)}, {sum(a['partial'] for a in ours)} partial (joint 5 silent), "
          f"{(~same_t).sum()} at moved SYNC instants")
    bad = np.convolve(~same_t, np.ones(VELOCITY_MEMORY + 1))[:len(same_t)] > 0
    col = lambda s, i: np.array([[hexf(j[i]) for j in x["j"]] for x in s])[~bad]
    q_ref = col(ref, 0)
    bounds = {"q": np.array([half_step("vendor", "q_rad", q_ref[:, j], j + 1) for j in range(6)]).T + 1e-12,
              "qd": math.radians(0.002) / 2 + 1e-12}
    bounds["qdd"] = 2 * bounds["qd"] / 0.002
    for i, name in enumerate(("q", "qd", "qdd")):
        d = np.abs(col(ours, i) - col(ref, i))
        print(f"sets: {name} max |diff| {d.max():.3g} over {len(d)} sets, bound {np.max(bounds[name]):.3g}")
        assert np.all(d <= bounds[name]), name
