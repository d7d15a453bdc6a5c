"""The stress tools (stress/README.md) on small inputs, so that `make test` keeps them honest:
the LD_PRELOAD probe against dexmond's own stderr and faults.expected (and zero heap
allocations per frame after warm-up on a real recording), dxm_line_stamp against lines with
known timestamps, the Python pipeline against `dexmon eval`, and the scenario helpers by hand."""
import os
import re
import subprocess
import sys
import time

import numpy as np
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OUT = os.path.join(ROOT, os.environ.get("OUT", "build/default"))
sys.path.insert(0, os.path.join(ROOT, "stress"))
import stresslib as sl  # noqa: E402

PROBE = os.path.join(OUT, "lib", "libdxm_probe.so")
DEXMOND = os.path.join(OUT, "bin", "dexmond")
DEXMON = os.path.join(OUT, "bin", "dexmon")
STAMP = os.path.join(OUT, "bin", "dxm_line_stamp")
DATA = os.path.join(ROOT, "tests", "data")
SAN = os.environ.get("SAN") == "1"


@pytest.fixture(scope="module")
def faults_probe(tmp_path_factory):
    if SAN:
        pytest.skip("SAN=1: the probe is an LD_PRELOAD malloc interposer, ASan owns malloc")
    d = tmp_path_factory.mktemp("probe")
    out = d / "probe.txt"
    # an allocation after the 10th STATUS (st[9]) leaves its backtrace in the probe's file
    env = dict(os.environ, DXM_PROBE_OUT=str(out), LD_PRELOAD=PROBE, DXM_PROBE_BT_AFTER_STATUS="9")
    p = subprocess.run([DEXMOND, "--replay", os.path.join(DATA, "faults.log.gz"), "--fast", "--exit-at-end",
                        "--lcm-url", "memq://"], env=env, capture_output=True, text=True, timeout=120, cwd=ROOT)
    assert p.returncode == 0, p.stderr
    probe = sl.read_probe(str(out))
    probe["text"] = out.read_text()
    return probe, p.stderr


@pytest.mark.no_san  # the probe cannot run under ASan (faults_probe)
def test_stress_probe_status_matches_expected(faults_probe):
    """The probe's last STATUS line carries the counts faults.expected says were sent."""
    pr, err = faults_probe
    exp = sl.read_expected(os.path.join(DATA, "faults.expected"))
    fin = pr["status"][-1]
    assert fin["frames_total"] == exp["frames"] == 221167
    assert (fin["frames_total"], fin["sample_sets"], fin["partial"], fin["evaluations"]) == sl.exit_counts(err)
    # 60 s of data (last frame at 59.99 s): a STATUS at 1..59 s and the final one
    assert len(pr["status"]) == 60 and pr["status"][0]["utime"] == 1765000001000059
    assert fin["wrong_crc"] == 5 + 3 + 2 and fin["repeated"] == 3 + 2 + 1


@pytest.mark.no_san  # the probe cannot run under ASan (faults_probe)
def test_stress_probe_alarms_match_stderr(faults_probe):
    """Every state change dexmond logs on stderr is one ALARM with a new seq in the probe."""
    pr, err = faults_probe
    logged = re.findall(r"alarm \w+ \[(\w+)\] (\w+)(?: #(\d+))?", err)
    seen = sl.alarm_transitions(pr["alarm"])
    names = {0: "NORMAL", 1: "UNACKED", 2: "ACKED", 3: "RTN_UNACKED"}
    got = [(names[a["state"]], a["name"], str(a["instance"]) if a["instance"] >= 0 else "") for a in seen]
    assert got == [(s, n, i) for s, n, i in logged] and len(got) > 10


@pytest.mark.no_san  # the probe cannot run under ASan (faults_probe)
def test_stress_probe_no_heap_after_warmup(faults_probe):
    """Zero allocations per frame after the first 10 s of a recording with every fault kind
    (LCM memq://: no network thread); all of them happen before, none per frame later."""
    pr, _ = faults_probe
    st = pr["status"]
    w = st[9]
    assert st[-1]["frames_total"] - w["frames_total"] > 150000
    late = [ln for ln in pr["text"].splitlines() if not ln.startswith(("status", "alarm", "exit"))]
    assert st[-1]["allocs"] - w["allocs"] == 0, ([s["allocs"] for s in st], "\n".join(late[:60]))
    assert pr["bt"] == 0
    assert w["allocs"] > 100  # the probe does count (start-up: YAML, URDF, LCM)
    assert max(s["rss_kb"] for s in st[9:]) - min(s["rss_kb"] for s in st[9:]) <= 64


def test_stress_line_stamp_known_delays(tmp_path):
    """Lines stamped 5 ms in the past read as ~5 ms late; non-frame lines are counted apart;
    --copy writes exactly the input."""
    now = time.time()
    lines = [f"({now - 0.005 + k * 1e-6:.6f}) vcan0 181#0000000000000000" for k in range(100)]
    lines.insert(50, "DROPCOUNT: dropped 1 CAN frame on 'vcan0' socket (total drops 1)")
    text = "\n".join(lines) + "\n"
    copy = tmp_path / "copy.log"
    p = subprocess.run([STAMP, "--copy", str(copy)], input=text, capture_output=True, text=True, timeout=30)
    assert copy.read_text() == text
    assert p.returncode == 0, p.stderr
    kv = sl.parse_kv_line("s " + p.stdout.strip())[1]
    assert kv["lines"] == 100 and kv["malformed"] == 1 and "DROPCOUNT" in p.stderr
    assert 4900 <= kv["p50_us"] <= 5000 + 2_000_000  # at least the 5 ms; a loaded machine adds
    assert kv["p50_us"] <= kv["p99_us"] <= kv["max_us"] + 1


