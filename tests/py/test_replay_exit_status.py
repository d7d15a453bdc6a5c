"""A replay's exit status tells the truth (issue 14, "failures reported as success"): a log read
to its end exits 0; one that could not be (a gzip cut short at several places, one with flipped
bytes) exits 1 and says where it stopped, line and byte, which Python's zlib (an independent
inflater) locates the same; a path that is not a log file exits 2. The final STATUS carries
read_errors. Stdin ("-") is a documented stream."""
import gzip
import os
import re
import subprocess
import sys
import zlib

import lcm
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OUT = os.environ.get("OUT", "build/default")
DEXMOND = os.path.join(ROOT, OUT, "bin", "dexmond")
LOG = os.path.join(ROOT, "tests", "data", "tank_synthetic.log.gz")
sys.path.insert(0, os.path.join(ROOT, "build", "lcm", "python"))
from dexmon import monitor_status_t  # noqa: E402

READ_ERROR = re.compile(r"read error in line (\d+) \((\d+) bytes into it\), at byte (\d+) of the log's text "
                        r"\(byte (\d+) of the file\): ([^;]+); the replay stops here")


def replay(tmp_path, path, stdin=None):
    out = tmp_path / "out.lcm"
    p = subprocess.run([DEXMOND, "--replay", path, "--fast", "--exit-at-end", "--lcm-url", f"file://{out}?mode=w"],
                       capture_output=True, timeout=120, stdin=stdin)
    statuses = []
    if out.exists():
        statuses = [monitor_status_t.decode(e.data) for e in lcm.EventLog(str(out), "r") if e.channel.endswith("STATUS")]
    return p.returncode, p.stderr.decode(errors="replace"), statuses


def inflate_prefix(data):
    """What an inflater makes of data: (text, complete lines)."""
    text = zlib.decompressobj(16 + zlib.MAX_WBITS).decompress(data)
    return text, text.count(b"\n")


def flipped(data, at, n):
    d = bytearray(data)
    for k in range(n):
        d[at + 97 * k] ^= 0x55
    return bytes(d)


GZ = open(LOG, "rb").read()
CUTS = {"cut_at_60000_bytes": 60000, "cut_in_the_middle": len(GZ) // 2, "cut_before_the_trailer": len(GZ) - 4,
        "header_only": 10}


@pytest.mark.parametrize("name", sorted(CUTS))
def test_replay_exit_status_truncated_gzip(tmp_path, name):
    cut = GZ[:CUTS[name]]
    path = tmp_path / "cut.log.gz"
    path.write_bytes(cut)
    rc, err, st = replay(tmp_path, str(path))
    assert rc == 1, err
    m = READ_ERROR.search(err)
    assert m, err
    text, lines = inflate_prefix(cut)
    assert int(m.group(1)) == lines + 1 and int(m.group(3)) == len(text)
    assert int(m.group(2)) == len(text) - (text.rfind(b"\n") + 1)
    assert int(m.group(4)) == len(cut)
    assert m.group(5) == "unexpected end of file"
    assert f"{path} could not be read to its end (the error above): exit 1" in err
    assert st and st[-1].read_errors == 1


def test_replay_exit_status_corrupt_gzip(tmp_path):
    path = tmp_path / "corrupt.log.gz"
    path.write_bytes(flipped(GZ, 200000, 20))
    rc, err, st = replay(tmp_path, str(path))
    assert rc == 1
    m = READ_ERROR.search(err)
    assert m and m.group(5) in ("incorrect data check", "invalid distance too far back", "invalid block type",
                                "invalid code lengths set", "invalid literal/lengths set"), err
    assert st and st[-1].read_errors == 1


@pytest.mark.parametrize("name, make, rc", [
    ("whole_gzip", lambda p: p.write_bytes(GZ), 0),
    ("plain_text", lambda p: p.write_bytes(gzip.decompress(GZ)[:400000]), 0),
    ("empty_file", lambda p: p.write_bytes(b""), 0),
    ("a_directory", lambda p: p.mkdir(), 2),
    ("missing", lambda p: None, 2),
])
def test_replay_exit_status_files(tmp_path, name, make, rc):
    path = tmp_path / "log"
    make(path)
    got, err, st = replay(tmp_path, str(path))
    assert got == rc, err
    if rc == 0:
        assert "read error" not in err and st[-1].read_errors == 0
    else:
        assert f"dexmond: {path}: " in err and not st


def test_replay_exit_status_stdin(tmp_path):
    text = gzip.decompress(GZ)
    with open(tmp_path / "in.log", "wb") as f:
        f.write(text[:400000])
    with open(tmp_path / "in.log", "rb") as f:
        rc, err, st = replay(tmp_path, "-", stdin=f)
    assert rc == 0, err
    frames = text[:400000].count(b"\n")
    assert st[-1].frames_total == frames and st[-1].source == "replay:-" and st[-1].read_errors == 0
