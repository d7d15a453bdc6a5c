"""dexmond with `bus.protocol: canopen` on tests/data/proto_canopen.log.gz (the simulated dive
as CiA 402 drives and a CiA 404 sensor, examples/canopen/*.dcf / *.eds) against dexmond with
its own protocol on proto_dexmon.log.gz (the same dive): the same sample sets, validity and
invalid reasons, and JOINT_STATE and DEXTERITY within the encodings' quantisation.

The bound's independent source is the two encodings' steps (firmware/sim/README.md "Bus
protocols"): positions are the dexmon counts times the gear ratio (equal), velocities are
rounded to the drive's increments per second (half a step: pi / (2^20 G) rad/s), currents to
5 mA from the dexmon frame's 1 mA (2.5 mA, plus the dexmon step's 0.5), pressures are 1 kPa in
both. Compared where both runs sampled the same thing: not at a SYNC the longer CANopen
frames delayed (once a second, with the heartbeats: the nodes sample later), nor the
VELOCITY_MEMORY sets after it (the nodes' velocity filter); motor currents and pressures not
in the sets whose SYNC burst carries the CANopen TPDO2 and pressure PDOs before the set's last
TPDO3 (the dexmon frames come after the set is complete: they count from the next set). I_mean
is then the model at those inputs: `dexmon eval` at each run's inputs of the sets that differ
most gives each run's I_mean, so their difference is the inputs' quantisation's."""
import gzip
import json
import math
import os
import re
import subprocess
import sys

import lcm
import numpy as np
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OUT = os.environ.get("OUT", "build/default")
DEXMOND = os.path.join(ROOT, OUT, "bin", "dexmond")
DATA = os.path.join(ROOT, "tests", "data")
CO_DIR = os.path.join(ROOT, "examples", "canopen")
YAML = os.path.join(ROOT, "host", "config", "deepsea_arm.yaml")
sys.path.insert(0, os.path.join(ROOT, "build", "lcm", "python"))
from dexmon import alarm_t, dexterity_t, joint_state_t, monitor_status_t  # noqa: E402

TYPES = {"DEXMON_DEXTERITY": dexterity_t, "DEXMON_STATUS": monitor_status_t, "DEXMON_ALARM": alarm_t,
         "DEXMON_JOINT_STATE": joint_state_t}
DEXMON = os.path.join(ROOT, OUT, "bin", "dexmon")
GEAR = [160, 160, 160, 100, 100, 100]  # 0x6091 of deepsea_drive_jN.dcf
VELOCITY_MEMORY = 30  # SYNCs (test_sim_protocols.py): the node's low-pass keeps 4e-7 of an old input


def canopen_yaml(tmp_path):
    """deepsea_arm.yaml with bus.protocol canopen and the example DCFs (paths absolute)."""
    text = open(YAML).read()
    text = text.replace("urdf: deepsea_arm.urdf", "urdf: " + os.path.join(ROOT, "host", "config", "deepsea_arm.urdf"))
    block = "  canopen:\n    joints:\n"
    for j in range(1, 7):
        block += f"      joint_{j}: {{file: {CO_DIR}/deepsea_drive_j{j}.dcf, joint: {j}}}\n"
    block += f"    pressure: {{file: {CO_DIR}/pressure_device.eds, node_id: 16}}\n"
    text, n = re.subn(r"(?m)^  protocol: dexmon.*$", "  protocol: canopen", text)
    assert n == 1
    text, n = re.subn(r"(?m)^(  partial_after_periods: .*\n)", lambda m: m[1] + block, text)
    assert n == 1
    path = tmp_path / "canopen_arm.yaml"
    path.write_text(text)
    return str(path)


def replay(tmp_path, log, config, name):
    path = tmp_path / f"{name}.lcm"
    cmd = [DEXMOND, "--replay", log, "--fast", "--exit-at-end", "--config", config, "--lcm-url", f"file://{path}?mode=w"]
    p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    out = {c: [] for c in TYPES}
    for ev in lcm.EventLog(str(path), "r"):
        if ev.channel not in TYPES:
            continue
        m = TYPES[ev.channel].decode(ev.data)
        for k in m.__slots__:
            if isinstance(getattr(m, k), map):
                setattr(m, k, list(getattr(m, k)))
        out[ev.channel].append(m)
    return out, p.stderr


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("canopen")
    co = replay(tmp, os.path.join(DATA, "proto_canopen.log.gz"), canopen_yaml(tmp), "canopen")
    dx = replay(tmp, os.path.join(DATA, "proto_dexmon.log.gz"), YAML, "dexmon")
    return dx, co


def sets(msgs):
    """The DEXTERITY of SYNC sets (not the snapshots of a silent bus), by SYNC order."""
    return [m for m in msgs["DEXMON_DEXTERITY"] if m.sync_counter > 0]