def test_stress_pressure_profile_helpers():
    """Piecewise-linear profile held at the ends, crossings both ways (by hand)."""
    prof = [(0, 0.01), (90, 0.01), (120, 45), (200, 45), (260, 85)]
    assert sl.pressure_at(prof, -5) == 0.01 and sl.pressure_at(prof, 300) == 85
    assert sl.pressure_at(prof, 105) == pytest.approx(0.01 + (45 - 0.01) / 2)
    assert sl.crossings(prof, 65, rising=True) == [pytest.approx(200 + 60 * 20 / 40)]
    assert sl.crossings(prof, 65, rising=False) == []
    assert sl.crossings(list(reversed([(t, p) for t, p in [(0, 85), (60, 45)]])), 65, rising=False) == []
    al = sl.yaml_alarms(os.path.join(ROOT, "host/config/deepsea_arm.yaml"))
    assert al["DEPTH_RATING"]["threshold_mpa"] == 110 and al["DEXTERITY_LOW"]["on_delay_s"] == 1.5


def test_stress_python_pipeline_matches_dexmon_eval(tmp_path):
    """The pipeline `make bench` times computes the I_mean `dexmon eval` gives on the same
    inputs (first 2 s of the tank recording: rest at 0.01 MPa, q_typ)."""
    import gzip
    import json
    log = tmp_path / "head.log"
    with gzip.open(os.path.join(DATA, "tank_hydraulic_22.log.gz"), "rt") as f, open(log, "w") as g:
        for k, line in enumerate(f):
            if k >= 7720:
                break
            g.write(line)
    npz = tmp_path / "s.npz"
    p = subprocess.run([sys.executable, os.path.join(ROOT, "stress/python_pipeline.py"), str(log),
                        "--samples", str(npz)], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    d = np.load(npz)
    assert len(d["i_mean_m"]) > 900
    fmt = lambda v: ",".join(repr(float(x)) for x in v)  # noqa: E731
    for k in (100, 500, len(d["i_mean_m"]) - 1):
        j = json.loads(subprocess.run(
            [DEXMON, "eval", "--json", "--q", fmt(np.degrees(d["q_rad"][k])), "--qd", fmt(d["qd_rad_s"][k]),
             "--qdd", fmt(d["qdd_rad_s2"][k]), "--pressure-mpa", repr(float(d["pressure_pa"][k]) / 1e6)],
            check=True, capture_output=True, text=True).stdout)
        assert d["i_mean_m"][k] == pytest.approx(j["i_mean_m"], rel=1e-9)
    assert float(np.median(d["i_mean_m"])) == pytest.approx(0.4816, abs=0.001)  # doc/MODEL.md §7


@pytest.mark.parametrize("seed, drop_js, sync_gap", [
    (1, 0.0, 0.0),      # the recording as it is: 62999 full sets
    (7, 0.01, 0.002),   # 1 % of JOINT_STATE lost, now and then 5 SYNCs missing (arrival grouping)
    (11, 0.05, 0.0),    # 5 % lost
])
def test_stress_sets_from_capture_matches_dexmond(tmp_path, seed, drop_js, sync_gap):
    """make saturate's oracle (stress/sets_from_capture.awk, the grouping rules written again)
    forms exactly dexmond's sample sets and partial sets on a mutated recording."""
    import gzip
    import random
    rnd = random.Random(seed)
    out, skip = [], 0
    with gzip.open(os.path.join(DATA, "tank_hydraulic_22.log.gz"), "rt") as f:
        for line in f:
            can_id = line.split()[2].split("#")[0]
            if can_id == "080":
                if skip:
                    skip -= 1
                    continue
                if rnd.random() < sync_gap:
                    skip = 5
                    continue
            if can_id in ("181", "182", "183", "184", "185", "186") and rnd.random() < drop_js:
                continue
            out.append(line)
    log = tmp_path / "mutated.log"
    log.write_text("".join(out))
    awk = subprocess.run(["awk", "-v", "PA_US=3000", "-v", "NS_US=6000", "-v", "P_US=2000", "-f",
                          os.path.join(ROOT, "stress", "sets_from_capture.awk"), str(log)],
                         capture_output=True, text=True, check=True, timeout=120)
    model = dict(kv.split("=") for kv in awk.stdout.split())
    d = subprocess.run([DEXMOND, "--replay", str(log), "--fast", "--exit-at-end", "--lcm-url", "memq://",
                        "--config", os.path.join(ROOT, "host", "config", "deepsea_arm.yaml")],
                       capture_output=True, text=True, timeout=300)
    assert d.returncode == 0, d.stderr[-500:]
    got = sl.exit_counts(d.stderr)
    assert got, d.stderr[-500:]
    assert (int(model["sets"]), int(model["partial"])) == got[1:3]
    if drop_js == 0 and sync_gap == 0:
        assert (int(model["sets"]), int(model["partial"])) == (62999, 0)
    if sync_gap:
        assert int(model["arrival_sets"]) > 0  # the arrival rules were exercised
