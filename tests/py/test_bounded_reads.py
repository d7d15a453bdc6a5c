"""Bad files never hang a program (issue 14, "hangs"): /dev/zero, a link to it, a FIFO with no
writer and a directory given as the YAML, the URDF, the replay log or the simulator's scenario
are refused at once with exit 2 and a message naming the file (a hang is the subprocess
timeout); a SIGHUP reload that meets them keeps dexmond running on its old configuration and
answering SIGTERM."""
import os
import signal
import subprocess
import time

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OUT = os.environ.get("OUT", "build/default")
BIN = os.path.join(ROOT, OUT, "bin")
YAML = os.path.join(ROOT, "host", "config", "deepsea_arm.yaml")
URDF = os.path.join(ROOT, "host", "config", "deepsea_arm.urdf")
LOG = os.path.join(ROOT, "tests", "data", "tank_synthetic.log.gz")


def yaml_with_urdf(path, urdf):
    text = open(YAML).read().replace("urdf: deepsea_arm.urdf", f"urdf: {urdf}", 1)
    with open(path, "w") as f:
        f.write(text)
    return path


def bad_file(tmp_path, kind):
    """A path of the given kind: /dev/zero, a link to it, a FIFO without writer, a directory."""
    if kind == "dev_zero":
        return "/dev/zero"
    if kind == "link_to_dev_zero":
        p = tmp_path / "zero_link"
        p.symlink_to("/dev/zero")
        return str(p)
    if kind == "fifo":
        p = tmp_path / "fifo"
        os.mkfifo(p)
        return str(p)
    p = tmp_path / "a_directory"
    p.mkdir()
    return str(p)


WHAT = {"dev_zero": "is a character device", "link_to_dev_zero": "is a character device",
        "fifo": "is a FIFO (named pipe)", "directory": "is a directory"}
KINDS = list(WHAT)


def run(cmd):
    return subprocess.run(cmd, capture_output=True, text=True, timeout=30)


@pytest.mark.parametrize("kind", KINDS)
def test_bounded_reads_eval_urdf(tmp_path, kind):
    bad = bad_file(tmp_path, kind)
    r = run([os.path.join(BIN, "dexmon"), "eval", "--config", yaml_with_urdf(str(tmp_path / "c.yaml"), bad)])
    assert r.returncode == 2 and r.stdout == ""
    assert r.stderr.startswith(f"{bad}: {WHAT[kind]}, not a regular file (a URDF must be a file)"), r.stderr


@pytest.mark.parametrize("kind", KINDS)
def test_bounded_reads_eval_yaml(tmp_path, kind):
    bad = bad_file(tmp_path, kind)
    r = run([os.path.join(BIN, "dexmon"), "eval", "--config", bad])
    assert r.returncode == 2
    assert r.stderr.startswith(f"{bad}: {WHAT[kind]}, not a regular file (a YAML configuration must be a file)")


@pytest.mark.parametrize("kind", KINDS)
def test_bounded_reads_dexmond_replay(tmp_path, kind):
    bad = bad_file(tmp_path, kind)
    r = run([os.path.join(BIN, "dexmond"), "--replay", bad, "--fast", "--exit-at-end", "--lcm-url", "memq://"])
    assert r.returncode == 2
    assert f"dexmond: {bad}: {WHAT[kind]}, not a regular file (a candump log must be a file)" in r.stderr


@pytest.mark.parametrize("kind", KINDS)
def test_bounded_reads_sim_scenario(tmp_path, kind):
    bad = bad_file(tmp_path, kind)
    r = run([os.path.join(BIN, "dexmon-sim"), bad, "--log", str(tmp_path / "out.log")])
    assert r.returncode == 2
    assert r.stderr.startswith(f"dexmon-sim: {bad}: {WHAT[kind]}, not a regular file (a scenario must be a file)")


def wait_line(path, text, seconds):
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if text in open(path, errors="replace").read():
            return True
        time.sleep(0.05)
    return False


def test_bounded_reads_sighup_reload(tmp_path):
    """Reload with the URDF at /dev/zero, then with the YAML a FIFO: each refused in its
    SIGHUP line, the daemon still replaying; SIGTERM then stops it with 0."""
    live = tmp_path / "live.yaml"
    yaml_with_urdf(str(live), URDF)
    err = tmp_path / "err.txt"
    with open(err, "w") as e:
        p = subprocess.Popen([os.path.join(BIN, "dexmond"), "--replay", LOG, "--config", str(live), "--lcm-url",
                              "memq://"], stderr=e)
    try:
        assert wait_line(err, ": started: dexmond ", 30)
        yaml_with_urdf(str(live), "/dev/zero")
        p.send_signal(signal.SIGHUP)
        assert wait_line(err, "SIGHUP: /dev/zero: is a character device", 30), open(err).read()
        live.unlink()
        os.mkfifo(live)
        p.send_signal(signal.SIGHUP)
        assert wait_line(err, f"SIGHUP: {live}: is a FIFO (named pipe)", 30), open(err).read()
        assert p.poll() is None
        p.send_signal(signal.SIGTERM)
        assert p.wait(timeout=30) == 0
    finally:
        if p.poll() is None:
            p.kill()
    text = open(err).read()
    assert text.count("keeping the previous configuration") == 2
    assert ": stopped by Terminated: " in text
