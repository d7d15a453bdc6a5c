"""The pressure plateaus of a record, found in one pass in bounded memory (dexmon report).

A plateau is a run of valid DEXTERITY sets of one oil whose pressure stays within
0.2 MPa + 0.2 % of the run's first and without a gap over 2 s, held at least 5 s and flat:
its fitted pressure slope times its length is under half that tolerance (a slow descent
drifts through the tolerance and is no plateau). Runs of similar pressure one after the other
(a plateau interrupted by an invalid or missing stretch) are one plateau. Each keeps an evenly
thinned sample of its sets at rest (every |q̇| under 0.01 rad/s): the rows `Plateaus.add`
is given for them (utime, I_mean, pressure, depth, then the joint state), for the median
I_mean and the state `dexmon eval` checks.
"""
import numpy as np

MIN_S = 5.0
GAP_S = 2.0
REST_RAD_S = 0.01
KEEP = 512
MAX_PLATEAUS = 100


def tol_mpa(p_mpa):
    return 0.2 + 0.002 * abs(p_mpa)


class Thinned:
    """Every k-th row of a stream, k doubling whenever more than `keep` are held."""

    def __init__(self, keep=KEEP):
        self.keep, self.k, self.seen, self.idx, self.rows = keep, 1, 0, np.zeros(0, np.int64), None

    def add(self, rows):
        i = np.arange(self.seen, self.seen + len(rows))
        self.seen += len(rows)
        m = i % self.k == 0
        self.idx = np.r_[self.idx, i[m]]
        self.rows = rows[m] if self.rows is None else np.vstack([self.rows, rows[m]])
        while len(self.idx) > self.keep:
            self.k *= 2
            m = self.idx % self.k == 0
            self.idx, self.rows = self.idx[m], self.rows[m]

    def merge(self, other):
        if other.rows is None:
            return
        rows = other.rows if self.rows is None else np.vstack([self.rows, other.rows])
        while len(rows) > self.keep:
            rows = rows[::2]
        self.rows, self.idx = rows, np.arange(len(rows)) * 0
        self.seen += other.seen


class Plateau:
    def __init__(self, t_us, p_mpa, oil):
        self.t_a = self.t_b = int(t_us)
        self.p_ref, self.oil = float(p_mpa), oil
        self.n = self.rest_n = 0
        self.s = np.zeros(6)  # sums of t (s from t_a), p, t^2, t p, depth, 1
        self.rest = Thinned()

    def absorb(self, t_us, p, depth, rest, rows):
        if len(t_us) == 0:
            return
        t = (t_us - self.t_a) / 1e6
        self.s += [t.sum(), p.sum(), (t * t).sum(), (t * p).sum(), depth.sum(), len(t)]
        self.n += len(t)
        self.t_b = max(self.t_b, int(t_us.max()))
        if rest.any():
            self.rest.add(rows[rest])
            self.rest_n += int(rest.sum())

    def duration_s(self):
        return (self.t_b - self.t_a) / 1e6

    def flat(self):
        st, sp, stt, stp, _, n = self.s
        den = n * stt - st * st
        slope = (n * stp - st * sp) / den if den > 0 else 0.0
        return abs(slope) * self.duration_s() < tol_mpa(self.p_ref) / 2

    def pressure_mpa(self):
        return self.s[1] / self.s[5]

    def depth_m(self):
        return self.s[4] / self.s[5]

    def median_rest(self):
        """The sample row of the median I_mean at rest, or None."""
        r = self.rest.rows
        return None if r is None or not len(r) else r[np.argsort(r[:, 1], kind="stable")[len(r) // 2]]

    def merge(self, other):
        self.s[[1, 4, 5]] += other.s[[1, 4, 5]]
        self.n += other.n
        self.rest_n += other.rest_n
        self.t_b = other.t_b
        self.rest.merge(other.rest)


def first_true(bad, a, n):
    """The first index in [a, n) where bad(a, b) (a mask of [a, b)) holds, else n; windows
    double so a long run costs its length."""
    w = 64
    while a < n:
        b = min(n, a + w)
        m = bad(a, b)
        if m.any():
            return a + int(np.argmax(m))
        a, w = b, w * 2
    return n


class Plateaus:
    def __init__(self):
        self.cur, self.done, self.last_t = None, [], None

    def add(self, t_us, p, depth, oil, rest, rows):
        """One batch of valid sets in time order; oil: an array of names; rows: one row a set."""
        n = len(t_us)
        if n == 0:
            return
        prev = t_us[0] if self.last_t is None else self.last_t
        gap = np.diff(np.r_[prev, t_us]) > GAP_S * 1e6
        self.last_t = int(t_us[-1])
        i = 0
        while i < n:
            start = i
            if self.cur is None:
                self.cur, start = Plateau(t_us[i], p[i], oil[i]), i + 1
            c = self.cur
            j = first_true(lambda a, b: (np.abs(p[a:b] - c.p_ref) > tol_mpa(c.p_ref)) | (oil[a:b] != c.oil)
                           | gap[a:b], start, n)
            c.absorb(t_us[i:j], p[i:j], depth[i:j], rest[i:j], rows[i:j])
            if j < n:
                self._close()
            i = j

    def _close(self):
        c, self.cur = self.cur, None
        if c.duration_s() < MIN_S or not c.flat():
            return
        last = self.done[-1] if self.done else None
        if last and last.oil == c.oil and abs(last.pressure_mpa() - c.pressure_mpa()) < tol_mpa(c.p_ref):
            last.merge(c)
            return
        self.done.append(c)
        if len(self.done) > MAX_PLATEAUS:
            shortest = min(range(len(self.done) - 1), key=lambda k: self.done[k].duration_s())
            del self.done[shortest]

    def finish(self):
        if self.cur is not None:
            self._close()
        return self.done
