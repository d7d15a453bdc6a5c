"""A replay log that is not a candump log (issue 26, item 10): an xz or bzip2 log, tab-separated
text, binary bytes, a Vector ASC / BLF or PEAK TRC log (written here by python-can), candump's
screen output: dexmond says so in one line, "FILE: this is not a candump log (N lines, none
parsed; looks like WHAT): WHAT TO DO; the replay stops here", with at most 3 "malformed line"
messages before it, and exits 1 with a final STATUS of 0 frames and read_errors 1.

The rule (host/src/can/log_reader.hpp): 100 lines that do not parse, or the lines of the first
64 KiB, before one that does; or a whole log of lines none of which parses. N and the count
of malformed lines are computed here from the bytes by that rule (a line: up to a newline; a
blank one does not count)."""
import bz2
import gzip
import lzma
import os
import random
import subprocess
import sys

import can
import lcm
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OUT = os.environ.get("OUT", "build/default")
DEXMOND = os.path.join(ROOT, OUT, "bin", "dexmond")
LOG = os.path.join(ROOT, "tests", "data", "tank_synthetic.log.gz")
sys.path.insert(0, os.path.join(ROOT, "build", "lcm", "python"))
from dexmon import monitor_status_t  # noqa: E402

TEXT = gzip.decompress(open(LOG, "rb").read())
LINES = TEXT.split(b"\n")[:20000]


def python_can_log(path, n=150):
    """n frames of the recording, written by python-can's writer for path's suffix."""
    with can.Logger(str(path)) as w:
        for line in LINES[:n]:
            stamp, _, frame = line.decode().split()
            ident, data = frame.split("#")
            w.on_message_received(can.Message(timestamp=float(stamp[1:-1]), arbitration_id=int(ident, 16),
                                              is_extended_id=False, data=bytes.fromhex(data), channel=0))


def tsv(path):
    """A spreadsheet's export: `time<TAB>id<TAB>data` and a row per frame."""
    rows = [b"time\tid\tdata"]
    for line in LINES[:500]:
        stamp, _, frame = line.split()
        rows.append(b"\t".join([stamp[1:-1]] + frame.split(b"#")))
    path.write_bytes(b"\n".join(rows) + b"\n")


def screen(path):
    """candump's default output: `  can0  181   [8]  00 00 04 00 39 30 23 C9`."""
    out = []
    for line in LINES[:300]:
        ident, data = line.split()[2].split(b"#")
        out.append(b"  can0  %s   [%d]  %s" % (ident, len(data) // 2, b" ".join(data[i:i + 2] for i in
                                                                                range(0, len(data), 2))))
    path.write_bytes(b"\n".join(out) + b"\n")


CASES = {  # name: (make the file, what the summary says it looks like)
    "xz": (lambda p: p.write_bytes(lzma.compress(b"\n".join(LINES))), "xz-compressed data"),
    "bzip2": (lambda p: p.write_bytes(bz2.compress(b"\n".join(LINES))), "bzip2-compressed data"),
    "tab_separated": (tsv, "tab-separated text"),
    "binary": (lambda p: p.write_bytes(random.Random(26).randbytes(200000)), "binary data"),
    "gzip_of_binary": (lambda p: p.write_bytes(gzip.compress(random.Random(27).randbytes(200000), mtime=0)),
                       "gzip-compressed binary data"),
    "vector_asc": (lambda p: python_can_log(p.with_suffix(".asc")), "a Vector ASC log"),
    "vector_blf": (lambda p: python_can_log(p.with_suffix(".blf")), "a Vector BLF log"),
    "peak_trc": (lambda p: python_can_log(p.with_suffix(".trc")), "a PEAK TRC log"),
    "candump_screen": (screen, "candump's screen output"),
}
SUFFIX = {"vector_asc": ".asc", "vector_blf": ".blf", "peak_trc": ".trc"}


def by_the_rule(data):
    """(N lines read, malformed lines) when the reader gives up on data (text, inflated)."""
    lines = malformed = at = 0
    while at < len(data):
        nl = data.find(b"\n", at)
        end = len(data) if nl < 0 else nl + 1
        lines += 1
        bad = data[at:end].strip(b" \t\r\n") != b""
        malformed += bad
        at = end
        if bad and (malformed >= 100 or at >= 65536):
            break
    return lines, malformed


@pytest.mark.parametrize("name", sorted(CASES))
def test_replay_not_candump(tmp_path, name):
    make, looks = CASES[name]
    path = (tmp_path / "log").with_suffix(SUFFIX.get(name, ".log"))
    make(path)
    rec = tmp_path / "rec.lcmlog"
    p = subprocess.run([DEXMOND, "--replay", str(path), "--fast", "--exit-at-end", "--lcm-url", "memq://",
                        "--record", str(rec)], capture_output=True, text=True, errors="replace", timeout=120)
    data = path.read_bytes()
    lines, malformed = by_the_rule(gzip.decompress(data) if name.startswith("gzip") else data)
    summary = [line for line in p.stderr.splitlines() if "this is not a candump log" in line]
    print("\n".join(summary))
    assert p.returncode == 1, p.stderr
    assert len(summary) == 1 and summary[0].startswith(f"dexmond: {path}: this is not a candump log ({lines} lines, "
                                                       f"none parsed; looks like {looks}): "), (summary, lines)
    assert summary[0].endswith("; the replay stops here")
    assert p.stderr.count("malformed line dropped") <= 3
    st = [monitor_status_t.decode(e.data) for e in lcm.EventLog(str(rec), "r") if e.channel.endswith("STATUS")]
    assert st[-1].frames_total == 0 and st[-1].read_errors == 1 and st[-1].malformed_lines == malformed


def test_replay_not_candump_short_log_and_empty(tmp_path):
    """A log of 5 lines none of which parses is no log either; an empty or blank one is a log
    without frames (exit 0); 99 bad lines before good ones are a log with 99 malformed lines."""
    cases = [(b"hello\nworld\n\nthis is\nnot\na log\n", 1, 0), (b"", 0, 0), (b"\n \n\t\n", 0, 0),
             (b"x\n" * 99 + b"\n".join(LINES[:1000]) + b"\n", 0, 1000)]
    for k, (data, rc, frames) in enumerate(cases):
        path = tmp_path / f"log{k}"
        path.write_bytes(data)
        p = subprocess.run([DEXMOND, "--replay", str(path), "--fast", "--exit-at-end", "--lcm-url", "memq://"],
                           capture_output=True, text=True, timeout=120)
        assert p.returncode == rc, (k, p.stderr)
        assert ("this is not a candump log (6 lines, none parsed; looks like text of another format)" in p.stderr) == \
            (k == 0), p.stderr
        assert f"stopped at the end of the replay: {frames} frames" in p.stderr, p.stderr
