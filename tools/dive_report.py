#!/usr/bin/env python3
"""dexmon report's page: one self-contained HTML file of a recorded dive or tank run from an
LCM event log of dexmond's messages (its recorder or lcm-logger), every figure a PNG embedded
as base64. Runs with Debian's python3, numpy and matplotlib, in one pass over the log in
bounded memory (dive_scan.py): the framing read by lcm_log.py, the messages decoded by
lcm_columns.py from the .lcm layouts beside lcm-gen's Python types (--types).

Parts, each from the channels it needs (a channel is recognised by the end of its name, so any
prefix works; a part whose channel is missing is left out with a note): I_mean against time,
with DEXTERITY_LOW's bands as dexmond published them, and against depth (DEXTERITY); viscosity,
table / used / measured (DEXTERITY, ACTUATOR); torque bounds tau_mod / tau_mod_dry per joint
(DEXTERITY); the alarm timeline and every change with its cause and operator (ALARM); bus health
and data quality, gaps in the record (STATUS, DEXTERITY); I_mean per pressure plateau against
`dexmon eval` of the same state (DEXTERITY, JOINT_STATE), and against the paper's Table 2 when
the record is a tank run (plateaus at three or more of Table 2's depths) or with --paper-table.
Each figure is a <figure id="fig-NAME" data-figure="NAME">.

A log cut inside an event (a recorder killed) or with a broken event header is read up to
there with a one-line warning naming the byte offset; --strict makes it exit 2 instead.
Exit 0; 1 when the report cannot be made (output directory, types, modules); 2 on a log that
cannot be read or is not an LCM log, has no dexmon message, or is damaged with --strict.
Every error is one line on stderr.

usage: dive_report.py LOG --out DIR --types DIR --config YAML --paper CSV --dexmon BIN
                      [--paper-table] [--strict]
"""
import argparse
import base64
import csv
import html
import json
import math
import os
import subprocess
import sys
import time
import traceback
from datetime import datetime, timezone

import lcm_log

SEVERITY = {0: "none", 1: "advisory", 2: "warning", 3: "critical"}
CAUSE = {0: "condition", 1: "ack", 2: "shelve", 3: "unshelve", 4: "shelve expired", 5: "out of service",
         6: "return to service", 7: "suppressed", 8: "unsuppressed", 9: "disabled"}
BUS = {0: "error active (normal)", 1: "error warning", 2: "error passive", 3: "bus off", 4: "unknown"}
NMT = {0: "boot-up", 4: "stopped", 5: "operational", 127: "pre-operational", -1: "never seen"}
MAX_ROWS = 2000  # rows of the alarm-change and gap tables
PLATEAU_ROWS = 30
TANK_DEPTHS = 3  # Table 2 depths a tank run's plateaus hold


class Fail(Exception):
    def __init__(self, code, text):
        super().__init__(text)
        self.code = code


def utc(t_us, date=False):
    """A time (us since the epoch) in UTC: 2025-12-06 05:46:40 with the date, else 05:46:40.002."""
    d = datetime.fromtimestamp(t_us / 1e6, tz=timezone.utc)
    return d.strftime("%Y-%m-%d %H:%M:%S") if date else d.strftime("%H:%M:%S.%f")[:-3]


def span_text(s):
    """A duration in words: 6.2 s, 2 min 06 s, 2 h 00 min 00 s (to the nearest second)."""
    if s < 59.95:
        return f"{max(0.0, s):.1f} s"
    n = int(round(s))
    h, m = n // 3600, n % 3600 // 60
    return f"{h} h {m:02d} min {n % 60:02d} s" if h else f"{m} min {n % 60:02d} s"


def fmt(x, n=4):
    return "—" if x is None or (isinstance(x, float) and not math.isfinite(x)) else f"{x:.{n}g}"


