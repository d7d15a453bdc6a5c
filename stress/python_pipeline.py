#!/usr/bin/env python3
"""What a user might write instead of dexmond: a candump log read with python-can, frames
decoded with cantools against the project's DBC, and per SYNC sample set the dynamic dexterity
I_mean of doc/MODEL.md computed with pinocchio (crba, joint Jacobians, rnea) and
numpy, from the same URDF and YAML. `make bench` times it against `dexmond --replay --fast`.

It does the model work dexmond does per set (M, J_v, J̇_v q̇ and the centre a_0 with N q̇ + f + g
from rnea, buoyancy, Morison drag and added mass by 8-point Gauss-Legendre, oil viscosity,
bounds, the ellipsoid, Eq. 17-19) and the same q̈ estimate (first-order 20 Hz low pass of the
difference of q̇); it does less on the bus side (no E2E counter/CRC check, no staleness, no
alarms, no publishing), so the comparison is generous to it.

usage: python_pipeline.py LOG [--config YAML] [--dbc DBC] [--max-sets N] [--samples OUT.npz]
  Prints one line: frames=N sets=N wall_s=X cpu_s=X frames_per_s_wall=X frames_per_s_cpu=X
  (timed from the first frame read to the last set evaluated: imports and model set-up excluded;
  cpu_s = this process's CPU time, the figure that does not depend on the machine's load)
  --samples writes t_s, q_rad, qd_rad_s, qdd_rad_s2, pressure_pa, i_mean_m per set (npz)."""
import argparse
import bisect
import math
import os
import sys
import time

import can
import cantools
import numpy as np
import pinocchio as pin
import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def cross(a, b):
    """np.cross for (..., 3) arrays without its per-call overhead (broadcasting)."""
    return np.stack([a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
                     a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                     a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]], axis=-1)


