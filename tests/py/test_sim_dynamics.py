"""The plant's true dynamics (firmware/sim/sim_dyn.c, through the tool dxm_sim_dyn) against an
independent computation with Pinocchio on host/config/deepsea_arm.urdf (doc/MODEL.md §2, §3, §9).

Reference: M q̈ + N q̇ + g = pin.rnea; buoyancy O = −Σ J_c,iᵀ (0, 0, ρ_w V_i g) with the COM
Jacobians; the Morison terms W by our own 8-point Gauss–Legendre quadrature along each link's
segment (from its joint to the next joint's URDF origin, or to `tool` for link 6), with the
velocity, classical acceleration and Jacobian of every quadrature point from Pinocchio frames;
seal friction and viscous drag at the motor shaft per §9 with μ = factor·μ_table(p, T) from
doc/MODEL.md §4 (computed here a third time). Link frames are compared with data.oMi. And the
currents a recording carries at rest are the Pinocchio holding torque through K_t, with the
scenario's current noise.
"""
import gzip
import os
import subprocess

import cantools
import numpy as np
import pinocchio as pin
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OUT = os.environ.get("OUT", "build/default")
TOOL = os.path.join(ROOT, OUT, "bin", "dxm_sim_dyn")
URDF = os.path.join(ROOT, "host", "config", "deepsea_arm.urdf")
DBC = os.path.join(ROOT, "firmware", "protocol", "dexmon.dbc")
RECORDING = os.path.join(ROOT, "tests", "data", "tank_hydraulic_22.log.gz")
EPOCH_S = 1765000000
N_STATES = 250
SEED = 915
REL = 1e-9

# doc/MODEL.md §2-§5
RHO_W, G, C_R, C_M = 1025.0, 9.81, 1.1, 1.0
RADIUS_M = [0.080, 0.070, 0.065, 0.060, 0.055, 0.050]
VOLUME_M3 = [4.0e-3, 9.0e-3, 4.0e-3, 4.5e-3, 1.5e-3, 2.0e-3]
RATIO = np.array([160, 160, 160, 100, 100, 100.0])
ETA = 0.75
C_V = 0.12
TAU_MAX_NM = np.array([3.0, 6.0, 4.0, 1.5, 1.5, 0.8])
K_T_NM_A = TAU_MAX_NM / 10.0
CURRENT_NOISE_A = 0.005  # firmware/sim/README.md default
Q_TYP_RAD = np.radians([0, 30, -30, 0, 45, 0])
OILS = {"hydraulic_22": (870, [157, 496, 857, 2250], 0.035), "hydraulic_10": (860, [50, 94, 135, 270], 0.035),
        "synthetic": (820, [4, 7, 11, 20], 0.020), "none": (0, None, 0.0)}
TABLE_P_MPA = [0, 45, 70, 110]
REST_SPEED_RAD_S = 1e-6  # |q̇| at or below: the joint is at rest, sign 0 (firmware/sim/README.md)


def mu_table(oil, p_pa, temp_c, correction):
    """μ (Pa·s): ln ν linear in p between the Table 3 points, clamped below 0, last segment
    extended; optionally × exp(−β (T − 2 °C))."""
    rho, nu, beta = OILS[oil]
    if nu is None:
        return 0.0
    p = max(p_pa * 1e-6, 0.0)
    k = min(max(np.searchsorted(TABLE_P_MPA, p, side="left") - 1, 0), 2)
    f = (p - TABLE_P_MPA[k]) / (TABLE_P_MPA[k + 1] - TABLE_P_MPA[k])
    nu_cst = np.exp(np.log(nu[k]) + f * (np.log(nu[k + 1]) - np.log(nu[k])))
    if correction:
        nu_cst *= np.exp(-beta * (temp_c - 2.0))
    return rho * nu_cst * 1e-6