def table(head, rows, classes=()):
    """An HTML table; classes: a CSS class (or None) per row."""
    h = "".join(f"<th>{html.escape(str(x))}</th>" for x in head)
    cls = list(classes) + [None] * (len(rows) - len(classes))
    b = "".join((f'<tr class="{c}">' if c else "<tr>") + "".join(f"<td>{html.escape(str(x))}</td>" for x in r)
                + "</tr>" for r, c in zip(rows, cls))
    return f"<table><tr>{h}</tr>{b}</table>"


def figure(fid, b64, caption):
    """A figure of the page: found by its id or data-figure (a browser test), sized from its
    PNG's header so the layout does not wait for the image."""
    ihdr = base64.b64decode(b64[:44])
    w, h = int.from_bytes(ihdr[16:20], "big"), int.from_bytes(ihdr[20:24], "big")
    return (f'<figure id="fig-{fid}" data-figure="{fid}"><img alt="{fid}" width="{w}" height="{h}" '
            f'src="data:image/png;base64,{b64}"><figcaption>{html.escape(caption)}</figcaption></figure>')


class Page:
    """The report's parts from a finished scan."""

    def __init__(self, scan, args, paper, damage):
        import report_figures
        self.s, self.a, self.paper, self.damage, self.fig = scan, args, paper, damage, report_figures
        self.with_date = utc(scan.t_first, True)[:10] != utc(scan.t_last, True)[:10]

    def t(self, t_us):
        return utc(t_us, self.with_date)

    def missing(self, *need):
        gone = [n for n in need if not self.s.count[n]]
        return (f'<p class="missing">Not in this log: {", ".join("…" + n for n in gone)}; this part is left out.</p>'
                if gone else "")

    def have(self, *need):
        return all(self.s.count[n] for n in need)

    def imean(self, table2):
        f = self.fig
        out = figure("imean_time", f.imean_time(self.s), "I_mean and depth against time; bands: DEXTERITY_LOW's "
                     "thresholds as dexmond published them; purple: INVALID; grey: STALE, a gap in the record.")
        cap = "I_mean against depth" + (" with the paper's Table 2 points." if table2 else ".")
        return out + figure("imean_depth", f.imean_depth(self.s, self.paper if table2 else None), cap)

    def viscosity(self):
        s = self.s
        note = (f"{s.confident} confident measured estimates" if s.count["ACTUATOR"]
                else "not in this log: …ACTUATOR, no measured viscosity")
        return figure("viscosity", self.fig.viscosity(s), f"The oil's viscosity: table, used, measured ({note}).")

    def torque(self):
        low = [self.s.torque.extreme(j) for j in range(self.s.torque.lo.shape[0])]
        return figure("torque", self.fig.torque(self.s), "Torque bounds: each joint's τ_mod against its dry bound. "
                      "Lowest: " + ", ".join(f"J{j + 1} {fmt(v, 2)}" for j, v in enumerate(low)) + ".")

    def alarms(self):
        s, ch = self.s, self.s.alarm_changes()
        out = figure("alarms", self.fig.alarms(s, ch), "Alarm timeline: each alarm's ISA-18.2 state; grey: STALE.")
        rows = [(c[0], (self.t(c[0]), c[2] + (f" #{c[3]}" if c[3] >= 0 else ""), SEVERITY.get(c[4], c[4]),
                        self.fig.STATE.get(c[5], c[5]), CAUSE.get(c[6], c[6]),
                        c[7] or ("—" if c[6] == 0 else "(unauthenticated)"), f"{c[8]:.4g} / {c[9]:.4g} {c[10]}",
                        c[11]), None) for c in ch]
        head = ["UTC", "alarm", "severity", "state after", "cause", "operator", "value / threshold", "text"]
        acts = [r for _, r, _ in rows if r[4] != "condition"][:MAX_ROWS]
        out += f"<h3>Operators' actions ({len(acts)})</h3>" + (
            table(head, acts) if acts else "<p>No operator acknowledged, shelved or took an alarm out of service.</p>")
        stale = [(a, (self.t(a), "STALE", "", "", "no DEXTERITY in the record", "", "", f"for {span_text((b - a) / 1e6)}"),
                  "stale") for a, b, _ in s.gaps if b - a >= 1e6]
        merged = sorted(rows + stale, key=lambda x: x[0])[:MAX_ROWS]
        n = len(ch) + s.changes_dropped
        out += f"<h3>Every alarm change ({n})</h3>" + table(head, [r for _, r, _ in merged], [c for _, _, c in merged])
        more = n - len([m for m in merged if m[2] is None])
        return out + (f"<p>{more} more changes not listed (dexmon alarms history has them all).</p>" if more > 0 else "")

    def bus(self):
        st = self.s.last_status()
        if st is None:
            return '<p class="missing">The last STATUS does not decode; this part is left out.</p>'
        b64, tot = self.fig.bus(st)
        out = figure("bus", b64, f"Frames per CAN id by E2E verdict (the last STATUS, {self.t(st.utime)} UTC).")
        rows = [("source", st.source), ("protocol", st.protocol), ("dexmond version", st.version), ("frames read", st.frames_total), ("unknown id", st.frames_unknown_id),
                ("malformed log lines", st.malformed_lines), ("kernel drops", st.kernel_drops),
                ("CAN error frames", st.bus_errors), ("bus state", BUS.get(st.bus_state, st.bus_state)),
                ("interface reopens", st.interface_reopens), ("timestamp faults", st.timestamp_faults),
                ("clock steps bridged", st.clock_steps), ("sample sets", st.sample_sets),
                ("partial sets", st.sample_sets_partial), ("evaluations", st.evaluations),
                ("latency p50 / p99 / max (us)", f"{st.latency_p50_us:.0f} / {st.latency_p99_us:.0f} / "
                                                 f"{st.latency_max_us:.0f}"),
                ("journal writes / failures", f"{st.journal_writes} / {st.journal_write_failures}")]
        rows += [(f"E2E {k}", v) for k, v in tot.items()]
        lost, awaited = list(st.node_lost), list(st.node_awaited)  # lcm-gen's Python gives boolean arrays as maps
        nodes = [(n, NMT.get(st.node_nmt_state[i], f"unknown ({st.node_nmt_state[i]})"),
                  "lost" if lost[i] else ("never heard" if awaited[i] else "ok")) for i, n in enumerate(st.node_id)]
        return (out + table(["bus", "value"], rows) + "<h3>Nodes at the end</h3>"
                + table(["node", "NMT state", "heartbeat"], nodes))

    def quality(self):
        import dive_scan
        s, q = self.s, self.s.q
        bound = min(dive_scan.GAP_PERIODS * (s.period_us or 0), dive_scan.GAP_MAX_S * 1e6) / 1e3
        rows = [("DEXTERITY sets", q["sets"]), ("valid", q["valid"]),
                ("period (median interval)", f"{(s.period_us or 0) / 1e3:.4g} ms"),
                ("recorded time", f"{q['recorded_s']:.2f} s"), ("invalid time", f"{q['invalid_s']:.2f} s"),
                ("STALE: gaps in the record", f"{q['gaps']} (no DEXTERITY for over {bound:.4g} ms), "
                                              f"{q['gap_s']:.2f} s in all")]
        classes = [None] * 5 + ["stale" if q["gaps"] else None]
        for b, name in enumerate(dive_scan.REASONS):
            if q["reason_n"][b]:
                rows.append((f"invalid: {name}", f"{q['reason_n'][b]} sets, {q['reason_s'][b]:.2f} s"))
        out = table(["data quality", "value"], rows, classes)
        if s.gaps:
            g = [(self.t(a), self.t(b), span_text((b - a) / 1e6), n or "") for a, b, n in s.gaps[:MAX_ROWS]]
            out += (f"<h3>Gaps in the record: STALE ({q['gaps']})</h3>"
                    + table(["from (UTC)", "to (UTC)", "no DEXTERITY for", "isolated sets inside"], g,
                            ["stale"] * len(g)))
            if q["gaps"] > len(g):
                out += f"<p>{q['gaps'] - len(g)} more gaps not listed.</p>"
        return out

    def eval_same(self, row, oil):
        """I_mean of `dexmon eval` at a plateau row's state (utime, I_mean, p, depth, q, qd, qdd)."""
        nj = (len(row) - 4) // 3
        q, qd, qdd = row[4:4 + nj], row[4 + nj:4 + 2 * nj], row[4 + 2 * nj:]
        c6 = lambda v: ",".join("%.17g" % x for x in v)  # noqa: E731
        r = subprocess.run([self.a.dexmon, "eval", "--config", self.a.config, "--q", c6(math.degrees(x) for x in q),
                            "--qd", c6(qd), "--qdd", c6(qdd), "--pressure-mpa", "%.17g" % row[2], "--oil", oil,
                            "--json"], capture_output=True, text=True)
        return json.loads(r.stdout)["i_mean_m"] if r.returncode == 0 else None

    def plateaus(self, plats, table2, tank):
        period_s = (self.s.period_us or 0) / 1e6
        shown = sorted(sorted(plats, key=lambda p: -p.duration_s())[:PLATEAU_ROWS], key=lambda p: p.t_a)
        rows = []
        for p in shown:
            rest_s, row = p.rest_n * period_s, p.median_rest()
            med = same = None
            if row is not None and rest_s >= 1.0:
                med, same = float(row[1]), self.eval_same(row, p.oil)
            cells = [self.t(p.t_a), span_text(p.duration_s()), f"{p.depth_m():.0f} m", f"{p.pressure_mpa():.3g} MPa",
                     p.oil, span_text(rest_s), "—" if med is None else f"{med:.4f} m", fmt(same),
                     "—" if None in (med, same) else f"{med - same:.1e}"]
            if table2:
                pap = paper_value(self.paper, p.depth_m(), p.oil)
                cells += [fmt(pap, 2), "—" if None in (med, pap) else f"{med - pap:+.3f}"]
            rows.append(cells)
        if not rows:
            return "<p>No plateau: the pressure was not held for 5 s.</p>" + self.table2_note(table2, tank)
        head = ["from (UTC)", "held", "depth", "pressure", "oil", "at rest", "dexmond, median at rest",
                "dexmon eval, same state (m)", "dexmond − eval"]
        head += ["paper Table 2 (m)", "dexmond − paper (m)"] if table2 else []
        more = f"<p>The {PLATEAU_ROWS} longest of {len(plats)} plateaus.</p>" if len(plats) > len(shown) else ""
        return table(head, rows) + more + self.table2_note(table2, tank)

    def table2_note(self, table2, tank):
        if not self.paper:
            where = f"at {html.escape(self.a.paper)}" if self.a.paper else "installed"
            return f'<p class="missing">The paper\'s Table 2 is not {where}.</p>'
        if table2 and not tank:
            return "<p>The paper's Table 2 is compared on request (--paper-table): this record is no tank run.</p>"
        if not table2:
            return (f"<p>The paper's Table 2 is not compared: this record is no tank run (its pressure plateaus "
                    f"hold fewer than {TANK_DEPTHS} of Table 2's depths); --paper-table compares it anyway.</p>")
        return ""

    def head(self):
        s, a = self.s, self.a
        counts = ", ".join(f"{n} {s.names.get(k, k)}" for k, n in s.count.items() if n)
        bad = ", ".join(f"{n} {k}" for k, n in s.undecoded.items() if n)
        end = utc(s.t_last, True) if self.with_date else utc(s.t_last, True)[11:]
        out = (f"<h1>dexmon report: {html.escape(os.path.basename(a.log))}</h1>"
               f'<p id="when">Recorded {utc(s.t_first, True)} to {end} UTC ({span_text((s.t_last - s.t_first) / 1e6)})'
               f"</p><p>{html.escape(counts)}.</p>")
        if bad:
            out += f'<p class="warning">Not decodable (another type on the channel, or damaged): {html.escape(bad)}.</p>'
        if self.damage:
            d = self.damage
            out += (f'<p class="warning" id="damage">The log stops early: event #{d.event} at byte {d.offset} is '
                    f"{html.escape(d.what)}; this report covers the {d.event - 1} events before it.</p>")
        return out

    def html(self, plats, table2, tank):
        parts = []
        sec = lambda title, body: parts.append(f"<h2>{html.escape(title)}</h2>{body}")  # noqa: E731
        dex, miss = self.have("DEXTERITY"), self.missing
        sec("Dynamic dexterity", self.imean(table2) if dex else miss("DEXTERITY"))
        sec("Viscosity of the oil", self.viscosity() if dex else miss("DEXTERITY"))
        sec("Torque bounds", self.torque() if dex else miss("DEXTERITY"))
        sec("Alarms", self.alarms() if self.have("ALARM") else miss("ALARM"))
        sec("Bus health", self.bus() if self.have("STATUS") else miss("STATUS"))
        sec("Data quality", self.quality() if dex else miss("DEXTERITY"))
        sec("I_mean per pressure plateau", self.plateaus(plats, table2, tank) if self.have("DEXTERITY", "JOINT_STATE")
            else miss("DEXTERITY", "JOINT_STATE"))
        style = ("body{font-family:sans-serif;margin:20px;max-width:1100px}table{border-collapse:collapse;margin:8px 0}"
                 "td,th{border:1px solid #bbb;padding:2px 6px;font-size:12px}.missing,.warning{color:#a00}"
                 "tr.stale td{background:#9a9a9a;color:#fff;font-weight:bold}figure{margin:12px 0}"
                 "figure img{display:block}")
        return (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>dexmon report</title><style>{style}"
                f"</style></head><body>{self.head()}{''.join(parts)}</body></html>")