class Model:
    """doc/MODEL.md on a pinocchio model of the URDF; evaluate() -> I_mean and friends."""

    def __init__(self, config_path):
        cfg = yaml.safe_load(open(config_path))
        urdf = os.path.join(os.path.dirname(os.path.abspath(config_path)), cfg["urdf"])
        self.model = pin.buildModelFromUrdf(urdf)
        self.data = self.model.createData()
        self.tool = self.model.getFrameId(cfg["tool_link"])
        hyd, act = cfg["hydrodynamics"], cfg["actuators"]
        self.rho_w, g = hyd["rho_w_kg_m3"], hyd["g_m_s2"]
        self.model.gravity.linear = np.array([0, 0, -g])
        # buoyancy O(q) = -(gravity load of bodies of mass rho_w V_i at the same centres)
        self.buoy = self.model.copy()
        for i, v in enumerate(cfg["links"]["volume_m3"], start=1):
            I = self.buoy.inertias[i]
            self.buoy.inertias[i] = pin.Inertia(self.rho_w * v, I.lever, np.zeros((3, 3)))
        self.buoy_data = self.buoy.createData()
        # Morison: each link a cylinder from its frame origin to the next joint (tool for link 6)
        ends = [self.model.jointPlacements[i + 1].translation.copy() for i in range(1, 6)]
        ends.append(self.model.frames[self.tool].placement.translation.copy())
        x, w = np.polynomial.legendre.leggauss(hyd["quadrature_points"])
        self.pts = np.array([np.outer((x + 1) / 2, d) for d in ends])       # (link, point, xyz)
        self.wts = np.array([w * np.linalg.norm(d) / 2 for d in ends])[:, :, None]
        r = np.array(cfg["links"]["radius_m"])[:, None, None]
        self.c_drag = self.rho_w * hyd["c_r"] * r                # times |v| v per unit length
        self.c_mass = self.rho_w * hyd["c_m"] * math.pi * r ** 2  # times v-dot per unit length
        oil = cfg["oils"][cfg["oil"]]
        self.oil_p_pa = [float(p) * 1e6 for p in oil["p_mpa"]]
        self.oil_ln_nu = [math.log(max(float(n), 1e-300)) for n in oil["nu_cst"]]
        self.oil_rho = oil["density_kg_m3"]
        self.ratio = np.array(act["ratio"], float)
        self.eta = np.array(act["efficiency"], float)
        self.tmax = np.array(act["motor_peak_torque_nm"], float)
        self.qd_rated = np.array(act["rated_speed_rad_s"], float)
        self.c_v = np.array(act["c_v_m3"], float)
        self.w0 = act["no_load_factor"] * self.ratio * self.qd_rated
        self.f_c = np.array(cfg["friction"]["coulomb_nm"], float)
        self.limit_mode = cfg["speed_mode"] == "limit"

    def mu(self, p_pa):
        """Dynamic viscosity: ln-linear in p between the table points, clamped below, last segment
        extended above (doc/MODEL.md §4)."""
        if self.oil_rho == 0 or len(self.oil_p_pa) == 1:
            return self.oil_rho * math.exp(self.oil_ln_nu[0]) * 1e-6 if self.oil_rho else 0.0
        p = max(p_pa, self.oil_p_pa[0])
        k = min(bisect.bisect_right(self.oil_p_pa, p) - 1, len(self.oil_p_pa) - 2)
        p0, p1 = self.oil_p_pa[k], self.oil_p_pa[k + 1]
        ln = self.oil_ln_nu[k] + (self.oil_ln_nu[k + 1] - self.oil_ln_nu[k]) * (p - p0) / (p1 - p0)
        return self.oil_rho * math.exp(ln) * 1e-6

    def evaluate(self, q, qd, qdd, p_pa):
        m, d = self.model, self.data
        M = pin.crba(m, d, q)
        M = np.triu(M) + np.triu(M, 1).T
        pin.computeJointJacobians(m, d, q)
        pin.updateFramePlacements(m, d)
        J_v = pin.getFrameJacobian(m, d, self.tool, pin.LOCAL_WORLD_ALIGNED)[:3]
        nqd_g = pin.rnea(m, d, q, qd, np.zeros(6))                # N q̇ + g
        O = -pin.computeGeneralizedGravity(self.buoy, self.buoy_data, q)
        # Morison: point velocity / classical acceleration at every Gauss point, link frames,
        # all links at once; force and moment about each origin mapped by its joint Jacobian
        pin.forwardKinematics(m, d, q, qd, qdd)
        pin.updateFramePlacements(m, d)
        w_ = np.array([d.v[i].angular for i in range(1, 7)])[:, None, :]
        vl = np.array([d.v[i].linear for i in range(1, 7)])[:, None, :]
        alpha = np.array([d.a[i].angular for i in range(1, 7)])[:, None, :]
        al = np.array([d.a[i].linear for i in range(1, 7)])[:, None, :] + cross(w_, vl)
        P = self.pts
        vp = vl + cross(w_, P)
        ap = al + cross(alpha, P) + cross(w_, cross(w_, P))
        F = (self.c_drag * np.sqrt((vp * vp).sum(axis=2, keepdims=True)) * vp + self.c_mass * ap) * self.wts
        J = np.array([pin.getJointJacobian(m, d, i, pin.LOCAL) for i in range(1, 7)])  # (linear; angular)
        W = np.einsum("iks,ik->s", J[:, :3, :], F.sum(axis=1)) + \
            np.einsum("iks,ik->s", J[:, 3:, :], cross(P, F).sum(axis=1))
        # oil, bounds (doc/MODEL.md §5)
        b = self.c_v * self.mu(p_pa)
        qd_lim = np.minimum(self.qd_rated, self.tmax / (self.tmax / self.w0 + b) / self.ratio)
        qd_ref = np.maximum(np.abs(qd), qd_lim) if self.limit_mode else np.abs(qd)
        tau_mod = np.maximum(0.0, (self.tmax - b * self.ratio * qd_ref) * self.ratio * self.eta
                             - np.abs(W) - np.abs(O))
        # ellipsoid, Eq. 17-19
        Minv_JT = np.linalg.solve(M, J_v.T)
        K = Minv_JT.T * tau_mod
        lam, E = np.linalg.eigh(K @ K.T)
        axes = np.sqrt(np.maximum(lam, 0.0))
        v_max = np.abs(E.T @ J_v) @ qd_lim
        with np.errstate(divide="ignore", invalid="ignore"):
            dis = np.where(axes > v_max, v_max ** 2 / (2 * axes) + (1 - v_max / axes) * v_max, axes / 2)
        jdot_qd = pin.getFrameClassicalAcceleration(m, d, self.tool, pin.LOCAL_WORLD_ALIGNED).linear \
            - J_v @ qdd
        centre = jdot_qd - Minv_JT.T @ (nqd_g + self.f_c * np.sign(qd))
        return float(dis.mean()), centre