@pytest.mark.no_san
def test_canopen_replay_same_sets(runs):
    """Every SYNC set of the dexmon run has its CANopen twin: same SYNC counter, same sample
    instant but for the SYNCs the longer CANopen frames delayed (tens of us), same validity
    and invalid reasons."""
    (dx, _), (co, _) = runs
    a, b = sets(dx), sets(co)
    assert len(a) == len(b) > 10000
    dt = np.array([y.utime - x.utime for x, y in zip(a, b)])
    assert [x.sync_counter for x in a] == [y.sync_counter for y in b]
    moved = int(np.count_nonzero(dt))
    print(f"{len(a)} sets, {moved} at a SYNC moved by the frames' lengths (max {dt.max()} us)")
    assert 0 <= dt.min() and dt.max() < 200 and moved <= 30
    assert [x.valid for x in a] == [y.valid for y in b]
    assert [x.invalid_reasons for x in a] == [y.invalid_reasons for y in b]
    assert sum(x.valid for x in a) > 0.8 * len(a)


def changelog_version():
    """The package's version: debian/changelog's top entry, what dexmond is built with."""
    return re.match(r"\S+ \(([^)]+)\)", open(os.path.join(ROOT, "debian", "changelog")).readline())[1]


def status_names(msgs):
    """The (protocol, version) pairs the run's STATUS messages carried."""
    return {(s.protocol, s.version) for s in msgs["DEXMON_STATUS"]}


@pytest.mark.no_san
def test_canopen_replay_status_names_adapter(runs):
    """Every STATUS names the adapter that read the bus and dexmond's version, the one
    `dexmond --version` prints and debian/changelog holds."""
    (dx, _), (co, _) = runs
    want = changelog_version()
    assert subprocess.run([DEXMOND, "--version"], capture_output=True, text=True).stdout.split()[1] == want
    assert status_names(dx) == {("dexmon", want)} and status_names(co) == {("canopen", want)}
    assert len(co["DEXMON_STATUS"]) > 10


def compared(a, b):
    """Sets sampled alike in both runs: not at or within VELOCITY_MEMORY after a moved SYNC."""
    moved = np.array([y.utime != x.utime for x, y in zip(a, b)])
    return ~(np.convolve(moved, np.ones(VELOCITY_MEMORY + 1))[:len(moved)] > 0)


@pytest.mark.no_san
def test_canopen_replay_joint_state(runs):
    """JOINT_STATE: positions equal (the increments are the counts times G), speeds within half
    a drive increment per second, motor currents within 2.5 + 0.5 mA (outside the TPDO2 sets)."""
    (dx, _), (co, _) = runs
    a = [m for m in dx["DEXMON_JOINT_STATE"] if m.sync_counter > 0]
    b = [m for m in co["DEXMON_JOINT_STATE"] if m.sync_counter > 0]
    assert len(a) == len(b)
    ok = compared(a, b)
    assert ok.sum() > 0.9 * len(a)
    q = np.abs(np.array([x.q_rad for x in a]) - np.array([y.q_rad for y in b]))[ok]
    qd = np.abs(np.array([x.qd_rad_s for x in a]) - np.array([y.qd_rad_s for y in b]))[ok]
    motor = ok & np.array([x.sync_counter % 10 != 0 for x in a])
    i = np.abs(np.array([x.motor_current_a for x in a]) - np.array([y.motor_current_a for y in b]))[motor]
    step = np.array([2 * math.pi / (2 ** 20 * g) for g in GEAR])
    print(f"{ok.sum()}/{len(a)} sets compared; max |dq| {q.max():.3g} rad, max |dqd| {qd.max(axis=0)} rad/s "
          f"(half steps {step / 2}); {motor.sum()} sets: max |di| {i.max():.3g} A")
    assert np.all(q <= 1e-15)
    assert np.all(qd <= step / 2 * (1 + 1e-9) + 1e-15)
    assert np.all(i <= 0.003 + 1e-12)
    assert np.ptp(np.array([x.q_rad for x in a]), axis=0).min() > 0.1  # every joint moves


def eval_i_mean(js, dex):
    """`dexmon eval` at a set's inputs: its I_mean, m."""
    cmd = [DEXMON, "eval", "--config", YAML, "--json", "--pressure-mpa", repr(dex.pressure_mpa),
           "--q", ",".join(repr(math.degrees(v)) for v in js.q_rad),
           "--qd", ",".join(repr(v) for v in js.qd_rad_s), "--qdd", ",".join(repr(v) for v in js.qdd_rad_s2)]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout)["i_mean_m"]