def read_paper(path):
    """{(depth_m, oil-compensated): I_mean} of Table 2, or {} with a warning."""
    rows = {}
    if not path:
        print("dexmon report: warning: the paper's Table 2 (table2_dexterity_vs_depth.csv) is not installed",
              file=sys.stderr)
        return {}
    try:
        with open(path) as f:
            for r in csv.DictReader(f):
                rows[(int(r["depth_m"]), r["compensating_oil"] == "yes")] = float(r["dynamic_dexterity_measure_m"])
    except (OSError, KeyError, ValueError) as e:
        print(f"dexmon report: warning: {path}: {getattr(e, 'strerror', None) or e}: no Table 2", file=sys.stderr)
        return {}
    return rows


def paper_value(paper, depth_m, oil):
    """Table 2's I_mean at the depth (within 50 m or 5 %) for the oil, or None."""
    near = [(abs(dep - depth_m), v) for (dep, comp), v in paper.items() if comp == (oil != "none")]
    return min(near)[1] if near and min(near)[0] <= max(50, 0.05 * abs(depth_m)) else None


def is_tank(plats, paper):
    """A tank run: its plateaus hold at least TANK_DEPTHS of Table 2's depths."""
    held = set()
    for p in plats:
        for (dep, comp), _ in paper.items():
            if comp == (p.oil != "none") and abs(dep - p.depth_m()) <= max(50, 0.05 * dep):
                held.add(dep)
    return len(held) >= TANK_DEPTHS


