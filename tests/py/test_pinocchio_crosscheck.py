"""dexmon's rigid-body terms against Pinocchio (PyPI `pin`) on the same URDF.

At 100 random configurations within the URDF joint limits and random joint velocities (fixed
seed), `dexmon eval --json` must give M = pin.crba (1e-9 relative), N q̇ + g = pin.rnea(q, q̇, 0),
g = pin.computeGeneralizedGravity, J_v = the linear rows of the tool frame Jacobian
(LOCAL_WORLD_ALIGNED), J̇_v q̇ = the tool's classical acceleration at q̈ = 0, the tool position,
and buoyancy O = minus the gravity of a copy whose link masses are ρ_w·V_i (doc/MODEL.md §3).
Pinocchio's default gravity (0, 0, -9.81) is doc/MODEL.md's g = 9.81 m/s² along -z.
"""
import json
import os
import re
import subprocess

import numpy as np
import pinocchio as pin
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OUT = os.environ.get("OUT", "build/default")
DEXMON = os.path.join(ROOT, OUT, "bin", "dexmon")
URDF = os.path.join(ROOT, "host", "config", "deepsea_arm.urdf")
YAML = os.path.join(ROOT, "host", "config", "deepsea_arm.yaml")
N_CONFIGS = 100
SEED = 20220876        # the paper's J. Mar. Sci. Eng. 10, 876 (2022)
RHO_W = 1025.0         # doc/MODEL.md §3
REL = 1e-9


