"""The version the programs say is debian/changelog's (read here with dpkg-parsechangelog, the
package's own reader): `dexmon --version`, `dexmond --version`, dexmond's start-up line and its
journal's start event. --version also names the default configuration: in the source tree's
build, the tree's YAML. The times of dexmond's log lines are ISO 8601 UTC: the start and stop
lines' the wall clock's (between Python's clock before and after the run), every alarm
change's its bus time, to the microsecond (the journal's utime_us, written by Python's
datetime)."""
import datetime
import os
import re
import sqlite3
import subprocess
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OUT = os.path.join(ROOT, os.environ.get("OUT", "build/default"))
DEXMON = os.path.join(OUT, "bin", "dexmon")
DEXMOND = os.path.join(OUT, "bin", "dexmond")
YAML = os.path.join(ROOT, "host", "config", "deepsea_arm.yaml")


def changelog_version():
    return subprocess.run(["dpkg-parsechangelog", "-l", os.path.join(ROOT, "debian", "changelog"), "-S", "Version"],
                          capture_output=True, text=True, check=True).stdout.strip()


def iso_us(t_us):
    t = datetime.datetime(1970, 1, 1, tzinfo=datetime.timezone.utc) + datetime.timedelta(microseconds=t_us)
    return t.strftime("%Y-%m-%dT%H:%M:%S.%fZ")


def iso_ms(t_us):
    return iso_us(t_us)[:-4] + "Z"  # strftime's %f truncated to milliseconds


def test_version_option():
    v = changelog_version()
    assert v
    for prog, path in (("dexmon", DEXMON), ("dexmond", DEXMOND)):
        p = subprocess.run([path, "--version"], capture_output=True, text=True, timeout=30, cwd="/")
        assert p.returncode == 0, p.stderr
        assert p.stdout.splitlines() == [f"{prog} {v}", f"default configuration: {os.path.realpath(YAML)}"]
        assert p.stderr == ""


def test_version_at_start(tmp_path):
    journal = tmp_path / "journal.sqlite"
    text = open(YAML).read().replace("urdf: deepsea_arm.urdf", "urdf: " + os.path.join(ROOT, "host", "config",
                                                                                        "deepsea_arm.urdf"))
    assert '  path: ""' in text
    (tmp_path / "cfg.yaml").write_text(text.replace('  path: ""', f"  path: {journal}", 1))
    t0_us = time.time_ns() // 1000
    p = subprocess.run([DEXMOND, "--replay", os.path.join(ROOT, "tests", "data", "faults.log.gz"), "--fast",
                        "--exit-at-end", "--lcm-url", "memq://", "--config", str(tmp_path / "cfg.yaml")],
                       capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    t1_us = time.time_ns() // 1000
    v = changelog_version()
    stamp = r"dexmond: (\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}Z): "
    started = [m for line in p.stderr.splitlines() if (m := re.match(stamp + "started: (.*)", line))]
    assert len(started) == 1 and started[0].group(2).startswith(f"dexmond {v}, source replay:"), p.stderr
    stopped = [m for line in p.stderr.splitlines() if (m := re.match(stamp + "stopped at the end", line))]
    assert len(stopped) == 1, p.stderr
    for m in started + stopped:
        assert iso_ms(t0_us - t0_us % 1000) <= m.group(1) <= iso_ms(t1_us), (m.group(1), iso_ms(t0_us), iso_ms(t1_us))
    con = sqlite3.connect(journal)
    want = [iso_us(t) for (t,) in con.execute("SELECT utime_us FROM transitions ORDER BY id")]
    assert len(want) > 3
    assert re.findall(r"^dexmond: bus (\S+): alarm ", p.stderr, re.M) == want
    events = [t for (t,) in con.execute("SELECT text FROM events WHERE kind = 'start'")]
    assert events == [f"dexmond {v} started on replay:{os.path.join(ROOT, 'tests', 'data', 'faults.log.gz')}"]
