"""dexmond --speed over its whole documented range (0, 1e6]: a speed so slow that the next frame
is due after the end of time is honoured (dexmond waits, as asked, and stops on SIGTERM with its
final STATUS), not wrapped round by a double -> int64 overflow into a replay at full speed; the
frame count is read back from dexmond's own LCM log with the generated Python types."""
import os
import signal
import subprocess
import sys

import lcm
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OUT = os.path.join(ROOT, os.environ.get("OUT", "build/default"))
DEXMOND = os.path.join(OUT, "bin", "dexmond")
DATA = os.path.join(ROOT, "tests", "data")
sys.path.insert(0, os.path.join(ROOT, "build", "lcm", "python"))
from dexmon import monitor_status_t  # noqa: E402


@pytest.mark.parametrize("speed", ["1e-300", "4.9e-324"])
def test_replay_speed_tiny_is_honoured(tmp_path, speed):
    log = tmp_path / "out.lcmlog"
    d = subprocess.Popen([DEXMOND, "--replay", os.path.join(DATA, "faults.log.gz"), "--speed", speed,
                          "--exit-at-end", "--lcm-url", f"file://{log}?mode=w"],
                         stderr=subprocess.PIPE, text=True, cwd=ROOT)
    try:
        for line in d.stderr:  # closed loop: the replay has started
            if ": started: dexmond " in line:
                break
        assert d.poll() is None, "dexmond ended: it replayed at full speed"
        d.send_signal(signal.SIGTERM)
        d.stderr.read()
        assert d.wait(timeout=60) == 0
    finally:
        if d.poll() is None:
            d.kill()
    statuses = [monitor_status_t.decode(ev.data) for ev in lcm.EventLog(str(log), "r") if ev.channel.endswith("STATUS")]
    assert statuses, "no final STATUS"
    # the recording has 221,167 frames; at this speed the second is due after the end of time
    assert statuses[-1].frames_total <= 64, statuses[-1].frames_total
