"""Regression tests for the fuzzers' URDF findings (fuzz/README.md, findings 1, 2 and 5):
a joint cycle must be refused with exit 2 naming the file, never hang the loader; a huge
finite number that makes the merged model NaN must be refused naming the link."""
import os
import shutil
import subprocess

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OUT = os.environ.get("OUT", "build/default")
DEXMON = os.path.join(ROOT, OUT, "bin", "dexmon")


@pytest.mark.parametrize("finding, words", [
    ("urdf_self_loop_hang.urdf", "cycle"),
    ("urdf_cycle_leak.urdf", "root link"),
    ("urdf_huge_origin_nan.urdf", "link 'link2' (moved by joint 'joint2'): mass, centre of mass or inertia is not finite"),
])
def test_fuzz_findings_urdf_refused_exit_2(tmp_path, finding, words):
    shutil.copy(os.path.join(ROOT, "fuzz", "findings", finding), tmp_path / "deepsea_arm.urdf")
    shutil.copy(os.path.join(ROOT, "host", "config", "deepsea_arm.yaml"), tmp_path / "deepsea_arm.yaml")
    proc = subprocess.run([DEXMON, "eval", "--config", str(tmp_path / "deepsea_arm.yaml")],
                          capture_output=True, text=True, timeout=20)
    assert proc.returncode == 2
    assert str(tmp_path / "deepsea_arm.urdf") in proc.stderr
    assert words in proc.stderr
