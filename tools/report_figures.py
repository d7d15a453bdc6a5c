"""dexmon report's figures (matplotlib, Agg): drawn from dive_scan's per-column envelopes on a
UTC time axis, each a PNG for the page. Where the output was invalid the figure is veiled in
purple (INVALID), where the record holds no DEXTERITY in grey with the word STALE, as the
operator's views mark them.
"""
import base64
import io
from datetime import datetime, timezone

import matplotlib

matplotlib.use("Agg")
import matplotlib.dates as mdates  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker as mticker  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

import dive_scan  # noqa: E402

WIDTH_IN, DPI = 11.0, 90
NCOLS = 2 * int(WIDTH_IN * DPI)  # envelope columns: at least one per pixel of the widest figure
INVALID, STALE = "#8000a0", "#9a9a9a"  # the spy plugins' INVALID purple; STALE an opaque grey
STATE = {0: "NORMAL", 1: "UNACKED", 2: "ACKED", 3: "RTN_UNACKED", 4: "LATCHED", 5: "SHELVED", 6: "SUPPRESSED",
         7: "OUT_OF_SERVICE"}
STATE_COLOR = {1: "#d62728", 2: "#ff7f0e", 3: "#bcbd22", 4: "#9467bd", 5: "#17becf", 6: "#c7c7c7", 7: "#7f7f7f"}
EPOCH = mdates.date2num(datetime(1970, 1, 1, tzinfo=timezone.utc))


def last(scan, name, default):
    """A field of the record's last DEXTERITY (its oil, its alarm settings)."""
    m = scan.last_dex()
    return getattr(m, name) if m is not None else default


def dates(t_us):
    return np.asarray(t_us, dtype=float) / 86400e6 + EPOCH


def png(fig):
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=DPI)
    plt.close(fig)
    return base64.b64encode(buf.getvalue()).decode()


def time_axis(ax, scan, label=True):
    ax.set_xlim(dates(scan.t_first), dates(max(scan.t_last, scan.t_first + 1000)))
    loc = mdates.AutoDateLocator(tz=timezone.utc)
    ax.xaxis.set_major_locator(loc)
    ax.xaxis.set_major_formatter(mdates.ConciseDateFormatter(loc, tz=timezone.utc))
    if label:
        ax.set_xlabel("time (UTC)")


def veils(ax, scan, legend=True):
    """INVALID and STALE spans over the whole height of ax."""
    for k, (a, b) in enumerate(scan.invalid.spans_us()):
        ax.axvspan(dates(a), dates(b), color=INVALID, alpha=0.3, lw=0, zorder=0.5,
                   label="INVALID (output not valid)" if k == 0 and legend else None)
    x0, x1 = ax.get_xlim()
    for k, (a, b) in enumerate(scan.stale.spans_us()):
        ax.axvspan(dates(a), dates(b), color=STALE, alpha=1.0, lw=0, zorder=5,
                   label="STALE (no DEXTERITY in the record)" if k == 0 and legend else None)
        if dates(b) - dates(a) > 0.02 * (x1 - x0):
            ax.text((dates(a) + dates(b)) / 2, 0.5, "STALE", transform=ax.get_xaxis_transform(), ha="center",
                    va="center", rotation=90, color="white", fontsize=9, fontweight="bold", zorder=6)


def line(ax, env, i=0, **kw):
    x, y = env.line(i)
    return ax.plot(dates(x), y, **kw)


def imean_time(scan):
    e = scan.env
    fig, ax = plt.subplots(2, 1, figsize=(WIDTH_IN, 6), sharex=True, gridspec_kw={"height_ratios": [1, 2]})
    line(ax[0], e["depth"], color="#1f77b4", lw=1)
    ax[0].invert_yaxis()
    ax[0].set_ylabel("depth (m)")
    top = max(0.6, 1.1 * (e["imean"].extreme(low=False) or 0))
    x = dates(scan.tl.centres_us())
    n = len(x)
    warn, crit = e["bands"].hi[0, :n], e["bands"].hi[1, :n]
    if np.nanmax(crit, initial=0) > 0:
        ax[1].fill_between(x, 0, crit, step="mid", color="#d62728", alpha=0.15, lw=0, label="DEXTERITY_LOW critical "
                           f"(< {last(scan, 'dexterity_low_critical_m', np.nan):g} m at the end)")
    if np.nanmax(warn, initial=0) > 0:
        ax[1].fill_between(x, np.fmax(crit, 0), warn, step="mid", color="#ff7f0e", alpha=0.15, lw=0,
                           label=f"DEXTERITY_LOW warning (< {last(scan, 'dexterity_low_warning_m', np.nan):g} m "
                           "at the end)")
    line(ax[1], e["imean"], color="k", lw=0.8, label="I_mean (valid sets)")
    for a in ax:
        veils(a, scan, legend=a is ax[1])
        time_axis(a, scan, label=a is ax[1])
    ax[1].set_ylim(0, top)
    ax[1].set_ylabel("I_mean (m)")
    ax[1].legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    return png(fig)


