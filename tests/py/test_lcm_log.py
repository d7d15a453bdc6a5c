"""tools/lcm_log.py, the report's LCM event log reader (no `lcm` module), against LCM's own
reader (lcm.EventLog): the same events in the same order with the same data, whatever the
block size (events across block boundaries, unwanted events larger than a block skipped
unread); a log cut inside an event stops at that event's offset as lcm.EventLog.tell gives it;
what a file that is no LCM log is."""
import gzip
import os
import sys

import lcm
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "tools"))
import lcm_log  # noqa: E402


@pytest.fixture(scope="module")
def log(tmp_path_factory):
    """Events of LCM's writer: small ones on three channels, and a few of 100 kB."""
    path = tmp_path_factory.mktemp("log") / "mixed.lcmlog"
    w = lcm.EventLog(str(path), "w", overwrite=True)
    for i in range(3000):
        ch = ("A_DEXTERITY", "B_STATUS", "IMAGE")[i % 3]
        size = 100_000 if ch == "IMAGE" and i % 300 == 2 else 1 + (i * 37) % 900
        w.write_event(1_765_000_000_000_000 + i, ch, bytes((i + k) % 251 for k in range(size)))
    w.close()
    return path


def lcm_events(path):
    ev, out = lcm.EventLog(str(path), "r"), []
    while True:
        off = ev.tell()
        e = ev.read_next_event()
        if e is None:
            return out
        out.append((off, e.channel, e.data))


def ours(path, block, wanted=("A_DEXTERITY", "B_STATUS", "IMAGE")):
    r = lcm_log.EventLog(str(path), block=block)
    got = []
    for batch in r.batches(lambda ch: ch.decode() if ch.decode() in wanted else None):
        for ch, datas in sorted(batch.items()):
            got.extend((ch, d) for d in datas)
    r.close()
    return r, got


@pytest.mark.parametrize("block", [64, 4096, 1 << 20])
def test_lcm_log_same_events_as_lcm(log, block):
    want = lcm_events(log)
    r, got = ours(log, block)
    assert r.damage is None and r.events == len(want) and r.done == os.path.getsize(log)
    # Within a batch events are grouped by channel: compare per channel, in order.
    for ch in ("A_DEXTERITY", "B_STATUS", "IMAGE"):
        assert [d for c, d in got if c == ch] == [d for _, c, d in want if c == ch], ch


def test_lcm_log_skips_unwanted_large_events(log):
    want = lcm_events(log)
    r, got = ours(log, 4096, wanted=("A_DEXTERITY",))
    assert r.damage is None and r.events == len(want)
    assert [d for _, d in got] == [d for _, c, d in want if c == "A_DEXTERITY"]


@pytest.mark.parametrize("k,into", [(0, 5), (17, 27), (17, 28), (501, 30), (1000, 40000)])
def test_lcm_log_cut_stops_at_the_event(log, tmp_path, k, into):
    want = lcm_events(log)
    off = want[k][0]
    end = want[k + 1][0] if k + 1 < len(want) else os.path.getsize(log)
    cut = min(off + into, end - 1)
    path = tmp_path / "cut.lcmlog"
    path.write_bytes(open(log, "rb").read(cut))
    r, got = ours(path, 4096)
    assert r.damage is not None and (r.damage.event, r.damage.offset, r.damage.what) == (k + 1, off, "truncated")
    assert r.events == k and len(got) == k
    assert f"event #{k + 1} at byte {off}: truncated" in r.damage.text(str(path))


def test_lcm_log_what_is(log, tmp_path):
    line = b"(1765000000.002059) can0 080#01\n"
    cases = {"dump.log": line, "dump.log.gz": gzip.compress(line), "notes.txt": b"hello\n",
             "log.gz": gzip.compress(open(log, "rb").read(2000)), "x.bin": bytes(range(200, 256)),
             "j.sqlite": b"SQLite format 3\x00" + bytes(100)}
    words = {"dump.log": "a candump log (text)", "dump.log.gz": "a gzip-compressed candump log",
             "notes.txt": "text, not an LCM event log", "log.gz": "a gzip-compressed LCM event log",
             "x.bin": "no sync word", "j.sqlite": "an SQLite database"}
    for name, data in cases.items():
        (tmp_path / name).write_bytes(data)
        assert words[name] in lcm_log.what_is(str(tmp_path / name)), name
    assert lcm_log.what_is(str(log)) == "an LCM event log"
