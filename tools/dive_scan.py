"""dexmon report's one pass over a record: each block of events decoded with lcm-gen's Python
types (they need only struct) into the figures' envelopes, the gaps, the pressure plateaus,
the alarm changes and the last STATUS, in memory bounded whatever the log's length.

A gap is an interval between consecutive DEXTERITY sets longer than 5 of the record's periods
(the median interval of the first block), at most 1 s: the record holds nothing there, and the
report marks it as a view marks stale data. Gaps with sets between them closer than that bound
are listed as one (a silent stretch with a set now and then).
"""
import struct

import numpy as np

from envelope import Coverage, Envelope, Timeline
from plateaus import REST_RAD_S, Plateaus

KINDS = ("DEXTERITY", "JOINT_STATE", "STATUS", "ALARM", "ACTUATOR")
GAP_PERIODS, GAP_MAX_S = 5, 1.0
MAX_GAPS, MAX_CHANGES = 1000, 20000
REASONS = ["JOINT_STALE", "ENCODER_FAULT", "PRESSURE_STALE", "PRESSURE_FAULT", "PARTIAL_SET", "OUT_OF_LIMITS",
           "NODE_LOST", "NO_DATA", "NUMERIC"]
# I_mean against depth: counts on a fixed grid (2 m x 2 mm over -100..12100 m x 0..1.2 m).
DEPTH0_M, DEPTH_BIN_M, DEPTH_BINS = -100.0, 2.0, 6100
IMEAN_BIN_M, IMEAN_BINS = 0.002, 600


def kind_of(channel):
    """The message kind of a channel name (bytes) by its ending, any prefix; None if none."""
    ch = channel.decode("utf-8", "replace")
    return next((k for k in KINDS if ch.endswith(k)), None)


