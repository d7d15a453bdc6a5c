"""A dead monitor's views turn STALE, and live again with a new one: lcm-spy with the three
dexmon plugins (under Xvfb, tests/py/spy_harness.py) on a live replay (dexmond --replay of
the fault recording at real-time pace on a private udpm port, ttl=0); once every view shows
live data, `kill -9` dexmond; each view must show STALE (the grey veil over the view, its
banner in sight and its lamp in STALE's grey, no band colour); then a new dexmond replays the recording again and
each view must be live again. Every wait grabs the screen until the state shows (upper bounds
of 30 s and more, far above the views' bounds of 0.5 and 1.5 s), never a fixed time; the time
from the kill to the first grab showing STALE, and from the restart to live, per view, are
printed (`pytest -s`) and kept in the JUnit XML. Screenshots: build/spy_stale/*.png."""
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from PIL import Image

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from spy_harness import BUILD, ROOT, Spy, squares, until  # noqa: E402

OUT = os.path.join(ROOT, os.environ.get("OUT", "build/default"))
DEXMOND = os.path.join(OUT, "bin", "dexmond")
LOG = os.path.join(ROOT, "tests", "data", "faults.log.gz")
SHOTS = os.path.join(ROOT, BUILD, "spy_stale")

# spy/src/dexmon/spy/Palette.java (STALE is a grey: R = G = B), View.drawStale's veil (STALE's
# grey at alpha 110 over white)
OK, WARNING, CRITICAL, INVALID, UNKNOWN, STALE = 0x00B050, 0xFFA000, 0xE00000, 0x8000A0, 0x808080, 0x707070
VEIL_ON_WHITE = 255 - (255 - 0x70) * 110 / 255
BANNER_PX = 470 * 96  # View.BANNER_W x BANNER_H, STALE's grey but for its words
BANDS = (OK, WARNING, CRITICAL, INVALID, UNKNOWN)

# The views: lcm-spy's row of the channel (sorted by name: ACTUATOR, ALARM, DEXTERITY,
# JOINT_STATE, STATUS once the first alarm is out), the window's size and place (side by side,
# none covering another), the lamp's side (DexterityPanel.IND, StatusPanel.LAMP,
# AlarmPanel.LAMP) and the colours it may show while live.
VIEWS = {
    "dexterity": (2, "DEXMON_DEXTERITY", (1020, 770), (0, 170), 60, (OK, WARNING, CRITICAL, INVALID)),
    "status": (4, "DEXMON_STATUS", (1020, 500), (1040, 170), 40, (OK, WARNING, CRITICAL, UNKNOWN)),
    "alarms": (1, "DEXMON_ALARM", (1020, 330), (1040, 690), 20, (OK,)),
}


def veiled(view):
    """The share of the view's pixels (every 3rd row and column) that are the veil over white."""
    return float(np.mean(np.all(np.abs(view[::3, ::3].astype(int) - VEIL_ON_WHITE) <= 3, axis=2)))


def lamp_at(view, side, colours):
    """(x, y) of the view's lamp: its one square of side px in one of the colours, else None."""
    found = [p for c in colours for p in squares(view, c, side)]
    return found[0] if len(found) == 1 else None


def lamp_colour(view, lamp, side):
    """The colour of the square of exactly side px at lamp (x, y), None if there is none."""
    x, y = lamp
    inner = view[y:y + side, x:x + side]
    c = inner[0, 0]
    around = (view[y - 1, x], view[y, x - 1], view[y + side, x], view[y, x + side])
    if not np.all(inner == c) or any(np.all(p == c) for p in around):
        return None
    return (int(c[0]) << 16) | (int(c[1]) << 8) | int(c[2])


def state(view, rgb, live_colours):
    """"STALE", "LIVE" or None (neither, e.g. a repaint under way) from the lamp's colour, the
    veil and the banner."""
    v = veiled(view)
    inside = view[40:-20, 20:-20]  # not the title bar, the frame and the veil's border
    if rgb == STALE and v > 0.3 and np.all(inside == STALE & 255, axis=2).sum() > 0.6 * BANNER_PX:
        return "STALE"
    if rgb in live_colours and v < 0.01:
        return "LIVE"
    return None


def dexmond(url, err):
    return subprocess.Popen([DEXMOND, "--replay", LOG, "--speed", "1", "--lcm-url", url], cwd=ROOT,
                            stderr=open(err, "a"))


@pytest.fixture
def spy(tmp_path):
    url = f"udpm://239.255.76.67:{7300 + os.getpid() % 90}?ttl=0"
    s = Spy(url, str(tmp_path), screen="2080x1040")
    s.url = url
    os.makedirs(SHOTS, exist_ok=True)
    yield s
    s.close()


def wait_all(spy, lamps, want, timeout_s, t0, tag):
    """Grabs the screen until every view is in state `want`; each view's time (s since t0) of
    its first grab in it, taken when that grab ended. A view's lamp is looked for where it was
    last, and in the whole view when it is not there (the view's first grabs, a layout that
    moved). The last grab goes to build/spy_stale/TAG.png."""
    seen = {}
    end = time.monotonic() + timeout_s
    while len(seen) < len(VIEWS):
        img = spy.grab()
        t = time.monotonic() - t0
        for name, (_, _, (w, h), (x, y), side, live) in VIEWS.items():
            view = img[y:y + h, x:x + w]
            if name in seen:
                continue
            rgb = lamp_colour(view, lamps[name], side) if lamps.get(name) else None
            if rgb is None:
                lamps[name] = lamp_at(view, side, live + (STALE,))
                rgb = lamp_colour(view, lamps[name], side) if lamps[name] else None
            if rgb is not None and state(view, rgb, live) == want:
                seen[name] = t
        assert time.monotonic() < end, f"after {timeout_s} s, {want} only in {sorted(seen)}"
    Image.fromarray(img).save(os.path.join(SHOTS, tag + ".png"))
    return seen


def test_spy_stale_after_kill9_and_live_again(spy, tmp_path, record_property):
    err = str(tmp_path / "dexmond.err")
    d = dexmond(spy.url, err)
    try:
        until("the first alarm", lambda: "alarm WARNING [UNACKED]" in open(err).read(), 120)
        wins = {name: spy.open_plugin(row, ch, size=size, at=at) for name, (row, ch, size, at, _, _) in VIEWS.items()}
        for name, (_, ch, _, _, _, _) in VIEWS.items():
            spy.hide_others(ch, wins[name])
        lamps = {}
        wait_all(spy, lamps, "LIVE", 60, time.monotonic(), "live")
        d.send_signal(signal.SIGKILL)
        assert d.wait(timeout=30) == -signal.SIGKILL
        stale = wait_all(spy, lamps, "STALE", 30, time.monotonic(), "stale")
        d = dexmond(spy.url, err)
        live = wait_all(spy, lamps, "LIVE", 60, time.monotonic(), "live_again")
    finally:
        d.kill()
        d.wait()
    for name in VIEWS:
        print(f"spy_stale: {name}: STALE {stale[name]:.2f} s after the kill, live {live[name]:.2f} s after the restart")
        record_property(f"{name}_stale_s", f"{stale[name]:.2f}")
        record_property(f"{name}_live_again_s", f"{live[name]:.2f}")
