"""An LCM event log read in blocks without the `lcm` module (dexmon report): the framing of
lcm/eventlog.c, and what a file that is not such a log is (a candump text, gzip, ...).

Per event a big-endian header of sync word 0xEDA1DA01, event number (int64), timestamp
(int64, us), channel length and data length (int32), then the channel name and the data.
The walk stops at the first event that is not whole (a log cut by a crash) or whose header is
wrong (a bad sync word, a channel length outside 1..256, a data length over 64 MiB), and says
where (`Damage`); everything before it is read.
"""
import gzip
import os
import re
import struct

SYNC = 0xEDA1DA01
HEADER = struct.Struct(">IqqII")
MAX_CHANNEL = 256  # LCM's own limit is 63 (LCM_MAX_CHANNEL_NAME_LENGTH); logs allow more
MAX_DATA = 64 << 20
BLOCK = 2 << 20


class Damage:
    """Where the walk stopped before the end of the file, and why."""

    def __init__(self, event, offset, what, end, size):
        self.event, self.offset, self.what, self.end, self.size = event, offset, what, end, size

    def text(self, path):
        where = f" (it ends at byte {self.end}, the file at {self.size})" if self.what == "truncated" else ""
        return f"{path}: event #{self.event} at byte {self.offset}: {self.what}{where}"


class EventLog:
    """`batches(select)` yields, block by block, {key: [data, ...]} of the events whose channel
    `select(channel_bytes)` maps to a key (None: skipped unread); `events`, `done` (bytes
    walked) and `damage` (None, or where it stopped) follow the walk. The size is the file's
    at open: a log still being written is read up to there."""

    def __init__(self, path, block=BLOCK):
        self.path, self.block = path, block
        self.f = open(path, "rb")
        self.size = os.fstat(self.f.fileno()).st_size
        self.events, self.done, self.damage = 0, 0, None

    def close(self):
        self.f.close()

    def batches(self, select):
        keys, left, base = {}, b"", 0
        while self.damage is None:
            chunk = self.f.read(min(self.block, self.size - base - len(left)))
            buf = left + chunk if left else chunk
            out = {}
            pos, skip = self._walk(buf, base, out, keys, select)
            self.done = base + pos
            if out:
                yield out
            if skip is not None:
                self.f.seek(skip)
                left, base = b"", skip
                continue
            left, base = buf[pos:], base + pos
            if not chunk:
                if left and self.damage is None:
                    self._cut(base, left)
                return

    def _walk(self, buf, base, out, keys, select):
        """Walks the whole events of buf (at file offset base) into out; returns where it
        stopped in buf, and a file offset to seek to when an unwanted event is larger than buf."""
        pos, n, unpack = 0, len(buf), HEADER.unpack_from
        while pos + 28 <= n:
            sync, _, _, clen, dlen = unpack(buf, pos)
            end = pos + 28 + clen + dlen
            what = ("no LCM sync word (not an event log, or damaged)" if sync != SYNC else
                    "bad channel length" if clen == 0 or clen > MAX_CHANNEL else
                    "bad data length" if dlen > MAX_DATA else "truncated" if base + end > self.size else None)
            if what:
                self.damage = Damage(self.events + 1, base + pos, what, base + end if sync == SYNC else base + pos + 28,
                                     self.size)
                return pos, None
            if end > n:
                if pos + 28 + clen <= n and self._key(buf[pos + 28:pos + 28 + clen], keys, select) is None:
                    self.events += 1
                    return pos, base + end
                return pos, None
            k = self._key(buf[pos + 28:pos + 28 + clen], keys, select)
            if k is not None:
                out.setdefault(k, []).append(buf[pos + 28 + clen:end])
            self.events += 1
            pos = end
        return pos, None

    @staticmethod
    def _key(channel, keys, select):
        if channel not in keys:
            keys[channel] = select(channel)
        return keys[channel]

    def _cut(self, base, left):
        end = base + 28
        if len(left) >= 28:
            _, _, _, clen, dlen = HEADER.unpack_from(left, 0)
            end += clen + dlen
        self.damage = Damage(self.events + 1, base, "truncated", end, self.size)


CANDUMP = re.compile(rb"^\s*\(\d+\.\d+\)\s+\S+\s+[0-9A-Fa-f]{3,8}#")
MAGIC = [(b"\x1f\x8b", "gzip-compressed"), (b"BZh", "bzip2-compressed"), (b"\xfd7zXZ\x00", "xz-compressed"),
         (b"\x28\xb5\x2f\xfd", "zstd-compressed"), (b"SQLite format 3\x00", "an SQLite database"),
         (b"PK\x03\x04", "a zip archive")]
RECORD = "dexmond --replay FILE --fast --exit-at-end --record R.lcmlog --lcm-url memq:// makes one of it"


def what_is(path):
    """What a file is, in words, when it does not start with an LCM event: "an LCM event log"
    when it does."""
    with open(path, "rb") as f:
        head = f.read(512)
    packed = next((name for magic, name in MAGIC if head.startswith(magic)), None)
    if packed == "gzip-compressed":
        try:
            with gzip.open(path, "rb") as g:
                head = g.read(512)
        except (OSError, EOFError):
            head = b""
        inner = _kind(head)
        return ("a gzip-compressed LCM event log: decompress it first (zcat FILE > R.lcmlog)" if inner == "lcm"
                else f"a gzip-compressed candump log, not an LCM event log: {RECORD}" if inner == "candump"
                else "gzip-compressed data, not an LCM event log")
    if packed:
        return f"{packed} data, not an LCM event log" if packed.endswith("compressed") else \
            f"{packed}, not an LCM event log"
    kind = _kind(head)
    return {"lcm": "an LCM event log", "candump": f"a candump log (text), not an LCM event log: {RECORD}",
            "text": "text, not an LCM event log"}.get(kind, "not an LCM event log (no sync word 0xEDA1DA01 at byte 0)")


def _kind(head):
    if head[:4] == struct.pack(">I", SYNC):
        return "lcm"
    if CANDUMP.match(head):
        return "candump"
    try:
        head.decode("utf-8")
        return "text" if head else None
    except UnicodeDecodeError:
        return None
