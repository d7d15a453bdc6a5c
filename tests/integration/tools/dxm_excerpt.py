#!/usr/bin/env python3
"""Cut time windows out of a candump -l recording and join them into one continuous log
whose every E2E alive counter and SYNC counter still steps by exactly 1 across each join.

Why: the integration tests replay over vcan in real time inside a TCG micro-VM; the whole
recordings (126 s each) do not fit its time budget, their plateaus and alarm changes do.
How: every periodic id of the bus repeats its counter every 2.4 s (JOINT_STATE/SYNC: 2 ms
x 15 and x 240, JOINT_MOTOR/PRESSURE: 20 ms x 15), so a join that skips (or goes back by) a
multiple of 2.4 s, cut 1.9 ms after a 20 ms grid point (between a SYNC burst and the next
SYNC, after the PRESSURE frame), is invisible to the receiver's E2E check. The tool checks
that on the output (and fails if a join shows a counter step other than +1).

usage: dxm_excerpt.py [--quantize-us Q] IN.log[.gz] OUT.log OUT.json START:END [START:END ...]
  --quantize-us Q: floor every output timestamp to a multiple of Q us (e.g. 1000). A SYNC
  and the frames that follow it then share a timestamp and canplayer sends them back to back
  instead of sleeping between them: in a slow VM each of those sleeps can outlast the 3 ms
  a receiver waits for a sample set. The SYNC period stays 2 ms.
  START/END: seconds after the recording's epoch (its first timestamp, floored to 1 s);
  each END is moved to the nearest join point (START of the next window + k x 2.4 s).
OUT.json: {"epoch_us", "windows": [{"src_start_s", "src_end_s", "out_start_s", "out_end_s"}],
           "frames", "frames_id": {"0x181": n, ...}}  (out_* also relative to the epoch)
"""
import bisect
import gzip
import json
import sys

PERIOD_US = 2_400_000  # common period of every counter on the bus
GRID_US = 20_000
CUT_OFFSET_US = 1_900
E2E_IDS = set(range(0x181, 0x187)) | set(range(0x281, 0x287)) | {0x190}
SYNC_ID = 0x080


def parse(path):
    """[(t_us, rest_of_line_after_timestamp)] of the frame lines, in file order."""
    opener = gzip.open if path.endswith(".gz") else open
    out = []
    with opener(path, "rt") as f:
        for line in f:
            if not line.startswith("("):
                continue
            stamp, rest = line[1:].split(")", 1)
            sec, usec = stamp.split(".")
            out.append((int(sec) * 1_000_000 + int(usec), rest.rstrip("\n")))
    return out


def cut_point(t_s, epoch_us):
    """The join point nearest t_s: on the 20 ms grid, plus 1.9 ms."""
    rel = round(t_s * 1e6 / GRID_US) * GRID_US + CUT_OFFSET_US
    return epoch_us + rel


def frame_id_counter(rest):
    """(can id, counter or None) of 'can0 181#0011...'."""
    ident, data = rest.split()[1].split("#", 1)
    can_id = int(ident, 16)
    if can_id == SYNC_ID:
        return can_id, int(data[0:2], 16)
    if can_id in E2E_IDS and len(data) >= 14:
        return can_id, int(data[12:14], 16) & 0x0F
    return can_id, None