@pytest.mark.no_san
def test_canopen_replay_dexterity(runs):
    """DEXTERITY of the sets without a new pressure PDO: the pressures equal, the oil
    temperature within half of dexmon's 0.01 degC, and I_mean is the model at each run's
    inputs (dexmon eval, at the ten sets that differ most), so it differs by what the
    quantisation of the speeds (and through them the accelerations) makes of it."""
    (dx, _), (co, _) = runs
    a, b = sets(dx), sets(co)
    ja = [m for m in dx["DEXMON_JOINT_STATE"] if m.sync_counter > 0]
    jb = [m for m in co["DEXMON_JOINT_STATE"] if m.sync_counter > 0]
    p1, p2 = np.array([x.pressure_mpa for x in a]), np.array([y.pressure_mpa for y in b])
    t1, t2 = np.array([x.oil_temperature_c for x in a]), np.array([y.oil_temperature_c for y in b])
    # the sets whose SYNC burst carried the pressure PDOs (a new value in the CANopen run)
    env = np.r_[False, (p2[1:] != p2[:-1]) | (t2[1:] != t2[:-1])]
    ok = compared(a, b) & ~env & np.array([x.valid and y.valid for x, y in zip(a, b)])
    assert ok.sum() > 0.6 * len(a)
    assert np.all(p1[ok] == p2[ok])
    t = np.abs(t1 - t2)[ok]
    assert t.max() <= 0.005 + 1e-9
    i1, i2 = np.array([x.i_mean_m for x in a]), np.array([y.i_mean_m for y in b])
    d = np.where(ok, np.abs(i1 - i2), 0)
    rel = d.max() / np.abs(i1[int(np.argmax(d))])
    print(f"{ok.sum()}/{len(a)} valid sets compared: max |dI_mean| {d.max():.3g} m "
          f"(relative {rel:.3g}), I_mean {i1[ok].min():.3f}..{i1[ok].max():.3f} m; "
          f"pressure 0..{p1.max():.1f} MPa, max |dT| {t.max():.3g} degC")
    assert rel < 1e-5  # the ratio of the speeds' steps to the speeds themselves is of this order
    for k in np.argsort(d)[-10:]:
        for js, dex in ((ja[k], a[k]), (jb[k], b[k])):
            e = eval_i_mean(js, dex)
            assert abs(e - dex.i_mean_m) <= 1e-9 * abs(dex.i_mean_m), (k, e, dex.i_mean_m)


def raised(msgs, code):
    """(instance, utime) of each raise of an alarm (its first message active), in order."""
    out, active = [], set()
    for m in msgs["DEXMON_ALARM"]:
        if m.code != code:
            continue
        if m.active and m.instance not in active:
            out.append((m.instance, m.utime))
        (active.add if m.active else active.discard)(m.instance)
    return out


DRIVE_FAULT = alarm_t.CODE_DRIVE_FAULT


@pytest.mark.no_san
def test_canopen_replay_drive_fault_emcy_node_lost(runs):
    """Joint 3's drive in FAULT 6.0..6.3 s (proto_*.scenario: its encoder fault): DRIVE_FAULT
    raised once for joint 3 at the first set whose statusword says FAULT, cleared after; the
    two EMCYs (0x7305, then the reset) said in the log, named; node 5 silent 14..18 s: NODE_LOST
    raised once for it, as in the dexmon run; no other node lost, no other drive faulted."""
    (dx, _), (co, err) = runs
    b = sets(co)
    first = next(y for y in b if not y.valid and y.invalid_reasons & dexterity_t.INVALID_ENCODER_FAULT)
    assert raised(co, DRIVE_FAULT) == [(3, first.utime)]
    last = [m for m in co["DEXMON_ALARM"] if m.code == DRIVE_FAULT][-1]
    assert not last.active
    assert raised(dx, DRIVE_FAULT) == []
    emcy = [line for line in err.splitlines() if "EMCY" in line]
    assert len(emcy) == 2, err
    assert "EMCY from joint 3: error code 0x7305 (incremental sensor 1 fault), error register 0x21" in emcy[0]
    assert "error code 0x0000 (error reset or no error)" in emcy[1]
    lost_co, lost_dx = raised(co, alarm_t.CODE_NODE_LOST), raised(dx, alarm_t.CODE_NODE_LOST)
    print(f"NODE_LOST canopen {lost_co}, dexmon {lost_dx}")
    assert [i for i, _ in lost_co] == [5] and [i for i, _ in lost_dx] == [5]
    assert abs(lost_co[0][1] - lost_dx[0][1]) <= 20000  # the alarm tick (10 ms) and the heartbeats' frames


def test_canopen_replay_bad_dcf(tmp_path):
    """A DCF the YAML names that is missing or wrong: dexmond exits 2 at start, naming the
    file (and the line of what is wrong), before it reads a frame."""
    bad = tmp_path / "j2.dcf"
    text = open(os.path.join(CO_DIR, "deepsea_drive_j2.dcf")).read()
    bad.write_text(text.replace("DefaultValue=0x60640020", "DefaultValue=0x60640028", 1))
    head = text[:text.index("[1A00sub2]")].count("\n") + 1  # the line of the object's section
    cfg = canopen_yaml(tmp_path)
    for dcf, want in ((str(tmp_path / "none.dcf"), f"{tmp_path}/none.dcf: cannot open the file"),
                      (str(bad), f"{bad}:{head}: object 0x1A00 sub 2 maps 40 bits of an object of 32 bits")):
        text_cfg = open(cfg).read().replace(f"{CO_DIR}/deepsea_drive_j2.dcf", dcf)
        path = tmp_path / "bad.yaml"
        path.write_text(text_cfg)
        p = subprocess.run([DEXMOND, "--replay", os.path.join(DATA, "proto_canopen.log.gz"), "--fast", "--exit-at-end",
                            "--config", str(path), "--lcm-url", "memq://"], capture_output=True, text=True, timeout=60)
        assert p.returncode == 2 and want in p.stderr, p.stderr
