"""`dexmon study` (the paper's section 4 oil study) end to end: ranking, Table 2, files, plots.

Independent sources: doc/MODEL.md §7's right-hand column and its statements on the synthetic and
10# oils, the paper's Tables 2 and 3 (numbers typed from the paper), `dexmon eval` for single
points (a separate code path), and the PNG format (signature, IHDR, decoded pixels).
"""
import csv
import json
import os
import struct
import subprocess
import sys

import matplotlib.image as mpimg
import numpy as np
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OUT = os.environ.get("OUT", "build/default")
DEXMON = os.path.join(ROOT, OUT, "bin", "dexmon")
OILS = "hydraulic_22,hydraulic_10,synthetic"

# doc/MODEL.md §7, the model's column (depth m, oil, I_mean m), and the paper's Table 2.
MODEL_MD_TABLE2 = [(1, "none", 0.520), (1, "hydraulic_22", 0.482), (4500, "hydraulic_22", 0.384),
                   (7000, "hydraulic_22", 0.276), (11000, "hydraulic_22", 0.122)]
PAPER_TABLE2 = [0.52, 0.48, 0.40, 0.27, 0.11]
# Paper Table 3 (cSt at 0, 45, 70, 110 MPa).
PAPER_TABLE3 = {"hydraulic_22": [157, 496, 857, 2250], "hydraulic_10": [50, 94, 135, 270],
                "synthetic": [4, 7, 11, 20]}
PNGS = ["fig8_imean_vs_pressure.png", "fig8_imean_vs_depth.png", "fig6_imean_vs_viscosity.png",
        "fig5_ellipsoids.png"]


