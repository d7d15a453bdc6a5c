#!/usr/bin/env python3
"""make demo's live terminal view: subscribes to dexmond's LCM channels and keeps one status
line up to date (replay progress, pressure, depth, viscosity, I_mean, validity, active
alarms); every alarm state change is printed on a line of its own above it. Once DEXTERITY
stops (demo/freshness.py: past 0.5-1 s) the line says STALE, for how long and since when,
before the last values; "dexmond silent" once STATUS stops before any DEXTERITY came.

usage: live_view.py [--url URL] [--prefix DEXMON_] [--duration-s S] [--speed X]
                    [--ready-file F] [--plain]
  --duration-s / --speed: the recording's length and the replay speed, for the progress.
  --ready-file: written once subscribed (the caller starts dexmond after it).
  --plain: a new line every 2 s instead of a refreshing one (for logs, not terminals).
Stops on SIGTERM/SIGINT with a one-line summary.
"""
import argparse
import os
import signal
import sys
import time

import freshness
import lcm
from dexmon import alarm_t, dexterity_t, monitor_status_t

STATE = {0: "NORMAL", 1: "UNACKED", 2: "ACKED", 3: "RTN_UNACKED", 4: "LATCHED", 5: "SHELVED", 6: "SUPPRESSED",
         7: "OUT_OF_SERVICE"}
SEVERITY = {0: "NONE", 1: "ADVISORY", 2: "WARNING", 3: "CRITICAL"}
REASONS = [(dexterity_t.INVALID_JOINT_STALE, "joint stale"), (dexterity_t.INVALID_ENCODER_FAULT, "encoder"),
           (dexterity_t.INVALID_PRESSURE_STALE, "pressure stale"), (dexterity_t.INVALID_PRESSURE_FAULT, "pressure fault"),
           (dexterity_t.INVALID_PARTIAL_SET, "partial"), (dexterity_t.INVALID_OUT_OF_LIMITS, "limits"),
           (dexterity_t.INVALID_NODE_LOST, "node lost"), (dexterity_t.INVALID_NO_DATA, "no data"),
           (dexterity_t.INVALID_NUMERIC, "numeric")]