def run(log, config, dbc, max_sets=None):
    db = cantools.database.load_file(dbc)
    model = Model(config)
    cfg = yaml.safe_load(open(config))
    offset = np.array(cfg["encoders"]["offset_rad"], float)
    sign = np.array(cfg["encoders"]["sign"], float)
    stale_s = cfg["bus"]["joint_stale_periods"] * cfg["bus"]["sync_period_s"]
    tau_f = 1 / (2 * math.pi * 20.0)
    pos, vel = np.zeros(6), np.zeros(6)
    have = np.zeros(6, bool)
    qd_prev, qdd, t_prev = np.zeros(6), np.zeros(6), None
    p_pa, sync_t = None, None
    out = dict(t_s=[], q_rad=[], qd_rad_s=[], qdd_rad_s2=[], pressure_pa=[], i_mean_m=[])
    frames = sets = 0

    def close(t):
        nonlocal qd_prev, qdd, t_prev, sets
        q, qd = sign * (pos - offset), sign * vel
        dt = None if t_prev is None else t - t_prev
        if dt is not None and 0 < dt <= stale_s:
            qdd = qdd + dt / (dt + tau_f) * ((qd - qd_prev) / dt - qdd)
        else:
            qdd = np.zeros(6)
        qd_prev, t_prev = qd.copy(), t
        if p_pa is None:
            return
        i_mean, _ = model.evaluate(q, qd, qdd, p_pa)
        sets += 1
        for k, v in (("t_s", t), ("q_rad", q), ("qd_rad_s", qd), ("qdd_rad_s2", qdd.copy()),
                     ("pressure_pa", p_pa), ("i_mean_m", i_mean)):
            out[k].append(v)

    t0, c0 = time.perf_counter(), time.process_time()
    with can.LogReader(log) as reader:
        for msg in reader:
            frames += 1
            fid = msg.arbitration_id
            if fid == 0x080:
                sync_t, have[:] = msg.timestamp, False
            elif 0x181 <= fid <= 0x186:
                s = db.decode_message(fid, msg.data)
                j = fid - 0x181
                pos[j], vel[j] = s["position"], s["velocity"]
                if sync_t is not None and not have[j]:
                    have[j] = True
                    if have.all():
                        close(sync_t)
                        sync_t = None
                        if max_sets and sets >= max_sets:
                            break
            elif fid == 0x190:
                p_pa = db.decode_message(fid, msg.data)["pressure"] * 1000.0
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    return frames, sets, wall, cpu, {k: np.array(v) for k, v in out.items()}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("log")
    ap.add_argument("--config", default=os.path.join(ROOT, "host/config/deepsea_arm.yaml"))
    ap.add_argument("--dbc", default=os.path.join(ROOT, "firmware/protocol/dexmon.dbc"))
    ap.add_argument("--max-sets", type=int)
    ap.add_argument("--samples")
    a = ap.parse_args()
    frames, sets, wall, cpu, out = run(a.log, a.config, a.dbc, a.max_sets)
    if a.samples:
        np.savez(a.samples, **out)
    print(f"frames={frames} sets={sets} wall_s={wall:.3f} cpu_s={cpu:.3f} frames_per_s_wall={frames / wall:.0f} "
          f"frames_per_s_cpu={frames / cpu:.0f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