class Progress:
    """A line on stderr, rewritten twice a second, when stderr is a terminal."""

    def __init__(self, path, size):
        self.on, self.path, self.size = sys.stderr.isatty(), path, max(size, 1)
        self.t0 = self.next = time.monotonic()
        self.shown = False

    def show(self, done, what=None):
        now = time.monotonic()
        if not self.on or (now < self.next and what is None):
            return
        self.next = now + 0.5
        text = what or (f"{self.path}: {done / 1e6:.0f} of {self.size / 1e6:.0f} MB read "
                        f"({100 * done / self.size:.0f} %), {now - self.t0:.0f} s")
        sys.stderr.write(f"\r\033[Kdexmon report: {text}")
        sys.stderr.flush()
        self.shown = True

    def clear(self):
        if self.shown:
            sys.stderr.write("\r\033[K")
            sys.stderr.flush()


def modules(args):
    """numpy, matplotlib and lcm-gen's types (the dexmon package in args.types)."""
    try:
        import matplotlib  # noqa: F401
        import numpy  # noqa: F401
    except ImportError as e:
        raise Fail(1, f"{sys.executable} has no {e.name} (Debian: apt install python3-numpy python3-matplotlib)")
    sys.path.insert(0, args.types)
    try:
        import dexmon
        return dexmon if hasattr(dexmon, "dexterity_t") else None
    except ImportError:
        return None