def imean_depth(scan, paper):
    d, i = np.nonzero(scan.hist)
    depth = dive_scan.DEPTH0_M + (d + 0.5) * dive_scan.DEPTH_BIN_M
    im = (i + 0.5) * dive_scan.IMEAN_BIN_M
    fig, ax = plt.subplots(figsize=(8, 5))
    ax.plot(depth, im, ".", ms=2, color="k", alpha=0.4, label="dexmond (valid sets)")
    for oil, mk, lab in ((True, "o", "paper Table 2, oil-compensated"), (False, "s", "paper Table 2, no oil")):
        pts = [(dep, v) for (dep, o), v in (paper or {}).items() if o == oil]
        if pts:
            ax.plot(*zip(*pts), mk, ms=9, mfc="none", mew=2, color="#2ca02c", label=lab)
    ax.set_xlabel("depth (m)")
    ax.set_ylabel("I_mean (m)")
    ax.set_ylim(0, max(0.6, 1.1 * float(im.max(initial=0))))
    ax.legend(fontsize=8)
    fig.tight_layout()
    return png(fig)


def viscosity(scan):
    e = scan.env
    fig, ax = plt.subplots(figsize=(WIDTH_IN, 3.6))
    ax.set_yscale("log")
    ax.yaxis.set_minor_formatter(mticker.LogFormatterSciNotation(labelOnlyBase=False, minor_thresholds=(2, 0.5)))
    line(ax, e["visc"], 0, color="#8c564b", lw=1.2, label=f"table μ(p, T) ({last(scan, 'oil', '?')})")
    line(ax, e["visc"], 1, color="k", lw=0.8, ls="--", label="used by the model")
    if scan.confident:
        x, y = e["measured"].line()
        ax.plot(dates(x), y, ".", ms=3, color="#17becf", label="measured (confident)")
    veils(ax, scan)
    time_axis(ax, scan)
    ax.set_ylabel("dynamic viscosity (Pa·s)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return png(fig)


def torque(scan):
    fig, ax = plt.subplots(figsize=(WIDTH_IN, 3.6))
    for j in range(scan.torque.lo.shape[0]):
        line(ax, scan.torque, j, lw=0.9, label=f"joint {j + 1}")
    f = last(scan, "torque_bound_fraction", 0)
    if f > 0:
        ax.axhline(f, color="#d62728", ls="--", lw=1, label=f"TORQUE_BOUND_EXHAUSTED ({f:g})")
    veils(ax, scan)
    time_axis(ax, scan)
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("τ_mod / τ_mod,dry")
    ax.legend(fontsize=8, ncol=4)
    fig.tight_layout()
    return png(fig)


def alarm_spans(scan, changes):
    """{(name, instance): [(t_a, t_b, state)]} of the non-normal states."""
    spans, cur = {}, {}
    for c in changes:
        k = (c[2], c[3])
        spans.setdefault(k, [])
        if k in cur:
            ta, s = cur.pop(k)
            spans[k].append((ta, c[0], s))
        if c[5] != 0:
            cur[k] = (c[0], c[5])
    for k, (ta, s) in cur.items():
        spans[k].append((ta, scan.t_last, s))
    return spans


def alarms(scan, changes):
    spans = alarm_spans(scan, changes)
    keys = sorted(spans)
    fig, ax = plt.subplots(figsize=(WIDTH_IN, 1.2 + 0.3 * max(len(keys), 1)))
    least = (scan.t_last - scan.t_first) * 2e-3
    for y, k in enumerate(keys):
        for ta, tb, s in spans[k]:
            ax.barh(y, dates(max(tb, ta + least)) - dates(ta), left=dates(ta), color=STATE_COLOR.get(s, "#7f7f7f"),
                    height=0.7)
    ax.set_yticks(range(len(keys)), [f"{n} #{i}" if i >= 0 else n for n, i in keys], fontsize=7)
    veils(ax, scan, legend=False)
    time_axis(ax, scan)
    ax.legend(handles=[Patch(color=c, label=STATE[s]) for s, c in STATE_COLOR.items()]
              + [Patch(color=STALE, label="STALE")], fontsize=7, ncol=8, loc="lower center",
              bbox_to_anchor=(0.5, 1.0))
    fig.tight_layout()
    return png(fig)


def bus(st):
    ids = [f"0x{c:03X}" for c in st.can_id]
    cols = [("ok", st.frames_ok, "#2ca02c"), ("ok, some lost", st.frames_ok_some_lost, "#bcbd22"),
            ("lost", st.frames_lost, "#ff7f0e"), ("repeated", st.frames_repeated, "#9467bd"),
            ("wrong CRC", st.frames_wrong_crc, "#d62728"), ("invalid", st.frames_invalid, "#7f7f7f")]
    fig, ax = plt.subplots(figsize=(WIDTH_IN, 3.6))
    x = np.arange(len(ids))
    bottom = np.zeros(len(ids))
    for lab, v, c in cols:
        v = np.array(v, dtype=float)
        ax.bar(x, v, bottom=bottom, color=c, label=lab)
        bottom += v
    ax.set_xticks(x, ids, rotation=90, fontsize=7)
    ax.set_ylabel("frames")
    ax.set_yscale("symlog")
    ax.legend(fontsize=8, ncol=6)
    fig.tight_layout()
    return png(fig), {lab: int(sum(v)) for lab, v, _ in cols}
