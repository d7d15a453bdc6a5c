"""tests/unit/canopen_frames.inc, the frames of the CANopen adapter's unit test, is what the
`canopen` package encodes today (tests/py/tools/canopen_frames.py): regenerated and compared."""
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def test_canopen_frames_in_step():
    tool = os.path.join(ROOT, "tests", "py", "tools", "canopen_frames.py")
    p = subprocess.run([sys.executable, tool], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    with open(os.path.join(ROOT, "tests", "unit", "canopen_frames.inc")) as f:
        assert p.stdout == f.read(), "run: python tests/py/tools/canopen_frames.py > tests/unit/canopen_frames.inc"
    assert p.stdout.count("\n{") == 29  # the rows the tool writes