def read(args, types, prog):
    """The scan of the log up to its end or its first damage, and the damage."""
    import dive_scan
    import report_figures
    try:
        log = lcm_log.EventLog(args.log)
    except OSError as e:
        raise Fail(2, f"{args.log}: {e.strerror}")
    if log.size == 0:
        raise Fail(2, f"{args.log}: no events (an empty file)")
    scan = dive_scan.Scan(types, args.types, report_figures.NCOLS)
    prog.size = max(log.size, 1)
    try:
        for batch in log.batches(scan.select):
            scan.add(batch)
            prog.show(log.done)
    except OSError as e:
        raise Fail(2, f"{args.log}: read error after byte {log.done}: {e.strerror}")
    finally:
        log.close()
    d = log.damage
    if d and log.events == 0 and lcm_log.what_is(args.log) != "an LCM event log":
        raise Fail(2, f"{args.log}: {lcm_log.what_is(args.log)}")
    if d and args.strict:
        raise Fail(2, d.text(args.log) + "; --strict: no report")
    if not any(scan.count.values()):
        raise Fail(2, (d.text(args.log) + "; no dexmon message before it") if d else
                   f"{args.log}: no dexmon message on any channel ({log.events} events)")
    if d:
        prog.clear()
        print(f"dexmon report: warning: {d.text(args.log)}; the report covers the {d.event - 1} events before it",
              file=sys.stderr)
    return scan, d


