"""Signals of a record of any length on one time axis in bounded memory (dexmon report): a
fixed number of columns whose width doubles, adjacent pairs merged, whenever a sample falls
past the last one, so the record ends with between half and all of them used. Per column an
`Envelope` keeps the min and max of each series (drawn as a line at pixel resolution, every
spike kept), a `Coverage` the seconds of a condition (invalid output, a gap in the record).
"""
import numpy as np


class Timeline:
    """The shared axis: column k holds [t0 + k w, t0 + (k+1) w) us; t0 is the earliest time of
    the first call (a later call's earlier time goes to column 0)."""

    def __init__(self, ncols, width_us=1000):
        self.n, self.w, self.t0, self.t_max, self.parts = ncols + ncols % 2, width_us, None, None, []

    def register(self, part):
        self.parts.append(part)
        return self

    def columns(self, t_us):
        """Column of each time (int64 us), widening the columns as needed."""
        t_us = np.asarray(t_us, dtype=np.int64)
        if t_us.size == 0:
            return t_us
        if self.t0 is None:
            self.t0 = int(t_us.min())
        top = int(t_us.max())
        self.t_max = top if self.t_max is None else max(self.t_max, top)
        while self.t_max - self.t0 >= self.n * self.w:
            for p in self.parts:
                p.fold()
            self.w *= 2
        return np.maximum(t_us - self.t0, 0) // self.w

    def used(self):
        return 0 if self.t0 is None else int((self.t_max - self.t0) // self.w) + 1

    def centres_us(self):
        return self.t0 + (np.arange(self.used()) + 0.5) * self.w

    def edges_us(self, k):
        return self.t0 + k * self.w, self.t0 + (k + 1) * self.w


def _runs(cols, values):
    """cols sorted (stably) with the values, and the start of each run of one column."""
    if cols.size > 1 and np.any(cols[1:] < cols[:-1]):
        order = np.argsort(cols, kind="stable")
        cols, values = cols[order], values[order]
    starts = np.flatnonzero(np.r_[True, cols[1:] != cols[:-1]])
    return cols[starts], values, starts


class Envelope:
    """Min and max per column of `series` signals; NaN samples are left out, a column with
    none stays NaN (a break in the line)."""

    def __init__(self, timeline, series=1):
        self.tl = timeline.register(self)
        self.lo = np.full((series, timeline.n), np.nan)
        self.hi = np.full((series, timeline.n), np.nan)

    def add(self, cols, values):
        """values: one per column index, or one row of `series` per column index."""
        if len(cols) == 0:
            return
        v = np.asarray(values, dtype=float).reshape(len(cols), -1)
        u, v, starts = _runs(np.asarray(cols), v)
        with np.errstate(invalid="ignore"):
            self.lo[:, u] = np.fmin(self.lo[:, u], np.fmin.reduceat(v, starts, axis=0).T)
            self.hi[:, u] = np.fmax(self.hi[:, u], np.fmax.reduceat(v, starts, axis=0).T)

    def fold(self):
        h = self.lo.shape[1] // 2
        for a, f in ((self.lo, np.fmin), (self.hi, np.fmax)):
            a[:, :h] = f(a[:, 0::2], a[:, 1::2])
            a[:, h:] = np.nan

    def line(self, i=0):
        """(x in us, y) of a polyline through every column's min and max, NaN between runs."""
        n = self.tl.used()
        x = np.repeat(self.tl.centres_us(), 2)
        y = np.column_stack([self.lo[i, :n], self.hi[i, :n]]).ravel()
        return x, y

    def extreme(self, i=0, low=True):
        a = self.lo[i] if low else self.hi[i]
        return float(np.nanmin(a) if low else np.nanmax(a)) if np.isfinite(a).any() else None


class Coverage:
    """Seconds of a condition per column."""

    def __init__(self, timeline):
        self.tl = timeline.register(self)
        self.s = np.zeros(timeline.n)

    def add(self, cols, seconds):
        if len(cols):
            self.s += np.bincount(np.asarray(cols), weights=seconds, minlength=self.tl.n)[:self.tl.n]

    def add_span(self, t_a_us, t_b_us):
        """The span [t_a, t_b) spread over the columns it crosses."""
        ca, cb = (int(c) for c in self.tl.columns([t_a_us, t_b_us]))
        k = np.arange(ca, cb + 1)
        lo, hi = self.tl.edges_us(k)
        self.s[k] += np.maximum(np.minimum(hi, t_b_us) - np.maximum(lo, t_a_us), 0) / 1e6

    def fold(self):
        h = self.s.size // 2
        self.s[:h] = self.s[0::2] + self.s[1::2]
        self.s[h:] = 0

    def spans_us(self):
        """[(t_a, t_b)] of the runs of columns holding any of it."""
        n = self.tl.used()
        on = np.r_[False, self.s[:n] > 0, False]
        d = np.flatnonzero(on[1:] != on[:-1])
        return [(self.tl.edges_us(a)[0], self.tl.edges_us(b - 1)[1]) for a, b in zip(d[0::2], d[1::2])]
