"""dexmon report's one pass over a record: each block of events decoded into columns
(lcm_columns.py: the types' .lcm layouts, checked against lcm-gen's Python types, which need
only struct) and folded into the figures' envelopes, the gaps, the pressure plateaus, the alarm
changes and the last STATUS, in memory bounded whatever the log's length.

A gap is an interval between consecutive DEXTERITY sets longer than 5 of the record's periods
(the median interval of the first block), at most 1 s: the record holds nothing there, and the
report marks it as a view marks stale data. Gaps with sets between them closer than that bound
are listed as one (a silent stretch with a set now and then).
"""
import struct

import numpy as np

from envelope import Coverage, Envelope, Timeline
from lcm_columns import Columns
from plateaus import REST_RAD_S, Plateaus

KINDS = ("DEXTERITY", "JOINT_STATE", "STATUS", "ALARM", "ACTUATOR")
# The fields each kind's part reads (ALARM and STATUS are decoded message by message).
FIELDS = {"DEXTERITY": ("utime", "valid", "invalid_reasons", "pressure_mpa", "depth_m", "oil", "i_mean_m",
                        "viscosity_table_pa_s", "viscosity_pa_s", "dexterity_low_warning_m",
                        "dexterity_low_critical_m", "tau_mod_nm", "tau_mod_dry_nm"),
          "JOINT_STATE": ("utime", "q_rad", "qd_rad_s", "qdd_rad_s2"),
          "ACTUATOR": ("utime", "confident", "viscosity_measured_pa_s")}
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
    def __init__(self, types, types_dir, ncols):
        self.columns = Columns(types_dir)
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
        self.torque, self.last, self.status, self.confident = None, None, None, 0
        self.changes, self.seqs, self.max_seq, self.changes_dropped = [], set(), None, 0

    def select(self, channel):
        k = kind_of(channel)
        if k:
            self.names[k] = channel.decode("utf-8", "replace")
        return k

    def add(self, batch):
        for k in ("JOINT_STATE", "DEXTERITY", "ACTUATOR"):
            if k in batch:
                cols, bad = self.columns.decode(self.types[k], batch[k], FIELDS[k])
                self.undecoded[k] += bad
                for c in cols:
                    self.count[k] += len(c["utime"])
                    self._times(c["utime"])
                    getattr(self, "_" + k.lower())(c)
        if "DEXTERITY" in batch:
            self.last = batch["DEXTERITY"][-1]
        if "ALARM" in batch:
            self._alarm(batch["ALARM"])
        if "STATUS" in batch:  # 1 Hz, and only the last one is drawn: the others are counted
            self.count["STATUS"] += len(batch["STATUS"])
            self.status = batch["STATUS"][-1]
            for m in (self._status(batch["STATUS"][0]), self.last_status()):
                if m is not None:
                    self._times([m.utime])

    def _times(self, t):
        if len(t):
            lo, hi = int(np.min(t)), int(np.max(t))
            self.t_first = lo if self.t_first is None else min(self.t_first, lo)
            self.t_last = hi if self.t_last is None else max(self.t_last, hi)

    def _joint_state(self, c):
        t, rows = c["utime"], np.hstack([c["q_rad"], c["qd_rad_s"], c["qdd_rad_s2"]])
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

    def _dexterity(self, c):
        if np.any(c["utime"][1:] < c["utime"][:-1]):
            order = np.argsort(c["utime"], kind="stable")
            c = {k: v[order] for k, v in c.items()}
        t, valid = c["utime"], c["valid"].astype(bool)
        self._quality(t, valid, c["invalid_reasons"].astype(np.int64))
        self._figures(t, valid, c)
        self._plateaus(t[valid], {k: v[valid] for k, v in c.items()})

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

    def _figures(self, t, valid, c):
        cols = self.tl.columns(t)
        e = self.env
        e["depth"].add(cols, c["depth_m"])
        e["imean"].add(cols, np.where(valid, c["i_mean_m"], np.nan))
        e["bands"].add(cols, np.column_stack([c["dexterity_low_warning_m"], c["dexterity_low_critical_m"]]))
        e["visc"].add(cols, np.column_stack([c["viscosity_table_pa_s"], c["viscosity_pa_s"]]))
        tm, dry = c["tau_mod_nm"], c["tau_mod_dry_nm"]
        if self.torque is None:
            self.torque = Envelope(self.tl, tm.shape[1])
        with np.errstate(divide="ignore", invalid="ignore"):
            self.torque.add(cols, np.where(dry > 0, tm / dry, np.nan))
        d, im = c["depth_m"][valid], c["i_mean_m"][valid]
        ok = np.isfinite(d) & np.isfinite(im)
        di = np.clip(((d[ok] - DEPTH0_M) / DEPTH_BIN_M).astype(np.int64), 0, DEPTH_BINS - 1)
        ii = np.clip((im[ok] / IMEAN_BIN_M).astype(np.int64), 0, IMEAN_BINS - 1)
        u, n = np.unique(di * IMEAN_BINS + ii, return_counts=True)
        self.hist.ravel()[u] += n.astype(np.int32)

    def _plateaus(self, t, c):
        js = self._match(t)
        nj = js.shape[1] // 3
        with np.errstate(invalid="ignore"):
            rest = np.all(np.abs(js[:, nj:2 * nj]) < REST_RAD_S, axis=1)
        rows = np.column_stack([t.astype(float), c["i_mean_m"], c["pressure_mpa"], c["depth_m"], js])
        self.plateaus.add(t, c["pressure_mpa"], c["depth_m"], c["oil"], rest, rows)

    def _actuator(self, c):
        a = c["confident"].astype(bool)
        self.confident += int(a.sum())
        if a.any():
            self.env["measured"].add(self.tl.columns(c["utime"][a]), c["viscosity_measured_pa_s"][a])

    def _alarm(self, datas):
        msgs = []
        for d in datas:
            try:
                msgs.append(self.types["ALARM"].decode(d))
            except (ValueError, struct.error):
                self.undecoded["ALARM"] += 1
        self.count["ALARM"] += len(msgs)
        self._times([m.utime for m in msgs])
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

    def last_dex(self):
        """The last DEXTERITY of the log (its oil and alarm settings label the figures)."""
        try:
            return None if self.last is None else self.types["DEXTERITY"].decode(self.last)
        except (ValueError, struct.error):
            return None

    def alarm_changes(self):
        return sorted(self.changes, key=lambda c: (c[0], c[1]))