class Scan:
    def __init__(self, types, ncols):
        self.types = {"DEXTERITY": types.dexterity_t, "JOINT_STATE": types.joint_state_t,
                      "STATUS": types.monitor_status_t, "ALARM": types.alarm_t, "ACTUATOR": types.actuator_health_t}
        self.tl = Timeline(ncols)
        self.env = {k: Envelope(self.tl, s) for k, s in (("depth", 1), ("imean", 1), ("bands", 2), ("visc", 2),
                                                         ("measured", 1))}
        self.invalid, self.stale = Coverage(self.tl), Coverage(self.tl)
        self.count = {k: 0 for k in KINDS}
        self.undecoded = {k: 0 for k in KINDS}
        self.names = {}
        self.t_first = self.t_last = None
        self.q = {"sets": 0, "valid": 0, "recorded_s": 0.0, "invalid_s": 0.0, "gap_s": 0.0, "gaps": 0,
                  "reason_n": np.zeros(len(REASONS), np.int64), "reason_s": np.zeros(len(REASONS))}
        self.gaps, self.open_gap, self.period_us, self.bound_us, self.prev = [], None, None, None, None
        self.hist = np.zeros((DEPTH_BINS, IMEAN_BINS), np.int32)
        self.plateaus, self.js = Plateaus(), None
        self.torque, self.last_dex, self.status, self.confident = None, None, None, 0
        self.changes, self.seqs, self.max_seq, self.changes_dropped = [], set(), None, 0

    def select(self, channel):
        k = kind_of(channel)
        if k:
            self.names[k] = channel.decode("utf-8", "replace")
        return k

    def add(self, batch):
        for k in ("JOINT_STATE", "DEXTERITY", "ACTUATOR", "ALARM"):
            if k in batch:
                msgs = self._decode(k, batch[k])
                if msgs:
                    getattr(self, "_" + k.lower())(msgs)
        if "STATUS" in batch:  # 1 Hz, and only the last one is drawn: the others are counted
            self.count["STATUS"] += len(batch["STATUS"])
            self.status = batch["STATUS"][-1]
            for m in (self._status(batch["STATUS"][0]), self.last_status()):
                if m is not None:
                    self._times([m.utime])

    def _decode(self, kind, datas):
        cls, out = self.types[kind], []
        for d in datas:
            try:
                out.append(cls.decode(d))
            except (ValueError, struct.error):
                self.undecoded[kind] += 1
        self.count[kind] += len(out)
        self._times([m.utime for m in out])
        return out

    def _times(self, t):
        if t:
            self.t_first = min(t) if self.t_first is None else min(self.t_first, min(t))
            self.t_last = max(t) if self.t_last is None else max(self.t_last, max(t))

    def _joint_state(self, msgs):
        nj = msgs[0].num_joints
        msgs = [m for m in msgs if m.num_joints == nj]
        t = np.fromiter((m.utime for m in msgs), np.int64, len(msgs))
        rows = np.array([(*m.q_rad, *m.qd_rad_s, *m.qdd_rad_s2) for m in msgs], float).reshape(len(msgs), 3 * nj)
        if self.js is not None and self.js[1].shape[1] == rows.shape[1]:
            t, rows = np.r_[self.js[0][-256:], t], np.vstack([self.js[1][-256:], rows])
        order = np.argsort(t, kind="stable")
        self.js = (t[order], rows[order])

    def _match(self, t):
        """The joint state rows of the sets at times t (NaN where none was published)."""
        nj3 = self.js[1].shape[1] if self.js is not None else 18
        out = np.full((len(t), nj3), np.nan)
        if self.js is not None and len(self.js[0]):
            i = np.minimum(np.searchsorted(self.js[0], t), len(self.js[0]) - 1)
            hit = self.js[0][i] == t
            out[hit] = self.js[1][i[hit]]
        return out

    def _dexterity(self, msgs):
        nj = msgs[0].num_joints
        msgs = [m for m in msgs if m.num_joints == nj]
        t = np.fromiter((m.utime for m in msgs), np.int64, len(msgs))
        f = np.array([(m.valid, m.invalid_reasons, m.pressure_mpa, m.depth_m, m.i_mean_m, m.viscosity_table_pa_s,
                       m.viscosity_pa_s, m.dexterity_low_warning_m, m.dexterity_low_critical_m, *m.tau_mod_nm,
                       *m.tau_mod_dry_nm) for m in msgs], float).reshape(len(msgs), 9 + 2 * nj)
        oil = np.array([m.oil for m in msgs], object)
        if np.any(t[1:] < t[:-1]):
            order = np.argsort(t, kind="stable")
            t, f, oil = t[order], f[order], oil[order]
        self.last_dex = msgs[-1]
        valid, reasons = f[:, 0] > 0, f[:, 1].astype(np.int64)
        self._quality(t, valid, reasons)
        self._figures(t, valid, f, nj)
        self._plateaus(t[valid], f[valid], oil[valid])

    def _quality(self, t, valid, reasons):
        q = self.q
        q["sets"] += len(t)
        q["valid"] += int(valid.sum())
        bits = (reasons[:, None] >> np.arange(len(REASONS))) & 1 > 0
        q["reason_n"] += bits.sum(axis=0)
        if self.prev is not None:
            t, valid, bits = np.r_[self.prev[0], t], np.r_[self.prev[1], valid], np.vstack([self.prev[2], bits])
        self.prev = (t[-1], valid[-1], bits[-1:])
        if len(t) < 2:
            return
        dt = np.diff(t)
        if self.period_us is None:
            self.period_us = float(np.median(dt[dt > 0])) if (dt > 0).any() else None
        if self.period_us is None:
            return
        self.bound_us = min(GAP_PERIODS * self.period_us, GAP_MAX_S * 1e6)
        gap = dt > self.bound_us
        ok = (dt > 0) & ~gap
        s = np.where(ok, dt, 0) / 1e6
        q["recorded_s"] += s.sum()
        q["invalid_s"] += s[~valid[:-1]].sum()
        q["reason_s"] += (bits[:-1] * s[:, None]).sum(axis=0)
        self.invalid.add(self.tl.columns(t[:-1]), np.where(valid[:-1], 0, s))
        for k in np.flatnonzero(gap):
            self._gap(int(t[k]), int(t[k + 1]))

    def _gap(self, t_a, t_b):
        """A gap; one a set or a few after the last (a set now and then in a silent stretch)
        makes one with it: [t_a, t_b, sets inside]."""
        self.q["gap_s"] += (t_b - t_a) / 1e6
        self.stale.add_span(t_a, t_b)
        g = self.gaps
        if g and g[-1] is self.open_gap and t_a - g[-1][1] <= self.bound_us:
            g[-1][1], g[-1][2] = t_b, g[-1][2] + 1
            return
        self.q["gaps"] += 1
        self.open_gap = [t_a, t_b, 0] if len(g) < MAX_GAPS else None
        if self.open_gap:
            g.append(self.open_gap)

    def _figures(self, t, valid, f, nj):
        cols = self.tl.columns(t)
        e = self.env
        e["depth"].add(cols, f[:, 3])
        e["imean"].add(cols, np.where(valid, f[:, 4], np.nan))
        e["bands"].add(cols, f[:, 7:9])
        e["visc"].add(cols, f[:, 5:7])
        if self.torque is None:
            self.torque = Envelope(self.tl, nj)
        tm, dry = f[:, 9:9 + nj], f[:, 9 + nj:9 + 2 * nj]
        with np.errstate(divide="ignore", invalid="ignore"):
            self.torque.add(cols, np.where(dry > 0, tm / dry, np.nan))
        d, im = f[valid, 3], f[valid, 4]
        ok = np.isfinite(d) & np.isfinite(im)
        di = np.clip(((d[ok] - DEPTH0_M) / DEPTH_BIN_M).astype(np.int64), 0, DEPTH_BINS - 1)
        ii = np.clip((im[ok] / IMEAN_BIN_M).astype(np.int64), 0, IMEAN_BINS - 1)
        u, c = np.unique(di * IMEAN_BINS + ii, return_counts=True)
        self.hist.ravel()[u] += c.astype(np.int32)

    def _plateaus(self, t, f, oil):
        js = self._match(t)
        nj = js.shape[1] // 3
        with np.errstate(invalid="ignore"):
            rest = np.all(np.abs(js[:, nj:2 * nj]) < REST_RAD_S, axis=1)
        rows = np.column_stack([t.astype(float), f[:, 4], f[:, 2], f[:, 3], js])
        self.plateaus.add(t, f[:, 2], f[:, 3], oil, rest, rows)

    def _actuator(self, msgs):
        a = [m for m in msgs if m.confident]
        self.confident += len(a)
        if a:
            t = np.fromiter((m.utime for m in a), np.int64, len(a))
            self.env["measured"].add(self.tl.columns(t), [m.viscosity_measured_pa_s for m in a])

    def _alarm(self, msgs):
        for a in msgs:
            new = a.seq not in self.seqs if len(self.changes) < MAX_CHANGES else a.seq > self.max_seq
            self.max_seq = a.seq if self.max_seq is None else max(self.max_seq, a.seq)
            if not new:
                continue
            if len(self.changes) < MAX_CHANGES:
                self.seqs.add(a.seq)
                self.changes.append((a.utime, a.seq, a.name, a.instance, a.severity, a.state, a.cause,
                                     a.operator_id, a.value, a.threshold, a.unit, a.text))
            else:
                self.changes_dropped += 1

    def _status(self, data):
        try:
            return self.types["STATUS"].decode(data)
        except (ValueError, struct.error):
            return None

    def last_status(self):
        return None if self.status is None else self._status(self.status)

    def alarm_changes(self):
        return sorted(self.changes, key=lambda c: (c[0], c[1]))
