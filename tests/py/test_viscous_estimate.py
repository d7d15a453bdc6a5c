"""The measured viscous drag (doc/MODEL.md §9) against the simulator's own truth: dexmond replays
the oil recordings (tests/data/oil_*.log.gz, `--replay --fast` into LCM's file provider) and
its ACTUATOR estimates, alarms and DEXTERITY are checked against what each recording's
.expected says the plant did (viscosity factor and its step, seal friction) and against
`dexmon eval --viscosity-factor`; `dexmon calibrate` against the same truth."""
import json
import math
import os
import re
import subprocess
import sys

import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from test_dexmond_replay import DATA, DEXMON, EPOCH_US, ROOT, run_replay  # noqa: E402

CONFIG = os.path.join(ROOT, "host", "config", "deepsea_arm.yaml")
OIL = "OIL_VISCOSITY_DEVIATION"
SEAL = "SEAL_FRICTION_HIGH"


def truth(name):
    """The plant line and the factor steps of a recording's .expected."""
    plant, steps = {}, []
    for line in open(os.path.join(DATA, f"{name}.expected")):
        f = line.split()
        kv = dict(x.split("=", 1) for x in f[1:] if "=" in x)
        if f and f[0] == "plant":
            plant = kv
        elif f and f[0] == "viscosity_factor":
            steps.append((float(kv["t_s"]), float(kv["factor"])))
    return plant, steps


def plateaus(name):
    """[(p_mpa, t_from_s, t_to_s)] of the scenario's held pressures: two equal breakpoints,
    and the last one held to the end."""
    text = open(os.path.join(DATA, f"{name}.scenario")).read()
    pts = [tuple(map(float, m.groups())) for m in re.finditer(r"^pressure (\S+) (\S+)", text, re.M)]
    end = float(re.search(r"^duration_s (\S+)", text, re.M).group(1))
    held = [(p0, t0, t1) for (t0, p0), (t1, p1) in zip(pts, pts[1:]) if p0 == p1]
    return held + [(pts[-1][1], pts[-1][0], end)]


def t_s(m):
    return (m.utime - EPOCH_US) * 1e-6


@pytest.fixture(scope="module")
def replays(tmp_path_factory):
    d = tmp_path_factory.mktemp("oil")
    return {n: run_replay(d, os.path.join(DATA, f"{n}.log.gz"), "--fast", name=n)[0]
            for n in ("oil_nominal", "oil_cold", "oil_seal_j2")}


def actuators(msgs):
    return [m for c, m in msgs if c == "DEXMON_ACTUATOR"]


def raised(msgs, name):
    """The changes of alarm `name` to UNACKED (its repeats with each STATUS keep their seq)."""
    seen, out = set(), []
    for c, m in msgs:
        if c == "DEXMON_ALARM" and m.name == name and m.state == 1 and m.seq not in seen:
            seen.add(m.seq)
            out.append(m)
    return out


@pytest.mark.parametrize("name,factor", [("oil_nominal", 1.0), ("oil_cold", 1.4)])
def test_viscous_estimate_ratio_per_plateau(replays, name, factor):
    """At the end of each plateau's motion the confident pooled ratio is within 5 % of the
    plant's factor (the oil 1.4x the table: cold oil; 1.0 nominal)."""
    plant, _ = truth(name)
    assert float(plant["viscosity_factor"]) == factor
    act = actuators(replays[name])
    for p, a, b in plateaus(name):
        last = [m for m in act if a < t_s(m) <= b]
        assert last, (name, p)
        m = last[-1]
        print(f"{name} {p:g} MPa: ratio {m.viscosity_ratio:.4f} +- {m.viscosity_ratio_se:.4f} at {t_s(m):.1f} s")
        assert m.confident and abs(m.viscosity_ratio / factor - 1) <= 0.05, (p, m.viscosity_ratio)


def test_viscous_estimate_alarms_as_the_plant_implies(replays):
    """The nominal oil raises neither new alarm; the cold oil OIL_VISCOSITY_DEVIATION (not
    SEAL_FRICTION_HIGH); doubled seal friction on joint 2 SEAL_FRICTION_HIGH #2 only, with
    joint 2's estimate within 10 % of the plant's 10 N m."""
    nominal, cold, seal = replays["oil_nominal"], replays["oil_cold"], replays["oil_seal_j2"]
    assert not raised(nominal, OIL) and not raised(nominal, SEAL)
    assert raised(cold, OIL) and not raised(cold, SEAL)
    assert not raised(seal, OIL)
    assert [m.instance for m in raised(seal, SEAL)] == [2]
    plant, _ = truth("oil_seal_j2")
    f2 = float(plant["seal_friction_nm"].split(",")[1])
    last = actuators(seal)[-1]
    assert f2 == 10 and abs(last.seal_friction_nm[1] / f2 - 1) <= 0.10, last.seal_friction_nm[1]


