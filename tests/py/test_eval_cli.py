"""`dexmon eval` end to end: exit status 2 and one message for every broken configuration,
the JSON shape documented in host/README.md, and its numbers against an independent numpy
implementation of doc/MODEL.md written from paper Table 1 and doc/MODEL.md's constants."""
import glob
import json
import math
import os
import re
import subprocess

import numpy as np
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OUT = os.environ.get("OUT", "build/default")
DEXMON = os.path.join(ROOT, OUT, "bin", "dexmon")
YAML = os.path.join(ROOT, "host", "config", "deepsea_arm.yaml")
BAD = sorted(glob.glob(os.path.join(ROOT, "tests", "data", "config_bad", "*.yaml")))


def run(*args, config=YAML):
    cmd = [DEXMON, "eval"] + (["--config", config] if config else []) + list(args)
    return subprocess.run(cmd, capture_output=True, text=True, timeout=60)


def evaluate(q_deg, p_mpa, oil, qd=None):
    args = ["--json", "--q", ",".join(repr(float(v)) for v in q_deg), "--pressure-mpa", repr(p_mpa), "--oil", oil]
    if qd is not None:
        args += ["--qd", ",".join(repr(float(v)) for v in qd)]
    r = run(*args)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


# ---- errors -------------------------------------------------------------------------------

@pytest.mark.parametrize("path", BAD, ids=[os.path.basename(p) for p in BAD])
def test_eval_cli_bad_config_exits_2(path):
    r = run("--q", "0,30,-30,0,45,0", config=path)
    assert r.returncode == 2
    assert r.stdout == ""
    lines = r.stderr.strip().split("\n")
    assert len(lines) == 1, r.stderr
    # names the broken file: the YAML itself, or the URDF it points to
    named = os.path.basename(path)
    if named.startswith("urdf_"):
        named = named[len("urdf_"):-len(".yaml")] + ".urdf"
    assert named in lines[0], lines[0]
    assert re.search(r"\.(yaml|urdf)(:\d+)?: ", lines[0]), lines[0]


def test_eval_cli_bad_config_count():
    assert len(BAD) >= 25  # 21 broken YAML + 7 broken URDF behind a YAML


@pytest.mark.parametrize("args,part", [
    (["--q", "1,2,3"], "--q: expected 6 comma-separated values, got 3"),
    (["--q", "1,2,3,4,5,x"], "--q: 'x' is not a finite number"),
    (["--pressure-mpa"], "--pressure-mpa: needs a value"),
    (["--oil", "castor"], "--oil: 'castor' is not one of the oils"),
    (["--speed-mode", "fast"], "--speed-mode: 'fast' is not limit or measured"),
    (["--frobnicate"], "--frobnicate: unknown option"),
])
def test_eval_cli_bad_option_exits_2(args, part):
    r = run(*args)
    assert r.returncode == 2
    assert part in r.stderr and r.stderr.count("\n") == 1, r.stderr


# ---- output -------------------------------------------------------------------------------

SHAPES = {"tool_pos_m": (3,), "M": (6, 6), "J_v": (3, 6), "Jdot_qd_m_s2": (3,), "nqd_nm": (6,),
          "g_nm": (6,), "O_nm": (6,), "W_R_nm": (6,), "W_M_nm": (6,), "W_nm": (6,), "f_nm": (6,),
          "tau_v_nm": (6,), "tau_vref_nm": (6,), "qd_lim_rad_s": (6,), "qd_ref_rad_s": (6,),
          "tau_mod_nm": (6,), "tau_mod_dry_nm": (6,), "axes_m_s2": (3,), "axis_dirs": (3, 3),
          "centre_m_s2": (3,), "v_max_m_s": (3,), "dis_m": (3,)}
SCALARS = ["nu_cst", "mu_pa_s", "i_mean_m", "manipulability_m3", "condition_number", "depth_m"]