def dexmon_eval(q_deg, qd):
    cmd = [DEXMON, "eval", "--q", ",".join(repr(float(x)) for x in q_deg),
           "--qd", ",".join(repr(float(x)) for x in qd), "--json"]
    out = subprocess.run(cmd, cwd=ROOT, check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def yaml_volumes():
    """links.volume_m3 of the shipped YAML (no PyYAML in the venv: one flow list)."""
    text = open(YAML).read()
    m = re.search(r"^links:.*?^\s+volume_m3:\s*\[([^\]]*)\]", text, re.S | re.M)
    assert m, f"{YAML}: links.volume_m3 not found"
    return [float(x) for x in m.group(1).split(",")]


@pytest.fixture(scope="module")
def cases():
    assert os.path.exists(DEXMON), f"{DEXMON} not built (make {OUT}/bin/dexmon)"
    model = pin.buildModelFromUrdf(URDF)
    assert model.nq == 6 and model.nv == 6
    assert np.allclose(model.gravity.linear, [0, 0, -9.81])
    data = model.createData()
    tool = model.getFrameId("tool")
    assert tool < len(model.frames), "URDF has no frame 'tool'"

    buoy = pin.Model(model)                  # negative-mass copy: mass rho_w V_i at the COM
    vols = yaml_volumes()
    for i, v in enumerate(vols, start=1):
        lever = model.inertias[i].lever.copy()
        buoy.inertias[i] = pin.Inertia(RHO_W * v, lever, np.zeros((3, 3)))
    bdata = buoy.createData()

    rng = np.random.default_rng(SEED)
    lo, hi = model.lowerPositionLimit, model.upperPositionLimit
    assert np.all(np.isfinite(lo)) and np.all(hi > lo)
    out = []
    for _ in range(N_CONFIGS):
        q = rng.uniform(lo, hi)
        qd = rng.uniform(-1.0, 1.0, 6)
        d = dexmon_eval(np.degrees(q), qd)
        qr = np.array(d["input"]["q_rad"])         # the radians dexmon used
        assert np.allclose(qr, q, rtol=0, atol=1e-14)
        ref = {}
        M = pin.crba(model, data, qr)
        ref["M"] = np.triu(M) + np.triu(M, 1).T
        ref["rnea"] = pin.rnea(model, data, qr, qd, np.zeros(6)).copy()
        ref["g"] = pin.computeGeneralizedGravity(model, data, qr).copy()
        ref["J_v"] = pin.computeFrameJacobian(model, data, qr, tool, pin.LOCAL_WORLD_ALIGNED)[:3].copy()
        pin.forwardKinematics(model, data, qr, qd, np.zeros(6))
        pin.updateFramePlacements(model, data)
        ref["tool"] = data.oMf[tool].translation.copy()
        ref["jdot_qd"] = pin.getFrameClassicalAcceleration(
            model, data, tool, pin.LOCAL_WORLD_ALIGNED).linear.copy()
        ref["O"] = -pin.computeGeneralizedGravity(buoy, bdata, qr)
        out.append((qr, qd, d, ref))
    return out


def rel_err(a, b):
    return np.linalg.norm(np.asarray(a) - np.asarray(b)) / max(np.linalg.norm(b), 1e-300)


def worst(cases, fn):
    errs = [fn(d, ref) for _, _, d, ref in cases]
    k = int(np.argmax(errs))
    return errs[k], cases[k][0]


def test_pinocchio_crosscheck_mass_matrix_crba(cases):
    err, q = worst(cases, lambda d, r: rel_err(d["M"], r["M"]))
    assert err < REL, f"M vs pin.crba: relative {err:.3e} at q = {q}"


def test_pinocchio_crosscheck_mass_matrix_symmetric_positive(cases):
    for _, _, d, _ in cases:
        M = np.array(d["M"])
        assert np.abs(M - M.T).max() <= 1e-12 * np.abs(M).max()
        assert np.linalg.eigvalsh(M).min() > 0


def test_pinocchio_crosscheck_nqd_plus_g_rnea(cases):
    err, q = worst(cases, lambda d, r: rel_err(np.add(d["nqd_nm"], d["g_nm"]), r["rnea"]))
    assert err < REL, f"N qd + g vs pin.rnea(q, qd, 0): relative {err:.3e} at q = {q}"


def test_pinocchio_crosscheck_coriolis_alone(cases):
    # N qd = rnea(q, qd, 0) - g: the velocity part on its own, relative to its own size.
    err, q = worst(cases, lambda d, r: rel_err(d["nqd_nm"], r["rnea"] - r["g"]))
    assert err < 1e-8, f"N qd vs rnea - g: relative {err:.3e} at q = {q}"


def test_pinocchio_crosscheck_gravity(cases):
    err, q = worst(cases, lambda d, r: rel_err(d["g_nm"], r["g"]))
    assert err < REL, f"g vs pin.computeGeneralizedGravity: relative {err:.3e} at q = {q}"


def test_pinocchio_crosscheck_buoyancy_negative_mass_copy(cases):
    err, q = worst(cases, lambda d, r: rel_err(d["O_nm"], r["O"]))
    assert err < REL, f"O vs -gravity of the rho_w V copy: relative {err:.3e} at q = {q}"


def test_pinocchio_crosscheck_tool_jacobian(cases):
    err, q = worst(cases, lambda d, r: np.abs(np.array(d["J_v"]) - r["J_v"]).max())
    assert err < 1e-12, f"J_v vs pin frame Jacobian (LOCAL_WORLD_ALIGNED): {err:.3e} m at q = {q}"


def test_pinocchio_crosscheck_jdot_qd(cases):
    err, q = worst(cases, lambda d, r: rel_err(d["Jdot_qd_m_s2"], r["jdot_qd"]))
    assert err < REL, f"Jdot qd vs pin classical acceleration: relative {err:.3e} at q = {q}"


def test_pinocchio_crosscheck_tool_position(cases):
    err, q = worst(cases, lambda d, r: np.abs(np.array(d["tool_pos_m"]) - r["tool"]).max())
    assert err < 1e-12, f"tool position vs pin FK: {err:.3e} m at q = {q}"


def test_pinocchio_crosscheck_tool_at_zero_matches_model_md():
    model = pin.buildModelFromUrdf(URDF)
    data = model.createData()
    pin.framesForwardKinematics(model, data, np.zeros(6))
    # doc/MODEL.md §1 check value
    assert np.allclose(data.oMf[model.getFrameId("tool")].translation, [0.9658, -0.1382, -0.6822],
                       rtol=0, atol=1e-12)
