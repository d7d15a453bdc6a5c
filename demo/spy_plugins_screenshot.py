#!/usr/bin/env python3
"""Screenshots of the dexmon lcm-spy plugins watching dexmond live, and STALE once it died
(doc/spy-*.png for the README): dexmond replays the bundled 22# tank recording in real time
on a private udpm port, lcm-spy runs under Xvfb (tests/py/spy_harness.py), the three plugins
are opened (rows: ACTUATOR, ALARM, DEXTERITY, JOINT_STATE, STATUS), and once DEXTERITY_LOW
critical went active (110 MPa) and every alarm's age reads a few seconds, each window is shot
(spy-NAME.png) once no lamp is STALE's grey; then dexmond is killed (SIGKILL) before its replay's
end, and once each view's lamp is STALE's grey and its banner reads a few seconds, each is
shot again (spy-NAME-stale.png).
usage: build/venv/bin/python demo/spy_plugins_screenshot.py [DIR]   (default doc/)"""
import os
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "tests", "py"))
from spy_harness import Spy, squares, until  # noqa: E402

OUT = os.environ.get("OUT", "build/default")
STALE = 0x707070  # spy/src/dexmon/spy/Palette.java
# The lamps' sides: AlarmPanel.LAMP, DexterityPanel.IND, StatusPanel.LAMP
LAMPS = {"spy-alarms": 20, "spy-dexterity": 60, "spy-status": 40}


def main():
    dest = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "doc")
    url = f"udpm://239.255.76.67:{7400 + os.getpid() % 90}?ttl=0"
    tmp = tempfile.mkdtemp()
    spy = Spy(url, tmp, screen="2080x1100")  # the three windows side by side, none covering another
    err = open(os.path.join(tmp, "dexmond.err"), "w")
    log = os.path.join(ROOT, "tests", "data", "tank_hydraulic_22.log.gz")
    d = subprocess.Popen([os.path.join(ROOT, OUT, "bin", "dexmond"), "--replay", log, "--speed", "1",
                          "--lcm-url", url], cwd=ROOT, stderr=err)
    try:
        seen = lambda s: s in open(err.name).read()  # noqa: E731
        until("the first alarm", lambda: seen("[UNACKED]"), 120)
        wins = {"spy-alarms": spy.open_plugin(1, "DEXMON_ALARM", size=(1020, 330), at=(1040, 750)),
                "spy-dexterity": spy.open_plugin(2, "DEXMON_DEXTERITY", at=(0, 170)),
                "spy-status": spy.open_plugin(4, "DEXMON_STATUS", size=(1020, 560), at=(1040, 170))}
        for name, win in wins.items():
            spy.hide_others("DEXMON_" + name[4:].upper(), win)
        until("DEXTERITY_LOW critical", lambda: seen("CRITICAL [UNACKED] DEXTERITY_LOW"), 300)
        time.sleep(2)  # a picture, not a test: let the trend and the ages move on a little
        poll = os.path.join(tmp, "poll.png")
        for name, win in wins.items():
            until(f"{name} live", lambda: not squares(spy.shot(win, poll), STALE, LAMPS[name]), 60)
        shoot(spy, wins, dest, "")
        if d.poll() is not None:
            raise SystemExit("spy_plugins_screenshot: the replay ended before the kill (no STALE shots of a kill)")
        d.kill()
        d.wait()
        for name, win in wins.items():
            until(f"{name} STALE", lambda: squares(spy.shot(win, poll), STALE, LAMPS[name]), 60)
        time.sleep(3)  # a picture: the banners read a few seconds
        shoot(spy, wins, dest, "-stale")
    finally:
        d.kill()
        d.wait()
        spy.close()


def shoot(spy, wins, dest, suffix):
    paths = [os.path.join(dest, name + suffix + ".png") for name in wins]
    for win, path in zip(wins.values(), paths):
        spy.shot(win, path)
    for path in paths:  # small for the repository: 8-bit palette
        subprocess.run(["convert", path, "-colors", "128", "-strip", "PNG8:" + path], check=True)
        print(f"spy_plugins_screenshot: {path} ({os.path.getsize(path)} bytes)")


if __name__ == "__main__":
    main()
