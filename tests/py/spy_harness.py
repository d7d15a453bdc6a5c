"""lcm-spy under Xvfb with the dexmon plugins (tests/py/test_spy_plugins.py, doc screenshots):
starts Xvfb and lcm-spy with `make spy`'s command line on a private udpm port, opens a
channel's plugin from its row's context menu (right click, the second entry: the first is
lcm-spy's own structure viewer) and screenshots the plugin's window, waiting for each step's
result (a window exists, a pixel condition holds), never for a fixed time."""
import os
import re
import shlex
import subprocess
import time

import numpy as np
from PIL import Image, ImageGrab

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BUILD = os.environ.get("BUILD", "build")
JAVA_ENV = {k: v for k, v in os.environ.items() if k not in ("CLASSPATH", "MAKEFLAGS", "MFLAGS", "MAKELEVEL")}


def spy_command(url):
    out = subprocess.run(["make", "-n", "-s", f"BUILD={BUILD}", "spy"], cwd=ROOT, env=JAVA_ENV,
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    line = next(l for l in out.stdout.splitlines() if "lcm.spy.Spy" in l)
    return [w if not w.startswith("--lcm-url=") else f"--lcm-url={url}" for w in shlex.split(line)]


def until(what, fn, timeout_s=60.0):
    """fn() until it returns a true value; AssertionError naming `what` after timeout_s."""
    end = time.monotonic() + timeout_s
    while True:
        v = fn()
        if v is not None and v is not False and (not hasattr(v, "__len__") or len(v)):
            return v
        if time.monotonic() > end:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.05)


class Spy:
    def __init__(self, url, tmp, screen="1400x1000"):
        r, w = os.pipe()
        self.xvfb = subprocess.Popen(["Xvfb", "-displayfd", str(w), "-screen", "0", screen + "x24", "-nolisten",
                                      "tcp"], pass_fds=(w,), stderr=subprocess.DEVNULL)
        os.close(w)
        with os.fdopen(r) as f:
            self.env = dict(JAVA_ENV, DISPLAY=":" + f.readline().strip())
        self.out = os.path.join(tmp, "spy.out")
        self.spy = subprocess.Popen(spy_command(url), cwd=ROOT, env=self.env, stdout=open(self.out, "w"),
                                    stderr=subprocess.STDOUT)
        until("lcm-spy's type list", lambda: "LCM types" in open(self.out).read())
        self.main = until("the LCM Spy window", lambda: self.search("^LCM Spy$"))[0]
        self.x("windowsize", self.main, "1280", "160")
        self.x("windowmove", self.main, "0", "0")

    def x(self, *args):
        return subprocess.run(["xdotool", *args], env=self.env, capture_output=True, text=True, timeout=30).stdout

    def search(self, name):
        return self.x("search", "--onlyvisible", "--name", name).split()

    def open_plugin(self, row, channel, size=(1020, 770), at=(0, 170)):
        """Opens the plugin of the channel table's row (sorted by name, 16 px a row) and returns
        its window id, once lcm-spy made the window named after the channel: a right click,
        then (once the menu shows: keys before it would go to the table) its second entry."""
        y = 27 + 16 * row
        below = lambda: self.grab()[y + 18:y + 40, 205:315]  # the menu's entries, in the names' column  # noqa

        def attempt():
            if self.search(f"^{channel}$"):  # the last attempt's, come late
                return self.search(f"^{channel}$")
            before = below()
            self.x("mousemove", "--window", self.main, "200", str(y), "click", "3")
            until("the row's context menu", lambda: not np.array_equal(below(), before), 5)
            self.x("key", "Down", "Down", "Return")
            return until(f"the {channel} plugin window", lambda: self.search(f"^{channel}$"), 10)
        for _ in range(20):  # the row exists once the channel's first message arrived
            try:
                wins = attempt()
                break
            except AssertionError:
                self.x("key", "Escape")
        else:
            raise AssertionError(f"no plugin window for {channel}")
        win = wins[0]
        self.hide_others(channel, win)
        # lcm-spy shows the window at its 500x400, then the plugin sizes it (after opening its
        # LCM): resized before that, the window would grow back, reaching off the screen.
        until(f"the {channel} plugin's own size", lambda: self.geometry(win) not in (None, (500, 400)), 30)
        self.x("windowsize", win, str(size[0]), str(size[1]))
        self.x("windowmove", win, str(at[0]), str(at[1]))
        until(f"the {channel} window at {size}", lambda: self.geometry(win) == tuple(size), 30)
        return win

    def geometry(self, win):
        m = re.search(r"Geometry: (\d+)x(\d+)", self.x("getwindowgeometry", win))
        return (int(m.group(1)), int(m.group(2))) if m else None

    def hide_others(self, channel, win):
        """Unmaps the channel's plugin windows other than win: two attempts of open_plugin that
        both answered (a busy machine), the late one covering other views at lcm-spy's place."""
        for extra in self.search(f"^{channel}$"):
            if extra != win:
                self.x("windowunmap", extra)

    def shot(self, win, path):
        subprocess.run(["import", "-window", win, path + ".tmp.png"], env=self.env, check=True, timeout=30)
        os.replace(path + ".tmp.png", path)
        return np.asarray(Image.open(path).convert("RGB")).astype(int)

    def grab(self):
        """The whole screen now, as an RGB uint8 array: PIL's grab over XCB, no process and no
        file, quick enough to poll a few times a second on a busy machine."""
        return np.asarray(ImageGrab.grab(xdisplay=self.env["DISPLAY"]).convert("RGB"))

    def close(self):
        for p in (self.spy, self.xvfb):
            p.terminate()
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()


def squares(img, rgb, side):
    """Top-left corners (x, y) of the solid squares of colour rgb (exact) that are exactly
    side pixels wide and high (a larger patch of the colour is none)."""
    m = np.all(img == np.array([(rgb >> 16) & 255, (rgb >> 8) & 255, rgb & 255]), axis=2)
    m = np.pad(m, 1).astype(np.int64)  # a border of "not the colour"
    ii = np.pad(m.cumsum(0).cumsum(1), ((1, 0), (1, 0)))
    h, w = m.shape
    full = np.zeros_like(m, dtype=bool)
    s = ii[side:, side:] - ii[:-side, side:] - ii[side:, :-side] + ii[:-side, :-side]
    full[:h - side + 1, :w - side + 1] = s == side * side
    out = []
    for y, x in zip(*np.nonzero(full)):
        if (not m[y, x - 1] and not m[y - 1, x] and (x + side >= w or not m[y, x + side])
                and (y + side >= h or not m[y + side, x])):
            out.append((int(x) - 1, int(y) - 1))
    return sorted(out, key=lambda p: (p[1], p[0]))