def test_eval_cli_json_shape():
    r = run("--json", "--q", "0,30,-30,0,45,0", "--qd", "0.1,0,0,0,0,0", "--pressure-mpa", "45")
    assert r.returncode == 0, r.stderr
    j = json.loads(r.stdout)
    for k, shape in SHAPES.items():
        assert np.array(j[k]).shape == shape, k
    for k in SCALARS:
        assert isinstance(j[k], (int, float)) and not isinstance(j[k], bool), k
    assert j["input"]["oil"] == "hydraulic_22" and j["input"]["pressure_mpa"] == 45
    assert j["out_of_limits"] == [] and j["warnings"] == []
    assert j["depth_m"] == pytest.approx(4500)
    # 17 significant digits: the text round-trips to the same double
    m = re.search(r'"i_mean_m":([-0-9.eE+]+)', r.stdout).group(1)
    assert len(re.sub(r"[^0-9]", "", m.split("e")[0]).lstrip("0")) >= 15
    # axis_dirs row i is e_i: unit, orthogonal
    E = np.array(j["axis_dirs"])
    assert np.allclose(E @ E.T, np.eye(3), atol=1e-12)


def test_eval_cli_out_of_limits_reported_not_clamped():
    j = evaluate([100, 30, -30, 0, -10, 0], 10, "hydraulic_22")
    assert j["out_of_limits"] == [1, 5]
    assert len(j["warnings"]) == 2 and "joint 1" in j["warnings"][0] and "not clamped" in j["warnings"][0]
    assert j["input"]["q_deg"][0] == 100
    assert math.isfinite(j["i_mean_m"])


def test_eval_cli_pressure_outside_table_warns():
    j = evaluate([0, 30, -30, 0, 45, 0], 115, "hydraulic_22")
    assert any("extrapolated" in w for w in j["warnings"])
    assert j["nu_cst"] == pytest.approx(2250 * (2250 / 857) ** (5 / 40), rel=1e-12)


def test_eval_cli_text_output_has_units():
    r = run("--q", "0,30,-30,0,45,0", "--pressure-mpa", "110")
    assert r.returncode == 0
    for label in ["tool_pos_m", "M_kg_m2", "J_v_m_rad", "g_nm", "O_buoyancy_nm", "W_R_drag_nm",
                  "W_M_added_mass_nm", "nu_cst", "mu_pa_s", "tau_V_motor_nm", "tau_Vref_motor_nm",
                  "qd_lim_rad_s", "tau_mod_nm", "a_max_m_s2", "v_max_m_s", "Dis_m", "I_mean_m",
                  "manipulability_m3", "condition_number", "depth_m"]:
        assert re.search(r"^" + re.escape(label), r.stdout, re.M), label
    assert re.search(r"^I_mean_m\s+0\.1217", r.stdout, re.M)


@pytest.mark.parametrize("oil,p,want", [("none", 0.01, 0.520), ("hydraulic_22", 0.01, 0.482),
                                        ("hydraulic_22", 45, 0.384), ("hydraulic_22", 70, 0.276),
                                        ("hydraulic_22", 110, 0.122)])
def test_eval_cli_table2(oil, p, want):
    assert abs(evaluate([0, 30, -30, 0, 45, 0], p, oil)["i_mean_m"] - want) <= 0.001


# ---- an independent implementation of doc/MODEL.md (numpy, at rest) -----------------------------

DH_D = [0, 0.1382, 0, 0.4426, 0, 0.2396]            # paper Table 1, m
DH_ALPHA = np.radians([90, 0, 90, -90, 90, 0])
DH_A = [0.1304, 0.6418, 0.2202, 0.0215, -0.0481, 0]
MASS = [14, 18, 10, 11, 6, 6]                          # doc/MODEL.md §2
RADIUS = [0.080, 0.070, 0.065, 0.060, 0.055, 0.050]
VOLUME = [4.0e-3, 9.0e-3, 4.0e-3, 4.5e-3, 1.5e-3, 2.0e-3]
RATIO = np.array([160, 160, 160, 100, 100, 100.])      # doc/MODEL.md §5
TMAX = np.array([3, 6, 4, 1.5, 1.5, 0.8])
QRATED = np.array([0.37, 0.37, 0.37, 0.55, 0.55, 0.70])
OILS = {"hydraulic_22": (870, [157, 496, 857, 2250]), "hydraulic_10": (860, [50, 94, 135, 270]),
        "synthetic": (820, [4, 7, 11, 20])}
P_KNOTS = [0, 45, 70, 110.]


def rot(axis, t):
    c, s = math.cos(t), math.sin(t)
    if axis == "z":
        return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.]])
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def frames(q):
    R, p, out = np.eye(3), np.zeros(3), []
    for i in range(6):
        R = R @ rot("z", q[i])
        out.append((R.copy(), p.copy()))
        p = p + R @ np.array([DH_A[i], 0, DH_D[i]])
        R = R @ rot("x", DH_ALPHA[i])
    return out, p