def main(argv):
    quantum = 1
    if len(argv) > 2 and argv[1] == "--quantize-us":
        quantum = int(argv[2])
        argv = argv[:1] + argv[3:]
    if len(argv) < 5:
        sys.exit(__doc__)
    src, out_log, out_json = argv[1:4]
    wins = [tuple(float(x) for x in w.split(":")) for w in argv[4:]]
    frames = parse(src)
    epoch_us = frames[0][0] // 1_000_000 * 1_000_000
    starts = [cut_point(a, epoch_us) for a, _ in wins]
    ends = []
    for i, (_, b) in enumerate(wins):
        want = epoch_us + round(b * 1e6)
        if i + 1 < len(wins):
            nxt = starts[i + 1]
            end = nxt + round((want - nxt) / PERIOD_US) * PERIOD_US
        else:
            end = cut_point(b, epoch_us)
        if end <= starts[i]:
            sys.exit(f"dxm_excerpt: window {i} ({wins[i][0]}:{wins[i][1]}) is empty after snapping")
        ends.append(end)

    times = [t for t, _ in frames]
    ids_of = [frame_id_counter(rest) for _, rest in frames]
    out, meta, base = [], [], starts[0]
    last = {}  # can id -> counter of its last frame written
    for a, b in zip(starts, ends):
        lo, hi = bisect.bisect_left(times, a), bisect.bisect_left(times, b)
        take = list(range(lo, hi))
        if out:
            # Bus arbitration moves a frame by up to ~2 ms, so a time cut can keep a PRESSURE
            # or JOINT_MOTOR frame on both sides of a join, or on neither: per id, drop the
            # copies of counters already sent, or pull the one missing frame from just before.
            first = {}
            for k in take:
                can_id, c = ids_of[k]
                if c is not None and can_id not in first:
                    first[can_id] = (k, c)
            drop, pull = set(), []
            for can_id, (k, c) in first.items():
                if can_id not in last:
                    continue
                want = last[can_id] % 240 + 1 if can_id == SYNC_ID else (last[can_id] + 1) % 15
                if c == want:
                    continue
                if c == last[can_id]:
                    drop.add(k)
                else:
                    back = [j for j in range(lo - 1, max(lo - 40, 0), -1) if ids_of[j][0] == can_id][:1]
                    if back and ids_of[back[0]][1] == want:
                        pull.append(back[0])
            take = sorted(pull) + [k for k in take if k not in drop]
        start = len(out)
        for k in take:
            t, rest = frames[k]
            out.append((t - a + base, rest))
            can_id, c = ids_of[k]
            if c is not None:
                last[can_id] = c
        out[start:] = sorted(out[start:], key=lambda x: x[0])
        meta.append({"src_start_s": (a - epoch_us) / 1e6, "src_end_s": (b - epoch_us) / 1e6,
                     "out_start_s": (base - epoch_us) / 1e6, "out_end_s": (base + b - a - epoch_us) / 1e6,
                     "first_frame": start})
        base += b - a
    out.sort(key=lambda x: x[0])

    # Across every join, each counter must step by exactly 1 (E2E: mod 15, SYNC: 1..240).
    last = {}
    joins = {m["first_frame"] for m in meta[1:]}
    for k, (_, rest) in enumerate(out):
        can_id, c = frame_id_counter(rest)
        if c is None:
            continue
        if k >= min(joins, default=len(out)) and can_id in last:
            prev_k, prev_c = last[can_id]
            crosses = any(prev_k < j <= k for j in joins)
            want = prev_c % 240 + 1 if can_id == SYNC_ID else (prev_c + 1) % 15
            if crosses and c != want:
                sys.exit(f"dxm_excerpt: id 0x{can_id:03X} counter {prev_c} -> {c} across a join "
                         f"(frame {k}): the windows do not keep the counters continuous")
        last[can_id] = (k, c)

    ids = {}
    with open(out_log, "w") as f:
        for t, rest in out:
            t = t // quantum * quantum
            f.write(f"({t // 1_000_000}.{t % 1_000_000:06d}){rest}\n")
            can_id = rest.split()[1].split("#", 1)[0]
            ids[f"0x{int(can_id, 16):03X}"] = ids.get(f"0x{int(can_id, 16):03X}", 0) + 1
    for m in meta:
        del m["first_frame"]
    with open(out_json, "w") as f:
        json.dump({"source": src, "epoch_us": epoch_us, "quantum_us": quantum, "windows": meta, "frames": len(out),
                   "frames_id": dict(sorted(ids.items()))}, f, indent=1)


if __name__ == "__main__":
    main(sys.argv)