class View:
    def __init__(self, args):
        self.a = args
        self.dex = None
        self.status = None
        self.t0 = None
        self.alarms = {}   # (code, instance) -> alarm_t, non-NORMAL only
        self.seen = set()  # alarm seq already printed
        self.n_dex = 0
        self.n_valid = 0
        self.last_plain = 0.0
        self.line_open = False
        self.fresh_dex = freshness.Freshness(freshness.DEXTERITY)
        self.fresh_status = freshness.Freshness(freshness.STATUS)

    def rec_s(self, utime):
        return (utime - self.t0) / 1e6 * self.a.speed if self.t0 is not None else 0.0

    def on_dex(self, _ch, data):
        d = dexterity_t.decode(data)
        if self.t0 is None or (self.dex is not None and d.utime < self.dex.utime):  # a new dexmond
            self.t0 = d.utime
        self.dex = d
        self.fresh_dex.received(d.utime)

    def on_status(self, _ch, data):
        self.status = monitor_status_t.decode(data)
        self.fresh_status.received(self.status.utime)

    def on_alarm(self, _ch, data):
        a = alarm_t.decode(data)
        key = (a.code, a.instance)
        if a.state == alarm_t.STATE_NORMAL:
            self.alarms.pop(key, None)
        else:
            self.alarms[key] = a
        if a.seq in self.seen:
            return
        self.seen.add(a.seq)
        t = f"{self.rec_s(a.utime):6.1f} s" if self.t0 is not None and a.utime >= self.t0 else "  start "
        self.emit(f"{t}  ALARM {SEVERITY.get(a.severity, '?'):8s} {STATE.get(a.state, '?'):11s} {a.text}")

    def emit(self, text):
        if self.line_open:
            sys.stdout.write("\r\033[K")
            self.line_open = False
        sys.stdout.write(text + "\n")
        sys.stdout.flush()

    def line(self):
        d, s = self.dex, self.status
        if d is None:
            st = self.fresh_status.age()
            if s is None:
                return "waiting for dexmond ..."
            if st.stale:
                return f"dexmond silent: {st.text()}, since {st.since()}"
            return f"dexmond up ({s.source}), waiting for frames ..."
        age = self.fresh_dex.age()
        t = self.rec_s(d.utime)
        if self.a.duration_s and t > self.a.duration_s + 1:
            prog = f"replay over, {self.a.duration_s:.0f} s"
        elif self.a.duration_s:
            prog = f"{min(100.0, 100.0 * t / self.a.duration_s):5.1f}% {t:6.1f}/{self.a.duration_s:.0f} s"
        else:
            prog = f"{t:6.1f} s"
        why = ",".join(n for b, n in REASONS if d.invalid_reasons & b)
        val = "valid" if d.valid else f"INVALID ({why})"
        al = self.alarm_summary()
        head = f"[STALE: {age.text()}, since {age.since()}] the last:" if age.stale else f"[{prog}]"
        return (f"{head} p {d.pressure_mpa:7.2f} MPa  depth {d.depth_m:6.0f} m  nu {d.viscosity_cst:7.1f} cSt"
                f"  I_mean {d.i_mean_m:.3f} m  {val}  | {al}")

    def alarm_summary(self):
        """Active alarms grouped by name and state ("NODE_LOST#1,2 CRITICAL UNACKED"), then how
        many have returned but wait for an acknowledgement."""
        groups, returned = {}, 0
        for (_, inst), a in sorted(self.alarms.items()):
            if not a.active:
                returned += 1
                continue
            key = (a.name, SEVERITY.get(a.severity, "?"), STATE.get(a.state, "?"))
            groups.setdefault(key, []).append(str(inst) if inst >= 0 else "")
        parts = [f"{n}{'#' + ','.join(i) if any(i) else ''} {sev} {st}" for (n, sev, st), i in groups.items()]
        if returned:
            parts.append(f"{returned} returned, unacknowledged")
        return "; ".join(parts) or "no alarm"

    def draw(self, force=False):
        text = self.line()
        if self.a.plain:
            now = time.monotonic()
            if force or now - self.last_plain >= 2.0:
                self.last_plain = now
                sys.stdout.write(text + "\n")
        else:
            cols = 0
            try:
                cols = os.get_terminal_size().columns
            except OSError:
                pass
            if cols < 60:  # unknown (a serial line, the VM's): do not cut
                cols = 400
            sys.stdout.write("\r\033[K" + text[: cols - 1])
            self.line_open = True
        sys.stdout.flush()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--url", default=os.environ.get("LCM_DEFAULT_URL", ""))
    ap.add_argument("--prefix", default="DEXMON_")
    ap.add_argument("--duration-s", type=float, default=0.0)
    ap.add_argument("--speed", type=float, default=1.0)
    ap.add_argument("--ready-file")
    ap.add_argument("--plain", action="store_true")
    args = ap.parse_args()
    lc = lcm.LCM(args.url) if args.url else lcm.LCM()
    view = View(args)
    # Only the newest DEXTERITY matters here: a one-message queue keeps Python's share small.
    lc.subscribe(args.prefix + "DEXTERITY", view.on_dex).set_queue_capacity(1)
    lc.subscribe(args.prefix + "STATUS", view.on_status)
    lc.subscribe(args.prefix + "ALARM", view.on_alarm)
    if args.ready_file:  # subscribed: the caller may start dexmond now
        with open(args.ready_file, "w") as f:
            f.write("ready\n")
    stop = []
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    signal.signal(signal.SIGINT, lambda *_: stop.append(1))
    next_draw, errors = 0.0, 0
    while not stop:
        # Every dexmond message reaches this socket (one multicast group); drain them for at
        # most 0.2 s, then redraw: the line stays current even when the CPU is short.
        end = time.monotonic() + 0.2
        try:
            while not stop and time.monotonic() < end and lc.handle_timeout(50) > 0:
                pass
            errors = 0
        except OSError:  # EINTR: a signal (SIGTERM ends the view) interrupted the wait
            errors += 1
            if errors > 20:
                raise
        now = time.monotonic()
        if now >= next_draw:
            view.draw()
            next_draw = now + 0.25
    view.draw(force=True)
    s = view.status
    active = ", ".join(f"{a.name}#{a.instance} {STATE[a.state]}" for a in view.alarms.values()) or "none"
    view.emit("")
    if s is not None:
        print(f"live view: {s.frames_total} frames, {s.sample_sets} sample sets ({s.sample_sets_partial} partial), "
              f"{s.evaluations} evaluations; alarms not NORMAL at the end: {active}", flush=True)


if __name__ == "__main__":
    main()