def run(*args, **kw):
    env = dict(os.environ, DEXMON_PYTHON=sys.executable)
    return subprocess.run([DEXMON, *args], cwd=ROOT, env=env, capture_output=True, text=True, **kw)


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    assert os.path.exists(DEXMON), f"{DEXMON} not built"
    out = tmp_path_factory.mktemp("study")
    p = run("study", "--oils", OILS, "--pressure", "0:115:5", "--out", str(out), timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr
    with open(out / "study.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    with open(out / "summary.json") as f:
        summary = json.load(f)
    return {"out": out, "stdout": p.stdout, "rows": rows, "summary": summary}


def grid(study, oil):
    return [(float(r["pressure_mpa"]), float(r["i_mean_m"]), float(r["nu_cst"]))
            for r in study["rows"] if r["oil"] == oil]


def test_study_ranks_synthetic_first(study):
    assert study["summary"]["ranking"] == ["synthetic", "hydraulic_10", "hydraulic_22"]
    assert "Recommended oil: synthetic" in study["stdout"]
    with open(study["out"] / "ranking.csv", newline="") as f:
        rank = {r["oil"]: r for r in csv.DictReader(f)}
    # The reasons are numbers computed from the grid: recompute the mean and the 110-MPa value.
    for oil in OILS.split(","):
        g = grid(study, oil)
        assert float(rank[oil]["mean_i_m"]) == pytest.approx(np.mean([i for _, i, _ in g]), abs=1e-9)
        assert float(rank[oil]["ref_i_m"]) == pytest.approx(dict((p, i) for p, i, _ in g)[110.0], abs=1e-9)
    assert float(rank["synthetic"]["ref_i_m"]) > float(rank["hydraulic_10"]["ref_i_m"]) > \
        float(rank["hydraulic_22"]["ref_i_m"])


def test_study_grid_covers_range(study):
    for oil in OILS.split(","):
        assert [p for p, _, _ in grid(study, oil)] == [5.0 * k for k in range(24)]
    for r in study["rows"]:
        assert float(r["depth_m"]) == pytest.approx(float(r["pressure_mpa"]) / 0.01)


def test_study_viscosity_at_table3_knots(study):
    for oil, nus in PAPER_TABLE3.items():
        by_p = {p: nu for p, _, nu in grid(study, oil)}
        for p, nu in zip([0.0, 45.0, 70.0, 110.0], nus):
            assert by_p[p] == pytest.approx(nu, rel=1e-9), (oil, p)


def test_study_model_md_statements(study):
    # doc/MODEL.md §7: synthetic stays within 0.52-0.53 m over 0-115 MPa; 10# falls to about 0.44 m.
    syn = [i for _, i, _ in grid(study, "synthetic")]
    assert 0.52 <= min(syn) and max(syn) <= 0.53
    h10 = grid(study, "hydraulic_10")
    assert h10[-1][1] == pytest.approx(0.44, abs=0.005)


def test_study_table2_within_model_md(study):
    t2 = study["summary"]["table2"]
    assert len(t2) == 5
    for row, (depth, oil, model_m), paper in zip(t2, MODEL_MD_TABLE2, PAPER_TABLE2):
        assert row["depth_m"] == depth and row["oil"] == oil
        assert row["paper_m"] == pytest.approx(paper, abs=1e-12)
        assert abs(row["dexmon_m"] - model_m) <= 0.001, row


def test_study_prints_table2_comparison(study):
    lines = study["stdout"].splitlines()
    k = next(i for i, l in enumerate(lines) if l.startswith("Table 2 (Bai et al. 2022) against dexmon"))
    assert lines[k + 1].split() == ["depth_m", "oil", "p_MPa", "paper_m", "dexmon_m", "error_m"]
    for line, (depth, oil, model_m), paper in zip(lines[k + 2:k + 7], MODEL_MD_TABLE2, PAPER_TABLE2):
        d, o, p_mpa, pap, dex, err = line.split()
        assert (float(d), o) == (depth, oil)
        assert float(p_mpa) == pytest.approx(depth * 0.01)
        assert float(pap) == pytest.approx(paper)
        assert abs(float(dex) - model_m) <= 0.001 + 5e-5   # printed to 4 decimals
        assert float(err) == pytest.approx(float(dex) - paper, abs=1e-4)
    rmse = float(lines[k + 7].split()[1])
    assert rmse == pytest.approx(np.sqrt(np.mean((np.array([m for *_, m in MODEL_MD_TABLE2]) -
                                                  np.array(PAPER_TABLE2)) ** 2)), abs=0.001)


def test_study_points_match_dexmon_eval(study):
    # Same numbers through the other command (q_typ at rest), at a knot and between knots.
    for oil, p in [("synthetic", 110.0), ("hydraulic_10", 35.0), ("hydraulic_22", 70.0)]:
        e = run("eval", "--q", "0,30,-30,0,45,0", "--pressure-mpa", str(p), "--oil", oil, "--json")
        assert e.returncode == 0, e.stderr
        want = json.loads(e.stdout)["i_mean_m"]
        got = dict((pp, i) for pp, i, _ in grid(study, oil))[p]
        assert got == pytest.approx(want, rel=1e-8), (oil, p)


def sweep_rows(study):
    with open(study["out"] / "viscosity_sweep.csv", newline="") as f:
        return [(float(r["nu_cst"]), float(r["mu_pa_s"]), float(r["i_mean_m"])) for r in csv.DictReader(f)]


def eval_json(*args):
    e = run("eval", "--q", "0,30,-30,0,45,0", "--json", *args)
    assert e.returncode == 0, e.stderr
    return json.loads(e.stdout)


def test_study_sweep_is_dexmon_eval_at_three_viscosities(study):
    """Fig. 6's sweep at a constant viscosity nu is `dexmon eval` of the config's oil at 0 MPa
    with its viscosity scaled to nu (--viscosity-factor nu / nu(0 MPa)): the same nu, mu and
    I_mean, and I_mean falls from the lowest of the three to the highest."""
    rows = sweep_rows(study)
    assert [nu for nu, _, _ in rows] == pytest.approx(np.geomspace(1, 3000, 41), rel=1e-9)
    nu0 = eval_json("--pressure-mpa", "0")["nu_cst"]
    picked = [min(rows, key=lambda r: abs(r[0] - want)) for want in (100, 500, 2000)]
    got = []
    for nu, mu, i_mean in picked:
        e = eval_json("--pressure-mpa", "0", "--viscosity-factor", repr(nu / nu0))
        assert e["nu_cst"] == pytest.approx(nu, rel=1e-9)
        assert e["mu_pa_s"] == pytest.approx(mu, rel=1e-9)
        assert e["i_mean_m"] == pytest.approx(i_mean, rel=1e-8), nu
        got.append(e["i_mean_m"])
    assert got[0] > got[1] > got[2], got


def test_study_sweep_falls_with_viscosity(study):
    """The sweep is no flat line: mu = rho nu at the oil's density, and from the oil's own
    surface viscosity up I_mean falls strictly, from above 90 % of the dry value to below a fifth of it."""
    rows = sweep_rows(study)
    at0 = eval_json("--pressure-mpa", "0")
    rho = at0["mu_pa_s"] / at0["nu_cst"] * 1e6
    for nu, mu, _ in rows:
        assert mu == pytest.approx(rho * nu * 1e-6, rel=1e-9)
    dry = eval_json("--oil", "none")["i_mean_m"]
    oily = [(nu, i) for nu, _, i in rows if nu >= at0["nu_cst"]]
    assert len(oily) >= 10
    assert all(a[1] > b[1] for a, b in zip(oily, oily[1:])), oily
    assert oily[0][1] > 0.9 * dry and rows[-1][2] < 0.2 * dry, (dry, oily[0], rows[-1])


def png_size(path):
    with open(path, "rb") as f:
        head = f.read(33)
    assert head[:8] == b"\x89PNG\r\n\x1a\n", f"{path}: not a PNG"
    assert head[12:16] == b"IHDR"
    return struct.unpack(">II", head[16:24])


@pytest.mark.parametrize("name", PNGS)
def test_study_writes_png(study, name):
    path = study["out"] / name
    assert path.exists(), f"{name} missing"
    assert os.path.getsize(path) > 20_000, f"{name}: {os.path.getsize(path)} bytes, too small for a plot"
    w, h = png_size(path)
    assert 600 <= w <= 3000 and 400 <= h <= 2000, (w, h)
    img = mpimg.imread(path)
    assert img.shape[:2] == (h, w)
    rgb = img[..., :3]
    # Not blank: a real plot has dark ink (axes, text) and several colours.
    assert (rgb.mean(axis=2) < 0.3).mean() > 0.002
    assert len(np.unique((rgb.reshape(-1, 3) * 15).round(), axis=0)) > 20


def test_study_ellipsoids_are_table2_cases(study):
    with open(study["out"] / "ellipsoids.json") as f:
        ells = json.load(f)
    assert [(e["depth_m"], e["oil"]) for e in ells] == [(d, o) for d, o, _ in MODEL_MD_TABLE2]
    for e, (_, _, model_m) in zip(ells, MODEL_MD_TABLE2):
        assert abs(e["i_mean_m"] - model_m) <= 0.001
        assert e["i_mean_m"] == pytest.approx(np.mean(e["dis_m"]), rel=1e-9)
        E = np.array(e["axis_dirs"])
        assert np.allclose(E @ E.T, np.eye(3), atol=1e-9)


@pytest.mark.parametrize("args,needle", [
    (["--oils", "hydraulic_22,castor"], "unknown oil 'castor'"),
    (["--pressure", "0:115"], "--pressure"),
    (["--pressure", "50:10:5"], "--pressure"),
    (["--postures", "1/2/3"], "--postures"),
    (["--bogus"], "unknown option"),
    (["--paper-table", "/dev/zero"], "/dev/zero: is a character device, not a regular file (a CSV table"),
    (["--paper-table", "/tmp"], "/tmp: is a directory"),
])
def test_study_rejects_bad_options(tmp_path, args, needle):
    p = run("study", "--no-plot", "--out", str(tmp_path), *args)
    assert p.returncode == 2
    assert needle in p.stderr, p.stderr