class Reference:
    """Pinocchio model of the URDF with one operational frame per link centre and per
    quadrature point of each link's segment."""

    def __init__(self):
        self.model = pin.buildModelFromUrdf(URDF)
        m = self.model
        assert m.nq == 6 and np.allclose(m.gravity.linear, [0, 0, -G])
        tool = m.frames[m.getFrameId("tool")]
        assert tool.parentJoint == 6
        x, w = np.polynomial.legendre.leggauss(8)
        self.com, self.points = [], []  # (frame id, link) / (frame id, link, weight·length)
        for i in range(1, 7):
            end = m.jointPlacements[i + 1].translation if i < 6 else tool.placement.translation
            length = np.linalg.norm(end)
            self.com.append((self.add_frame(f"com{i}", i, m.inertias[i].lever), i))
            for k, (xk, wk) in enumerate(zip(x, w)):
                fid = self.add_frame(f"gl{i}_{k}", i, 0.5 * (xk + 1.0) * end)
                self.points.append((fid, i, 0.5 * wk * length))
        self.data = m.createData()

    def add_frame(self, name, joint, point):
        frame = pin.Frame(name, joint, pin.SE3(np.eye(3), np.array(point)), pin.FrameType.OP_FRAME)
        return self.model.addFrame(frame)

    def joint_torque(self, q, qd, qdd):
        m, d = self.model, self.data
        tau = pin.rnea(m, d, q, qd, qdd).copy()
        pin.forwardKinematics(m, d, q, qd, qdd)
        pin.computeJointJacobians(m, d, q)
        pin.updateFramePlacements(m, d)
        lwa = pin.LOCAL_WORLD_ALIGNED
        for fid, i in self.com:
            jc = pin.getFrameJacobian(m, d, fid, lwa)[:3]
            tau -= jc.T @ np.array([0.0, 0.0, RHO_W * VOLUME_M3[i - 1] * G])
        for fid, i, ds in self.points:
            r = RADIUS_M[i - 1]
            v = pin.getFrameVelocity(m, d, fid, lwa).linear
            a = pin.getFrameClassicalAcceleration(m, d, fid, lwa).linear
            jp = pin.getFrameJacobian(m, d, fid, lwa)[:3]
            tau += jp.T @ (RHO_W * (C_R * r * np.linalg.norm(v) * v + C_M * np.pi * r * r * a) * ds)
        return tau

    def motor_torque(self, tau, qd, mu, fc):
        sign = np.where(qd > REST_SPEED_RAD_S, 1.0, np.where(qd < -REST_SPEED_RAD_S, -1.0, 0.0))
        return tau / (RATIO * ETA) + fc * sign / (RATIO * ETA) + C_V * mu * RATIO * qd


def run_tool(lines):
    assert os.path.exists(TOOL), f"{TOOL} not built (make {OUT}/bin/dxm_sim_dyn)"
    out = subprocess.run([TOOL], input="".join(lines), capture_output=True, text=True, check=True).stdout
    return [np.array([float(x) for x in line.split()]) for line in out.splitlines()]


def fmt(values):
    return " ".join(repr(float(x)) for x in values)


@pytest.fixture(scope="module")
def ref():
    return Reference()


@pytest.fixture(scope="module")
def states(ref):
    """Random states: q inside the URDF limits, q̇ up to ±0.6 rad/s, q̈ up to ±3 rad/s²,
    pressures 0-110 MPa, oil temperatures -5..30 °C (correction on or off), every oil,
    viscosity factors 0.5-2, seal friction 0-10 N·m."""
    rng = np.random.default_rng(SEED)
    m = ref.model
    out = []
    for _ in range(N_STATES):
        out.append(dict(q=rng.uniform(m.lowerPositionLimit, m.upperPositionLimit), qd=rng.uniform(-0.6, 0.6, 6),
                        qdd=rng.uniform(-3, 3, 6), oil=str(rng.choice(list(OILS))), corr=int(rng.integers(2)),
                        p_pa=rng.uniform(0, 110e6), temp_c=rng.uniform(-5, 30), factor=rng.uniform(0.5, 2.0),
                        fc=rng.uniform(0, 10, 6)))
    return out


def test_sim_dynamics_link_frames(ref, states):
    """Link i's frame (DH frame i-1 turned by q_i) = Pinocchio's joint i placement."""
    res = run_tool([f"frames {fmt(s['q'])}\n" for s in states])
    worst = 0.0
    for s, row in zip(states, res):
        pin.forwardKinematics(ref.model, ref.data, s["q"])
        for i in range(6):
            r, p = row[12 * i:12 * i + 9].reshape(3, 3), row[12 * i + 9:12 * i + 12]
            omi = ref.data.oMi[i + 1]
            worst = max(worst, np.abs(r - omi.rotation).max(), np.abs(p - omi.translation).max())
    assert worst < 1e-12, f"link frames differ by {worst}"