def run(args):
    types = modules(args)
    if types is None:
        raise Fail(1, f"no LCM types for Python (lcm-gen's dexmon package) in {args.types}")
    try:
        os.makedirs(args.out, exist_ok=True)
    except OSError as e:
        raise Fail(1, f"cannot create {args.out}: {e.strerror}")
    prog = Progress(args.log, 1)
    try:
        scan, damage = read(args, types, prog)
        prog.show(0, "drawing the figures")
        paper = read_paper(args.paper)
        plats = scan.plateaus.finish()
        tank = is_tank(plats, paper)
        text = Page(scan, args, paper, damage).html(plats, bool(paper) and (tank or args.paper_table), tank)
    finally:
        prog.clear()
    path = os.path.join(args.out, "report.html")
    try:
        with open(path, "w") as f:
            f.write(text)
    except OSError as e:
        raise Fail(1, f"cannot write {path}: {e.strerror}")
    print(path)
    return 0


def main(argv=None):
    ap = argparse.ArgumentParser(prog="dive_report.py", description="dexmon report's page (see dexmon report --help)")
    ap.add_argument("log")
    for k in ("--out", "--types", "--config", "--paper", "--dexmon"):
        ap.add_argument(k, required=True)
    ap.add_argument("--paper-table", action="store_true", help="compare with Table 2 also when no tank run")
    ap.add_argument("--strict", action="store_true", help="exit 2 on a damaged log instead of a warning")
    args = ap.parse_args(argv)
    try:
        return run(args)
    except Fail as e:
        print(f"dexmon report: {e}", file=sys.stderr)
        return e.code
    except KeyboardInterrupt:
        print("dexmon report: interrupted", file=sys.stderr)
        return 130
    except Exception as e:  # one line, never a traceback: where it failed and what
        f = traceback.extract_tb(e.__traceback__)[-1]
        print(f"dexmon report: internal error at {os.path.basename(f.filename)}:{f.lineno}: {type(e).__name__}: {e}",
              file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
