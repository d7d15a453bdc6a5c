"""make demo's live view (demo/live_view.py) never shows old data as live: the staleness rule
(demo/freshness.py, the lcm-spy plugins' rule) with a clock the test moves, the same cases as
spy/test/dexmon/spy/FreshnessTest.java; and the view itself on a live replay (dexmond --replay
of the fault recording at real-time pace on a private udpm port): its line shows values,
says "STALE: no DEXTERITY for X s" after a kill -9 of dexmond, and shows values again once a
new dexmond publishes. Every wait reads the view's output until the line shows, never a
fixed time; the times are printed (`pytest -s`)."""
import os
import re
import signal
import subprocess
import sys
import threading
import time

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OUT = os.path.join(ROOT, os.environ.get("OUT", "build/default"))
sys.path.insert(0, os.path.join(ROOT, "demo"))
import freshness  # noqa: E402

LOG_US = 1765000000000000  # a recording's time, a year before the clock
WALL0_S = 1798111385.0     # 2026-12-24 11:23:05 UTC


class Clock:
    def __init__(self):
        self.mono_s = 5.0

    def mono(self):
        return self.mono_s

    def wall(self):
        return WALL0_S + self.mono_s


def feed(f, c, utime0, period_s, speed, duration_s):
    """Messages every period_s from source time utime0 at speed x real time; the next utime."""
    u = utime0
    for _ in range(int(round(duration_s / period_s))):
        f.received(u)
        u += round(period_s * speed * 1e6)
        c.mono_s += period_s
    return u


@pytest.mark.parametrize("rule,period_s,speed,bound_s", [
    (freshness.DEXTERITY, 0.002, 1.0, 0.5), (freshness.DEXTERITY, 0.002, 4.0, 0.5),
    (freshness.DEXTERITY, 0.5, 1.0, 0.75), (freshness.DEXTERITY, 2.0, 1.0, 1.0),
    (freshness.STATUS, 1.0, 1.0, 1.5), (freshness.STATUS, 0.25, 4.0, 0.5), (freshness.STATUS, 60.0, 1.0, 30.0)])
def test_live_view_freshness_bounds(rule, period_s, speed, bound_s):
    c = Clock()
    f = freshness.Freshness(rule, c.mono, c.wall)
    feed(f, c, LOG_US, period_s, speed, 40 * period_s)
    assert f.bound_s() == pytest.approx(bound_s)


@pytest.mark.parametrize("speed", [1.0, 4.0])
def test_live_view_freshness_replay_stops_and_restarts(speed):
    c = Clock()
    f = freshness.Freshness(freshness.DEXTERITY, c.mono, c.wall)
    assert f.age().text() == "no DEXTERITY yet"
    feed(f, c, LOG_US, 0.002, speed, 10)
    assert f.age().state == freshness.LIVE and f.age().age_s == pytest.approx(0.002)
    c.mono_s += 0.497
    assert f.age().state == freshness.LIVE
    c.mono_s += 0.002
    assert f.age().state == freshness.STALE and f.age().text() == "no DEXTERITY for 0.5 s"
    c.mono_s += 14.5
    assert f.age().text() == "no DEXTERITY for 15.0 s"
    assert f.age().since() == "11:23:19 UTC"  # the last message: 15.0 s of the clock less a period
    f.received(LOG_US)  # a new dexmond, from the log's start
    assert f.age().state == freshness.LIVE and f.bound_s() == 0.5


