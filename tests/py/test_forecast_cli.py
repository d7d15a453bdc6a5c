"""The forecast module through `dexmon eval --forecast / --suggest`, against `dexmon eval` itself
as the independent source: the crossing pressure against a scan of `dexmon eval --json` over
pressure (a 5 MPa grid, then bisection), the gradient against central differences of
`dexmon eval`, the suggested postures evaluated again, checked against the URDF limits
(paper Table 1), the step bound and, with the tool fixed, the tool point."""
import json
import math
import os
import re
import subprocess
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OUT = os.environ.get("OUT", "build/default")
DEXMON = os.path.join(ROOT, OUT, "bin", "dexmon")
YAML = os.path.join(ROOT, "host", "config", "deepsea_arm.yaml")
# paper Table 1 (doc/paper/table1_dh.csv), degrees
Q_MIN = np.array([-30, -30, -90, -90, 0, -180], float)
Q_MAX = np.array([90, 90, 30, 90, 90, 180], float)
POOL = ThreadPoolExecutor(max_workers=4)


def run(*args):
    r = subprocess.run([DEXMON, "eval", "--config", YAML] + list(args), capture_output=True, text=True, timeout=120)
    return r


def evaluate(q_deg, p_mpa, *extra):
    r = run("--json", "--q", ",".join(repr(float(v)) for v in q_deg), "--pressure-mpa", repr(float(p_mpa)), *extra)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


def i_mean(q_deg, p_mpa):
    return evaluate(q_deg, p_mpa)["i_mean_m"]


def random_states(seed, n):
    rng = np.random.default_rng(seed)
    q = Q_MIN + 1 + (Q_MAX - Q_MIN - 2) * rng.random((n, 6))
    return [(q[i], float(rng.uniform(0, 110))) for i in range(n)]


CROSSING_STATES = random_states(2801, 20)
GRADIENT_STATES = random_states(2802, 20)


def scan_crossing(q, threshold, p_max, tol):
    """The first pressure in [0, p_max] with I_mean <= threshold: 5 MPa grid, then bisection."""
    grid = list(np.arange(0, p_max, 5.0)) + [p_max]
    values = list(POOL.map(lambda p: i_mean(q, p), grid))
    for k, v in enumerate(values):
        if v <= threshold:
            if k == 0:
                return 0.0
            lo, hi = grid[k - 1], grid[k]
            while hi - lo > tol:
                mid = 0.5 * (lo + hi)
                lo, hi = (lo, mid) if i_mean(q, mid) <= threshold else (mid, hi)
            return hi
    return None


@pytest.mark.parametrize("k", range(len(CROSSING_STATES)))
def test_forecast_crossing_matches_eval_scan(k):
    q, _ = CROSSING_STATES[k]
    top, bottom = POOL.map(lambda p: i_mean(q, p), [0.0, 110.0])
    # a threshold between the posture's I_mean at the surface and at 11000 m
    threshold = bottom + (top - bottom) * (0.2 + 0.6 * ((k * 7) % 10) / 10)
    f = evaluate(q, 0, "--forecast", repr(threshold))["forecast"]
    c = f["crossings"][0]
    expected = scan_crossing(q, threshold, f["p_max_mpa"], f["tol_mpa"])
    assert c["found"] and expected is not None
    assert abs(c["pressure_mpa"] - expected) <= f["tol_mpa"] * (1 + 1e-9), (c, expected)
    assert c["depth_m"] == pytest.approx(c["pressure_mpa"] / 0.01, rel=1e-12)
    assert c["i_mean_m"] == pytest.approx(i_mean(q, c["pressure_mpa"]), rel=1e-12, abs=0)


def yaml_levels():
    text = open(YAML).read()
    block = text[text.index("  DEXTERITY_LOW:"):]
    return (float(re.search(r"warning_m:\s*([0-9.]+)", block).group(1)),
            float(re.search(r"critical_m:\s*([0-9.]+)", block).group(1)))


@pytest.mark.parametrize("p_now", [0.0, 40.0, 80.0])
def test_forecast_alarm_levels_from_yaml(p_now):
    q = [0, 30, -30, 0, 45, 0]
    f = evaluate(q, p_now, "--forecast", "alarm")["forecast"]
    warning, critical = yaml_levels()
    assert [(c["level"], c["threshold_m"]) for c in f["crossings"]] == [("warning", warning), ("critical", critical)]
    for c in f["crossings"]:
        if c["below_at_start"]:
            assert c["pressure_mpa"] == p_now and i_mean(q, p_now) <= c["threshold_m"]
        else:
            assert c["pressure_mpa"] > p_now
            assert i_mean(q, c["pressure_mpa"]) <= c["threshold_m"] < i_mean(q, c["pressure_mpa"] - f["tol_mpa"])


@pytest.mark.parametrize("k", range(len(GRADIENT_STATES)))
def test_forecast_gradient_matches_eval(k):
    q, p = GRADIENT_STATES[k]
    g = np.array(evaluate(q, p, "--suggest")["suggest"]["grad_i_mean_m_rad"])
    h_deg = 1e-3
    shifted = []
    for j in range(6):
        for s in (1, -1):
            x = np.array(q, float)
            x[j] += s * h_deg
            shifted.append(x)
    values = list(POOL.map(lambda x: i_mean(x, p), shifted))
    ref = np.array([(values[2 * j] - values[2 * j + 1]) / (2 * math.radians(h_deg)) for j in range(6)])
    assert np.max(np.abs(ref)) > 1e-3
    assert np.max(np.abs(g - ref)) <= 1e-4 * np.max(np.abs(ref)), (g, ref)


@pytest.mark.parametrize("k", range(len(GRADIENT_STATES)))
def test_forecast_suggestion_matches_eval(k):
    q, p = GRADIENT_STATES[k]
    s = evaluate(q, p, "--suggest")["suggest"]
    now = evaluate(q, p)
    bound = s["step_bound_deg"]
    for name in ("free", "tool_fixed"):
        x = s[name]
        at = evaluate(x["q_deg"], p)
        assert x["i_mean_now_m"] == pytest.approx(now["i_mean_m"], rel=1e-12, abs=0)
        assert x["i_mean_m"] == pytest.approx(at["i_mean_m"], rel=1e-12, abs=0)
        assert at["i_mean_m"] >= now["i_mean_m"] * (1 - 1e-12)
        assert at["out_of_limits"] == []
        qs = np.array(x["q_deg"])
        assert np.all(qs >= Q_MIN - 1e-9) and np.all(qs <= Q_MAX + 1e-9)
        assert np.all(np.abs(qs - np.array(q)) <= bound + 1e-9)
        moved = np.linalg.norm(np.array(at["tool_pos_m"]) - np.array(now["tool_pos_m"]))
        assert moved == pytest.approx(x["tool_moved_m"], abs=1e-9)
        if name == "tool_fixed":
            assert moved < 1e-3


@pytest.mark.parametrize("args,part", [
    (["--forecast", "1,2,3,4,5"], "--forecast: more than 4 thresholds"),
    (["--forecast", "0.3,x"], "--forecast: 'x' is not a finite number"),
    (["--forecast", "11"], "--forecast: '11' is outside [0, 10] m"),
    (["--p-max-mpa", "300"], "--p-max-mpa: '300' is outside [0, 200] MPa"),
    (["--step-bound-deg", "0"], "--step-bound-deg: '0' is outside [0.01, 180] deg"),
])
def test_forecast_bad_options_exit_2(args, part):
    r = run(*args)
    assert r.returncode == 2 and r.stdout == ""
    assert part in r.stderr, r.stderr
