"""dexmond --journal and --keys-file, the service's files given on its command line in place of
the YAML's journal.path and commands.keys_file: a replay with --journal journals the same
transitions and events as one with journal.path set (the independent run); a --keys-file with
group-readable mode stops the start as that file in the YAML does (exit 2, the file named);
after SIGHUP the reload keeps both (its config event names the --keys-file)."""
import os
import signal
import sqlite3
import subprocess
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OUT = os.path.join(ROOT, os.environ.get("OUT", "build/default"))
DEXMOND = os.path.join(OUT, "bin", "dexmond")
FAULTS = os.path.join(ROOT, "tests", "data", "faults.log.gz")


def config(tmp_path, name, journal="", keys=""):
    text = open(os.path.join(ROOT, "host", "config", "deepsea_arm.yaml")).read()
    text = text.replace("urdf: deepsea_arm.urdf", "urdf: " + os.path.join(ROOT, "host", "config", "deepsea_arm.urdf"))
    assert text.count('  path: ""') == 1 and text.count('  keys_file: ""') == 1
    text = text.replace('  path: ""', f'  path: "{journal}"').replace('  keys_file: ""', f'  keys_file: "{keys}"')
    p = tmp_path / name
    p.write_text(text)
    return str(p)


def replay(*args, cwd):
    return subprocess.run([DEXMOND, "--replay", FAULTS, "--fast", "--exit-at-end", "--lcm-url", "memq://", *args],
                          capture_output=True, text=True, timeout=300, cwd=cwd)


def rows(db):
    con = sqlite3.connect(db)
    try:
        tr = con.execute("SELECT utime_us, code, instance, name, state FROM transitions ORDER BY id").fetchall()
        ev = con.execute("SELECT kind, text FROM events ORDER BY id").fetchall()
        return tr, ev
    finally:
        con.close()


def test_dexmond_paths_journal(tmp_path):
    by_yaml, by_flag = str(tmp_path / "yaml.sqlite"), str(tmp_path / "flag.sqlite")
    a = replay("--config", config(tmp_path, "a.yaml", journal=by_yaml), cwd=tmp_path)
    b = replay("--config", config(tmp_path, "b.yaml"), "--journal", by_flag, cwd=tmp_path)
    assert a.returncode == 0 and b.returncode == 0, (a.stderr, b.stderr)
    ta, ea = rows(by_yaml)
    tb, eb = rows(by_flag)
    assert len(ta) > 10 and tb == ta
    same = [(k, t.replace("a.yaml", "X.yaml")) for k, t in ea]
    assert [(k, t.replace("b.yaml", "X.yaml")) for k, t in eb] == same
    assert [k for k, _ in eb] == ["start", "config", "first_frame", "stop"]


def test_dexmond_paths_keys_mode(tmp_path):
    keys = tmp_path / "operators.keys"
    keys.write_text("")
    os.chmod(keys, 0o640)
    want = f"{keys}: readable or writable by group or others (mode 0640)"
    by_yaml = replay("--config", config(tmp_path, "a.yaml", keys=str(keys)), cwd=tmp_path)
    by_flag = replay("--config", config(tmp_path, "b.yaml"), "--keys-file", str(keys), cwd=tmp_path)
    for p in (by_yaml, by_flag):
        assert p.returncode == 2 and want in p.stderr, p.stderr
        assert ": started: dexmond " not in p.stderr


def wait_line(path, text, seconds):
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if text in open(path, errors="replace").read():
            return True
        time.sleep(0.05)
    return False


def test_dexmond_paths_kept_on_reload(tmp_path):
    keys, db, err = tmp_path / "operators.keys", str(tmp_path / "j.sqlite"), tmp_path / "err.txt"
    keys.write_text("")
    os.chmod(keys, 0o600)
    cfg = config(tmp_path, "live.yaml")
    with open(err, "w") as e:
        p = subprocess.Popen([DEXMOND, "--replay", FAULTS, "--lcm-url", "memq://", "--config", cfg, "--journal", db,
                              "--keys-file", str(keys)], stderr=e, cwd=tmp_path)
    try:
        assert wait_line(err, ": started: dexmond ", 30), open(err).read()
        p.send_signal(signal.SIGHUP)
        assert wait_line(err, "SIGHUP: configuration", 30), open(err).read()
        p.send_signal(signal.SIGTERM)
        assert p.wait(timeout=30) == 0, open(err).read()
    finally:
        if p.poll() is None:
            p.kill()
    _, ev = rows(db)
    configs = [t for k, t in ev if k == "config"]
    assert len(configs) == 2 and configs[1].startswith(f"config reloaded {cfg}:"), configs
    assert all(f", keys {keys}," in t for t in configs), configs