def test_live_view_freshness_repeats_lag_and_start():
    c = Clock()
    f = freshness.Freshness(freshness.STATUS, c.mono, c.wall)
    c.mono_s += 1.6
    assert f.age().text() == "no STATUS since the view started 1.6 s ago"
    u = feed(f, c, LOG_US, 1.0, 1.0, 5) - 1000000
    for _ in range(3):
        c.mono_s += 1.0
        f.received(u)  # the last message again: not live
    assert f.age().state == freshness.STALE and f.age().age_s == pytest.approx(4.0)
    d = freshness.Freshness(freshness.DEXTERITY, c.mono, c.wall)
    feed(d, c, round(c.wall() * 1e6) - 3000, 0.002, 1.0, 2)  # on this clock, 3 ms behind: live
    assert d.age().state == freshness.LIVE and d.age().age_s == pytest.approx(0.005, abs=1e-6)
    feed(d, c, round(c.wall() * 1e6) - 3000000, 0.002, 1.0, 1)  # 3 s behind
    assert d.age().text() == "DEXTERITY 3.0 s behind the clock"
    feed(d, c, round(c.wall() * 1e6) - 120000000, 0.002, 1.0, 1)  # 2 min: a replay of a recent log
    assert d.age().state == freshness.LIVE
    feed(d, c, round(c.wall() * 1e6) + 5000000, 0.002, 4.0, 1)  # ahead of the clock: a replay at 4x
    assert d.age().state == freshness.LIVE


class Lines(threading.Thread):
    """The view's output, split at its line refreshes (\\r) and newlines."""

    def __init__(self, proc):
        super().__init__(daemon=True)
        self.proc, self.lines, self.lock = proc, [], threading.Lock()

    def run(self):
        buf = ""
        while True:
            ch = self.proc.stdout.read(1)
            if not ch:
                return
            if ch in "\r\n":
                with self.lock:
                    self.lines.append(buf.replace("\033[K", ""))
                buf = ""
            else:
                buf += ch

    def wait(self, what, pred, timeout_s):
        """The first line from now on for which pred holds; AssertionError naming what."""
        with self.lock:
            i = len(self.lines)
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            with self.lock:
                new = self.lines[i:]
            for j, line in enumerate(new):
                if pred(line):
                    return line
            i += len(new)
            time.sleep(0.05)
        raise AssertionError(f"timed out waiting for {what}; the last lines: {self.lines[-3:]}")


def live(line):
    return line.startswith("[") and " I_mean " in line and "STALE" not in line


def test_live_view_stale_after_kill9_and_live_again(tmp_path):
    url = f"udpm://239.255.76.67:{7200 + os.getpid() % 90}?ttl=0"
    ready = tmp_path / "ready"
    env = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "build", "lcm", "python"))
    view = subprocess.Popen([sys.executable, os.path.join(ROOT, "demo", "live_view.py"), "--url", url,
                             "--ready-file", str(ready)], stdout=subprocess.PIPE, text=True, env=env, cwd=ROOT)
    lines = Lines(view)
    lines.start()
    err = open(tmp_path / "dexmond.err", "w")

    def dexmond():
        return subprocess.Popen([os.path.join(OUT, "bin", "dexmond"), "--replay",
                                 os.path.join(ROOT, "tests", "data", "faults.log.gz"), "--speed", "1",
                                 "--lcm-url", url], stderr=err, cwd=ROOT)
    d = None
    try:
        deadline = time.monotonic() + 60
        while not ready.exists():
            assert time.monotonic() < deadline and view.poll() is None, "the view did not subscribe"
            time.sleep(0.05)
        d = dexmond()
        lines.wait("a live line", live, 60)
        d.send_signal(signal.SIGKILL)
        assert d.wait(timeout=30) == -signal.SIGKILL
        t = time.monotonic()
        stale = lines.wait("STALE", lambda s: s.startswith("[STALE: no DEXTERITY for "), 30)
        t_stale = time.monotonic() - t
        age = float(re.match(r"\[STALE: no DEXTERITY for ([0-9.]+) s, since \d\d:\d\d:\d\d UTC\] the last: p ",
                             stale).group(1))
        assert age >= 0.5  # the bound at 500 Hz
        d = dexmond()
        t = time.monotonic()
        lines.wait("a live line again", live, 60)
        print(f"live_view: STALE {t_stale:.2f} s after the kill (it said {age} s), live {time.monotonic() - t:.2f} s "
              "after the restart")
    finally:
        if d is not None:
            d.kill()
            d.wait()
        view.send_signal(signal.SIGTERM)
        assert view.wait(timeout=30) == 0
