"""The version the programs say is debian/changelog's (read here with dpkg-parsechangelog, the
package's own reader): `dexmon --version`, `dexmond --version`, dexmond's start-up line and its
journal's start event. --version also names the default configuration: in the source tree's
build, the tree's YAML."""
import os
import sqlite3
import subprocess

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OUT = os.path.join(ROOT, os.environ.get("OUT", "build/default"))
DEXMON = os.path.join(OUT, "bin", "dexmon")
DEXMOND = os.path.join(OUT, "bin", "dexmond")
YAML = os.path.join(ROOT, "host", "config", "deepsea_arm.yaml")


def changelog_version():
    return subprocess.run(["dpkg-parsechangelog", "-l", os.path.join(ROOT, "debian", "changelog"), "-S", "Version"],
                          capture_output=True, text=True, check=True).stdout.strip()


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
    p = subprocess.run([DEXMOND, "--replay", os.path.join(ROOT, "tests", "data", "faults.log.gz"), "--fast",
                        "--exit-at-end", "--lcm-url", "memq://", "--config", str(tmp_path / "cfg.yaml")],
                       capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    v = changelog_version()
    started = [line for line in p.stderr.splitlines() if line.startswith("dexmond: started:")]
    assert len(started) == 1 and started[0].startswith(f"dexmond: started: dexmond {v}, source replay:"), started
    con = sqlite3.connect(journal)
    events = [t for (t,) in con.execute("SELECT text FROM events WHERE kind = 'start'")]
    assert events == [f"dexmond {v} started on replay:{os.path.join(ROOT, 'tests', 'data', 'faults.log.gz')}"]