def eval_i_mean(js, pressure_mpa, factor):
    q = ",".join(f"{math.degrees(x):.17g}" for x in js.q_rad)
    qd = ",".join(f"{x:.17g}" for x in js.qd_rad_s)
    qdd = ",".join(f"{x:.17g}" for x in js.qdd_rad_s2)
    out = subprocess.run([DEXMON, "eval", "--json", "--q", q, "--qd", qd, "--qdd", qdd, "--pressure-mpa",
                          repr(pressure_mpa), "--viscosity-factor", repr(factor)],
                         capture_output=True, text=True, check=True).stdout
    return json.loads(out)["i_mean_m"]


def test_viscous_estimate_contamination_measured(tmp_path):
    """The dive whose oil turns 1.8x the table at 70 MPa: the alarm within 20 s of the step;
    with viscosity_source: measured every DEXTERITY says whose viscosity it used, its I_mean
    equals dexmon eval with the published ratio (1e-9) and, once the estimate is confident
    again after the step (it drops its confidence when it sees the change), eval
    --viscosity-factor 1.8 within 1 % for at least 95 % of the sets (the rest: states
    near an exhausted torque bound, where I_mean moves several % for 0.1 % of viscosity); the
    table-based I_mean beside it equals eval with factor 1."""
    _, steps = truth("oil_contamination")
    assert len(steps) == 1 and steps[0][1] == 1.8
    t_step = steps[0][0]
    cfg = tmp_path / "measured.yaml"
    text = open(CONFIG).read().replace("viscosity_source: table ", "viscosity_source: measured ")
    text = re.sub(r"^urdf: .*$", "urdf: " + os.path.join(ROOT, "host", "config", "deepsea_arm.urdf"), text, flags=re.M)
    cfg.write_text(text)
    msgs, _ = run_replay(tmp_path, os.path.join(DATA, "oil_contamination.log.gz"), "--fast", "--config", str(cfg))
    up = raised(msgs, OIL)
    assert up and 0 < t_s(up[0]) - t_step <= 20, [t_s(m) for m in up]
    print(f"{OIL} raised {t_s(up[0]) - t_step:.1f} s after the step")
    js = {m.utime: m for c, m in msgs if c == "DEXMON_JOINT_STATE"}
    dex = [m for c, m in msgs if c == "DEXMON_DEXTERITY" and m.valid and t_s(m) > t_step]
    lost = next(i for i, m in enumerate(dex) if not m.viscosity_confident)
    print(f"the estimate unconfident {t_s(dex[lost]) - t_step:.2f} s after the step")
    measured = [m for m in dex[lost:] if m.viscosity_source == 1]
    assert measured and all(m.viscosity_confident for m in measured)
    near, worst, sample = 0, 0.0, measured[::100]
    for m in sample:
        j = js[m.utime]
        assert abs(m.i_mean_m / eval_i_mean(j, m.pressure_mpa, m.viscosity_ratio) - 1) < 1e-9
        rel = abs(m.i_mean_m / eval_i_mean(j, m.pressure_mpa, 1.8) - 1)
        near += rel <= 0.01
        worst = max(worst, rel)
    print(f"measured oil in use from {t_s(measured[0]) - t_step:.1f} s after the step: {near} of {len(sample)} "
          f"checked sets within 1 % of eval --viscosity-factor 1.8, the worst {100 * worst:.2f} %")
    assert near >= 0.95 * len(sample)
    for m in dex[::2000]:
        assert abs(m.i_mean_table_m / eval_i_mean(js[m.utime], m.pressure_mpa, 1.0) - 1) < 1e-9


def calibrate(tmp_path, name):
    out = tmp_path / name
    p = subprocess.run([DEXMON, "calibrate", os.path.join(DATA, f"{name}.log.gz"), "--out", str(out), "--no-plot"],
                       cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr
    print(p.stdout)
    fit = {}
    for line in open(out / "calibration.yaml"):
        m = re.match(r"^(\w+): \[(.*)\]", line)
        if m:
            fit[m.group(1)] = [float(x) for x in m.group(2).split(",")]
    return fit


def test_viscous_estimate_calibrate_recovers_the_plant(tmp_path):
    """dexmon calibrate on the nominal run: c_v within 3 % of the plant's 0.12 on every joint,
    f_c within 3 % on joints 1-5 and 6 % on joint 6 (whose seal friction is 0.5 % of its motor
    torque at speed); on the seal run, joint 2's friction doubled (10 N m within 3 %), the
    others as configured."""
    plant, _ = truth("oil_nominal")
    f_true = [float(x) for x in plant["seal_friction_nm"].split(",")]
    fit = calibrate(tmp_path, "oil_nominal")
    for j in range(6):
        assert abs(fit["c_v_m3"][j] / 0.12 - 1) <= 0.03, (j + 1, fit["c_v_m3"][j])
        assert abs(fit["coulomb_nm"][j] / f_true[j] - 1) <= (0.03 if j < 5 else 0.06), (j + 1, fit["coulomb_nm"][j])
    seal = calibrate(tmp_path, "oil_seal_j2")["coulomb_nm"]
    assert abs(seal[1] / 10 - 1) <= 0.03 and all(abs(seal[j] / f_true[j] - 1) <= 0.06 for j in (0, 2, 3, 4, 5))
