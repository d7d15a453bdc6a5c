"""`dexmond --replay -` reads a stream (issue 26, items 7 and 10): the frames a pipe has given
are evaluated while the pipe stays open and idle (not when a block fills or the writer
ends), SIGTERM then stops dexmond at once with a final STATUS counting every one of them, for
plain text and for a gzip stream flushed as it goes (zcat/gzip of a live candump); and a gzip
cut short on stdin names its place in bytes of stdin, never "byte -1".

The pipe holds the first second of the bundled recording, up to and including its first line
stamped a full second after the first: a STATUS of that second (from --record, flushed every
0.5 s) shows that last line was read. Nothing here waits on time but for bounded polls."""
import gzip
import os
import re
import signal
import subprocess
import sys
import time
import zlib

import lcm
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OUT = os.environ.get("OUT", "build/default")
DEXMOND = os.path.join(ROOT, OUT, "bin", "dexmond")
LOG = os.path.join(ROOT, "tests", "data", "tank_synthetic.log.gz")
sys.path.insert(0, os.path.join(ROOT, "build", "lcm", "python"))
from dexmon import monitor_status_t  # noqa: E402

TEXT = gzip.decompress(open(LOG, "rb").read())


def first_second():
    """The lines up to and including the first stamped >= 1 s after the first, and that stamp (us)."""
    lines = TEXT.split(b"\n")
    t0 = float(lines[0].split(b")")[0][1:])
    for k, line in enumerate(lines):
        if float(line.split(b")")[0][1:]) >= t0 + 1.0:
            return lines[:k + 1], int(round(t0 * 1e6))
    raise AssertionError("the recording is shorter than a second")


def statuses(path):
    """The STATUS messages of a record being written (a cut last event is not read)."""
    out = []
    try:
        for e in lcm.EventLog(str(path), "r"):
            if e.channel.endswith("STATUS"):
                out.append(monitor_status_t.decode(e.data))
    except (OSError, ValueError, IOError):
        pass
    return out


def poll(what, pred, seconds):
    """pred() until it is true, for at most `seconds` (a bound, not a sync)."""
    until = time.monotonic() + seconds
    while time.monotonic() < until:
        v = pred()
        if v:
            return v
        time.sleep(0.05)
    raise AssertionError(f"no {what} within {seconds} s")


@pytest.mark.parametrize("pace", [["--fast"], ["--speed", "4"]])
@pytest.mark.parametrize("codec", ["plain", "gzip_flushed"])
def test_replay_stdin_sigterm_while_idle(tmp_path, pace, codec):
    lines, t0_us = first_second()
    data = b"\n".join(lines) + b"\n"
    if codec == "gzip_flushed":  # as gzip writes a stream it flushes: every byte decodable now
        z = zlib.compressobj(6, zlib.DEFLATED, 16 + zlib.MAX_WBITS)
        data = z.compress(data) + z.flush(zlib.Z_SYNC_FLUSH)
    rec = tmp_path / "rec.lcmlog"
    p = subprocess.Popen([DEXMOND, "--replay", "-", *pace, "--lcm-url", "memq://", "--record", str(rec)],
                         stdin=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        p.stdin.write(data)
        p.stdin.flush()  # and kept open: stdin is idle from here on
        poll("STATUS of the first second", lambda: any(s.utime >= t0_us + 1000000 for s in statuses(rec)), 60)
        p.send_signal(signal.SIGTERM)
        rc = p.wait(timeout=30)
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
        p.stdin.close()
    err = p.stderr.read().decode(errors="replace")
    st = statuses(rec)
    print(f"{codec} {pace}: {len(lines)} lines written, final STATUS frames_total {st[-1].frames_total}")
    assert rc == 0, err
    assert f": stopped by Terminated: {len(lines)} frames" in err, err
    assert st[-1].frames_total == len(lines) and st[-1].malformed_lines == 0 and st[-1].read_errors == 0


READ_ERROR = re.compile(r"read error in line (\d+) \((\d+) bytes into it\), at byte (\d+) of the log's text "
                        r"\(byte (\d+) of stdin\): ([^;]+); the replay stops here")


@pytest.mark.parametrize("cut", [10, 60000, 300000])
def test_replay_stdin_truncated_gzip(tmp_path, cut):
    data = open(LOG, "rb").read()[:cut]
    rec = tmp_path / "rec.lcmlog"
    p = subprocess.run([DEXMOND, "--replay", "-", "--fast", "--exit-at-end", "--lcm-url", "memq://", "--record",
                        str(rec)], input=data, capture_output=True, timeout=120)
    err = p.stderr.decode(errors="replace")
    text = zlib.decompressobj(16 + zlib.MAX_WBITS).decompress(data)  # Python's zlib: what the cut holds
    m = READ_ERROR.search(err)
    assert p.returncode == 1 and m and "byte -1" not in err, err
    print(m.group(0))
    assert int(m.group(1)) == text.count(b"\n") + 1 and int(m.group(3)) == len(text)
    assert int(m.group(2)) == len(text) - (text.rfind(b"\n") + 1)
    assert int(m.group(4)) == cut and m.group(5) == "unexpected end of file"
    assert statuses(rec)[-1].read_errors == 1
