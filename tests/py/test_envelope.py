"""tools/envelope.py, the report's bounded plotting memory: after any number of widenings each
column's min and max (and seconds of a condition) equal those computed directly from every
sample of that column's time span; batches in any order give the same columns."""
import os
import sys

import numpy as np
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "tools"))
from envelope import Coverage, Envelope, Timeline  # noqa: E402


def brute(t, v, t0, w, n):
    """Per column [t0 + k w, t0 + (k+1) w): min and max of v (NaN left out), NaN when empty."""
    k = (t - t0) // w
    lo, hi = np.full(n, np.nan), np.full(n, np.nan)
    for c in range(n):
        x = v[(k == c) & np.isfinite(v)]
        if x.size:
            lo[c], hi[c] = x.min(), x.max()
    return lo, hi


@pytest.mark.parametrize("seconds,batch,shuffle", [(0.5, 1000, False), (37.0, 977, False), (3600.0, 5000, True)])
def test_envelope_equals_every_sample(seconds, batch, shuffle):
    rng = np.random.default_rng(7)
    n = int(seconds * 500)
    t = 1_765_000_000_000_000 + np.cumsum(rng.integers(1500, 2500, n))
    v = np.sin(np.arange(n) / 300.0) + rng.normal(0, 0.1, n)
    v[rng.random(n) < 0.01] = np.nan
    spikes = rng.integers(0, n, 20)
    v[spikes] += 5.0
    tl = Timeline(200)
    env, cov = Envelope(tl, 2), Coverage(tl)
    idx = [np.arange(a, min(n, a + batch)) for a in range(0, n, batch)]
    if shuffle:
        idx = [idx[0]] + [idx[i] for i in rng.permutation(np.arange(1, len(idx)))]
    for i in idx:
        cols = tl.columns(t[i])
        env.add(cols, np.column_stack([v[i], -v[i]]))
        cov.add(cols, np.full(len(i), 0.002))
    used = tl.used()
    assert used <= 200 and (tl.w == 1000 or used > 100)  # widened: half to all of the columns used
    lo, hi = brute(t, v, tl.t0, tl.w, used)
    np.testing.assert_array_equal(env.lo[0, :used], lo)
    np.testing.assert_array_equal(env.hi[0, :used], hi)
    np.testing.assert_array_equal(env.lo[1, :used], -hi)
    counts = np.bincount((t - tl.t0) // tl.w, minlength=used)
    np.testing.assert_allclose(cov.s[:used], counts * 0.002)
    x, y = env.line()
    assert len(x) == len(y) == 2 * used and np.nanmax(y) == np.nanmax(v)  # every spike on the line


def test_envelope_coverage_span_split_over_columns():
    tl = Timeline(10, width_us=1000)
    cov = Coverage(tl)
    tl.columns([0])
    cov.add_span(2500, 7250)
    np.testing.assert_allclose(cov.s[:8], [0, 0, 500e-6, 1e-3, 1e-3, 1e-3, 1e-3, 250e-6])
    assert cov.spans_us() == [(2000, 8000)]
    tl.columns([25_000])  # widened twice: 4000 us columns
    np.testing.assert_allclose(cov.s[:3], [1.5e-3, 3.25e-3, 0])