def point_jacobian(fr, i, x):
    J = np.zeros((3, 6))
    for j in range(i + 1):
        J[:, j] = np.cross(fr[j][0][:, 2], x - fr[j][1])
    return J


def reference(q, p_mpa, oil):
    fr, tool = frames(q)
    M, O = np.zeros((6, 6)), np.zeros(6)
    for i in range(6):
        seg = np.array([DH_A[i], 0, DH_D[i]])
        l = np.linalg.norm(seg)
        u = seg / l
        Ic = MASS[i] * (3 * RADIUS[i] ** 2 + l * l) / 12 * (np.eye(3) - np.outer(u, u)) + \
            MASS[i] * RADIUS[i] ** 2 / 2 * np.outer(u, u)
        R, o = fr[i]
        c = o + R @ seg / 2
        Jv = point_jacobian(fr, i, c)
        Jw = np.zeros((3, 6))
        for j in range(i + 1):
            Jw[:, j] = fr[j][0][:, 2]
        M += MASS[i] * Jv.T @ Jv + Jw.T @ R @ Ic @ R.T @ Jw
        O += Jv.T @ np.array([0, 0, -1025 * VOLUME[i] * 9.81])
    J = point_jacobian(fr, 5, tool)
    if oil == "none":
        mu = 0.0
    else:
        rho, nu = OILS[oil]
        ln = np.log(nu)
        pc = max(p_mpa, 0)
        k = min(int(np.searchsorted(P_KNOTS, pc, side="right")) - 1, 2)
        mu = rho * math.exp(ln[k] + (ln[k + 1] - ln[k]) * (pc - P_KNOTS[k]) / (P_KNOTS[k + 1] - P_KNOTS[k])) * 1e-6
    b = 0.12 * mu
    w0 = 1.15 * RATIO * QRATED
    qlim = np.minimum(QRATED, TMAX / (TMAX / w0 + b) / RATIO)
    tmod = np.maximum(0, (TMAX - b * RATIO * qlim) * RATIO * 0.75 - np.abs(O))
    K = J @ np.linalg.solve(M, np.diag(tmod))
    lam, E = np.linalg.eigh(K @ K.T)
    axes = np.sqrt(np.maximum(lam, 0))
    vmax = np.abs(E.T @ J) @ qlim
    dis = np.where(axes > vmax, vmax ** 2 / (2 * axes) + (1 - vmax / axes) * vmax, axes / 2)
    return dict(i_mean=dis.mean(), axes=axes, vmax=vmax, dis=dis, tmod=tmod, qlim=qlim, M=M, O=O, J=J, tool=tool)


CASES = []
_rng = np.random.default_rng(20220708)
for _n in range(12):
    _q = [_rng.uniform(lo, hi) for lo, hi in [(-30, 90), (-30, 90), (-90, 30), (-90, 90), (0, 90), (-180, 180)]]
    CASES.append((_q, float(_rng.uniform(0, 115)), ["hydraulic_22", "hydraulic_10", "synthetic", "none"][_n % 4]))


@pytest.mark.parametrize("q_deg,p_mpa,oil", CASES, ids=[f"{c[2]}_{c[1]:.1f}MPa" for c in CASES])
def test_eval_cli_matches_numpy_model(q_deg, p_mpa, oil):
    j = evaluate(q_deg, p_mpa, oil)
    ref = reference(np.radians(q_deg), p_mpa, oil)
    assert np.allclose(j["tool_pos_m"], ref["tool"], rtol=0, atol=1e-12)
    assert np.allclose(j["M"], ref["M"], rtol=1e-10, atol=1e-12)
    assert np.allclose(j["J_v"], ref["J"], rtol=0, atol=1e-12)
    assert np.allclose(j["O_nm"], ref["O"], rtol=1e-10, atol=1e-10)
    assert np.allclose(j["qd_lim_rad_s"], ref["qlim"], rtol=1e-12, atol=0)
    assert np.allclose(j["tau_mod_nm"], ref["tmod"], rtol=1e-10, atol=1e-10)
    assert np.allclose(j["axes_m_s2"], ref["axes"], rtol=1e-9, atol=1e-12)
    assert np.allclose(j["v_max_m_s"], ref["vmax"], rtol=1e-7, atol=1e-12)
    assert j["i_mean_m"] == pytest.approx(ref["i_mean"], rel=1e-8)