def test_sim_dynamics_motor_torque(ref, states):
    """τ (joint side) and τ_M (motor shaft) of the plant = Pinocchio's, to 1e-9 relative to
    each joint's own value (floored at 1e-6 τ_mot_max, far below any sample here)."""
    lines = [f"torque {s['oil']} {s['corr']} {s['p_pa']!r} {s['temp_c']!r} {s['factor']!r} {fmt(s['fc'])} "
             f"{fmt(s['q'])} {fmt(s['qd'])} {fmt(s['qdd'])}\n" for s in states]
    res = run_tool(lines)
    assert len(res) == len(states)
    worst = {"tau": (0.0, None), "tau_m": (0.0, None)}
    for n, (s, row) in enumerate(zip(states, res)):
        tau = ref.joint_torque(s["q"], s["qd"], s["qdd"])
        mu = s["factor"] * mu_table(s["oil"], s["p_pa"], s["temp_c"], s["corr"])
        tau_m = ref.motor_torque(tau, s["qd"], mu, s["fc"])
        for key, got, want, floor in (("tau", row[:6], tau, 1e-6 * TAU_MAX_NM * RATIO * ETA),
                                      ("tau_m", row[6:], tau_m, 1e-6 * TAU_MAX_NM)):
            rel = np.abs(got - want) / np.maximum(np.abs(want), floor)
            if rel.max() > worst[key][0]:
                worst[key] = (rel.max(), (n, int(np.argmax(rel)) + 1, got, want))
    print(f"max relative error: tau {worst['tau'][0]:.3g}, tau_M {worst['tau_m'][0]:.3g}")
    for key, (rel, where) in worst.items():
        assert rel < REL, f"{key}: relative error {rel:.3g} at state {where[0]}, joint {where[1]}: " \
                          f"plant {where[2]}, Pinocchio {where[3]}"


def test_sim_dynamics_tool_rejects_bad_line():
    """A malformed request: exit 2 and the line named."""
    r = subprocess.run([TOOL], input="frames 0 0 0\n", capture_output=True, text=True)
    assert r.returncode == 2 and "stdin:1: malformed request" in r.stderr


def test_sim_dynamics_recorded_current_at_rest(ref):
    """tank_hydraulic_22 rests at q_typ for its first 10 s: each joint's recorded current
    (JOINT_MOTOR, decoded with cantools) averages (g + O)_j / (I_j η K_t,j) from Pinocchio
    to 0.5 mA (500 samples of 5 mA noise: 0.22 mA standard error; the 1 mA steps average out),
    and scatters with the scenario's 5 mA (± 10 %)."""
    db = cantools.database.load_file(DBC)
    cur = {j: [] for j in range(6)}
    with gzip.open(RECORDING, "rt") as f:
        for line in f:
            stamp, _, frame = line.split()
            if float(stamp[1:-1]) - EPOCH_S >= 10.0:
                break
            can_id, data = frame.split("#")
            if 0x281 <= int(can_id, 16) <= 0x286:
                sig = db.decode_message(int(can_id, 16), bytes.fromhex(data))
                cur[int(can_id, 16) - 0x281].append(sig["motor_current"])
    zero = np.zeros(6)
    want = ref.joint_torque(Q_TYP_RAD, zero, zero) / (RATIO * ETA) / K_T_NM_A
    assert np.abs(want).max() > 1.0  # joints 2, 3 hold the arm up: not a vacuous check
    for j in range(6):
        i = np.array(cur[j])
        assert len(i) == 499
        assert abs(i.mean() - want[j]) < 5e-4, f"joint {j + 1}: mean {i.mean():.5f} A, Pinocchio {want[j]:.5f} A"
        assert abs(i.std() / CURRENT_NOISE_A - 1.0) < 0.1, f"joint {j + 1}: current noise {i.std():.5f} A"
