"""dexmond on bad input, on the host (no CAN bus needed): runs
tests/integration/tools/dexmond_bad_input.sh (TAP) and fails on any "not ok" line, naming it.
Bad replay lines are counted against the test's own grammar, bad YAMLs exit 2 naming
file:line and field, SIGHUP with a bad YAML keeps the daemon running, one with a new channel
prefix moves the messages there."""
import os
import subprocess

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def test_dexmond_bad_input_tap():
    env = dict(os.environ, OUT=os.environ.get("OUT", "build/default"), BUILD=os.environ.get("BUILD", "build"))
    r = subprocess.run(["bash", os.path.join(ROOT, "tests/integration/tools/dexmond_bad_input.sh")], cwd=ROOT,
                       env=env, capture_output=True, text=True, timeout=300)
    lines = r.stdout.splitlines()
    oks = [l for l in lines if l.startswith("ok - ")]
    bad = [l for l in lines if l.startswith("not ok")]
    assert not bad and r.returncode == 0, "\n".join(bad + [r.stderr[-2000:]])
    assert len(oks) >= 30, r.stdout
