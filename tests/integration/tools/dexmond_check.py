#!/usr/bin/env python3
"""Assertions of the dexmond integration tests (tests/integration/test_dexmond_*.sh) on what a
live dexmond published: prints TAP lines ("ok - ..." / "not ok - ...").

  dexmond_check.py CHECK [ARGS] [:: CHECK [ARGS] ...]   with CHECK one of
  tank   --name N --record REC --log LCMLOG --config YAML --dexmon BIN --frames N
         [--acks FILE --daemon-err FILE] [--expect-alarms I:STATE:CAUSE,...]
  faults --record REC --log LCMLOG --excerpt JSON --expected faults.expected --frames-file FILE --config YAML
  link   --record REC --log LCMLOG --events FILE
  status --log LCMLOG --source replay:FILE --malformed N --frames N

REC is dexmond's own record (--record: every message it published, none missed, each stamped
with the wall clock at publish); the checks count and time on it. LCMLOG is what lcm-logger, the
peer on the network, recorded: its dexmon messages must be the record's in order with at most
--peer-miss-pct % missing (it drops when it lags, by design), and it holds the ALARM_ACKs.
Timing: exact where the data is (a threshold change at the sample instant of the set that
completes its delay); else bounded by what the run measured: an ack's send time and the
record's publish time of the change it caused, the processing lag (record time - sample instant) and canplayer's
jitter (the spread of its lag between neighbouring SYNCs), plus dexmond's own design periods.

Independent sources: `dexmon eval` (the model CLI, a separate process) for I_mean; a Python
re-implementation of the ISA-18.2 machine of host/include/dexmon/alarm/alarm.hpp, driven by
the published I_mean series and the YAML settings, for the alarm times; faults.expected (what
the simulator injected) for the fault counts, the replayed log's frame times (on the
receiver's clock) for the timeouts.
Only the standard library, lcm and the generated dexmon types: it runs inside the TCG VM.
"""
import argparse
import datetime
import json
import math
import re
import subprocess
import sys

import lcm
from dexmon import actuator_health_t, alarm_ack_t, alarm_t, dexterity_t, joint_state_t, monitor_status_t

FAILED = 0
NAME = ""
CODE_DEXTERITY_LOW = alarm_t.CODE_DEXTERITY_LOW
NORMAL, UNACKED, ACKED, RTN_UNACKED = (alarm_t.STATE_NORMAL, alarm_t.STATE_UNACKED,
                                       alarm_t.STATE_ACKED, alarm_t.STATE_RTN_UNACKED)
STATE_NAME = {NORMAL: "NORMAL", UNACKED: "UNACKED", ACKED: "ACKED", RTN_UNACKED: "RTN_UNACKED"}


def tap(ok, name, why=""):
    global FAILED
    print(("ok - " if ok else "not ok - ") + (f"{NAME}: " if NAME else "") + name, flush=True)
    if not ok:
        FAILED += 1
        for line in str(why).splitlines()[:12]:
            print("#   " + line)
    return ok


def note(text):
    print("# " + (f"{NAME}: " if NAME else "") + text, flush=True)


# ---- inputs -------------------------------------------------------------------------------

TYPES = {"JOINT_STATE": joint_state_t, "DEXTERITY": dexterity_t, "STATUS": monitor_status_t,
         "ALARM": alarm_t, "ALARM_ACK": alarm_ack_t, "ACTUATOR": actuator_health_t}


def read_log(path, prefix="DEXMON_", kinds=tuple(TYPES)):
    """{suffix: [(event timestamp us, decoded message)]} for the dexmon channels of kinds (the
    timestamp: lcm-logger's receive time, or in dexmond's record its publish time). Python is
    slow in the TCG VM: each file is read once, and only what is asked for decoded."""
    out = {k: [] for k in TYPES}
    for e in lcm.EventLog(path, "r"):
        if e.channel.startswith(prefix):
            k = e.channel[len(prefix):]
            if k in kinds:
                out[k].append((e.timestamp, TYPES[k].decode(e.data)))
    return out


def yaml_scalars(path):
    """The shipped YAML's nested scalar fields as {"alarms.DEXTERITY_LOW.warning_m": "0.30"}
    (block mappings only: all this checker reads; the daemon's own loader is strict)."""
    out, stack = {}, []
    for raw in open(path):
        line = raw.split("#", 1)[0].rstrip()
        if not line.strip() or line.lstrip().startswith("-"):
            continue
        indent = len(line) - len(line.lstrip())
        m = re.match(r"\s*([A-Za-z0-9_]+):\s*(.*)$", line)
        if not m:
            continue
        while stack and stack[-1][0] >= indent:
            stack.pop()
        key = ".".join([k for _, k in stack] + [m.group(1)])
        if m.group(2):
            out[key] = m.group(2).strip()
        else:
            stack.append((indent, m.group(1)))
    return out


def final_status(log):
    return log["STATUS"][-1][1] if log["STATUS"] else None


def raw_events(path, prefix="DEXMON_"):
    """[(channel, bytes)] of dexmond's own channels (not ALARM_ACK, which it receives)."""
    return [(e.channel, bytes(e.data)) for e in lcm.EventLog(path, "r")
            if e.channel.startswith(prefix) and e.channel != prefix + "ALARM_ACK"]


def check_peer(rec_path, log_path, max_miss_pct):
    """lcm-logger's dexmon messages are the record's, in order, a few missing at most."""
    rec, net = raw_events(rec_path), raw_events(log_path)
    k, stray = 0, None
    for i, e in enumerate(net):
        while k < len(rec) and rec[k] != e:
            k += 1
        if k == len(rec):
            stray = i
            break
        k += 1
    miss = len(rec) - len(net)
    pct = 100.0 * miss / max(len(rec), 1)
    tap(stray is None, f"lcm-logger's {len(net)} messages are dexmond's record's, in order",
        f"its message {stray} ({net[stray][0] if stray is not None else ''}) is not in the record after the ones before it")
    tap(0 <= miss and pct <= max_miss_pct, f"lcm-logger missed {miss} of the {len(rec)} published messages "
        f"({pct:.2f} %, at most {max_miss_pct:g} % allowed: it drops when it lags)")


def processing_lag_us(rec):
    """[(utime, lag)] of every JOINT_STATE of the record: how long after its sample instant
    (the SYNC's kernel rx time) dexmond published it (the record's wall-clock stamp)."""
    return [(m.utime, t - m.utime) for t, m in rec["JOINT_STATE"]]


def alarm_publish_times(rec):
    """{seq: wall time dexmond published the alarm event} from the record (first publication)."""
    out = {}
    for t, a in rec["ALARM"]:
        out.setdefault(a.seq, t)
    return out


ACK_LINE = re.compile(r"dexmond: ALARM_ACK code (-?\d+) instance (-?\d+) by '.*': (\d+) alarm\(s\) acknowledged")
ALARM_LINE = re.compile(r"dexmond: bus (\S+Z): alarm \S+ \[(\w+)\] (\w+) #(-?\d+)")


def iso_us(text):
    """us since the epoch of dexmond's bus time "2025-12-06T05:47:26.576058Z" (UTC)."""
    t = datetime.datetime.strptime(text, "%Y-%m-%dT%H:%M:%S.%fZ").replace(tzinfo=datetime.timezone.utc)
    return (t - datetime.datetime(1970, 1, 1, tzinfo=datetime.timezone.utc)) // datetime.timedelta(microseconds=1)


def applied_acks(err_path):
    """dexmond's stderr, in order: each ALARM_ACK it applied as (code, instance, [(t, state,
    alarm name, instance) of the changes it caused]): core.ack() logs those just before main
    logs the ack."""
    out, changes = [], []
    for line in open(err_path, errors="replace"):
        m = ALARM_LINE.search(line)
        if m:
            changes.append((iso_us(m.group(1)), m.group(2), m.group(3), int(m.group(4))))
            continue
        m = ACK_LINE.search(line)
        if m:
            k = int(m.group(3))
            out.append((int(m.group(1)), int(m.group(2)), changes[len(changes) - k:] if k else []))
            changes = []
    return out


# ---- the ISA-18.2 alarm machine (alarm.hpp semantics, written again from its comment) -----

class Machine:
    def __init__(self, low, threshold, deadband, on_delay_us, off_delay_us):
        self.low, self.th, self.db = low, threshold, deadband
        self.on_us, self.off_us = on_delay_us, off_delay_us
        self.state, self.active, self.pending, self.since, self.last = NORMAL, False, False, 0, 0

    def _time(self, t):
        t = max(t, self.last)
        self.last = t
        return t

    def update(self, v, t):
        t = self._time(t)
        if self.active:
            want = v > self.th + self.db if self.low else v < self.th - self.db
        else:
            want = v < self.th if self.low else v > self.th
        if not want:
            self.pending = False
            return None
        if not self.pending:
            self.pending, self.since = True, t
        if t - self.since < (self.off_us if self.active else self.on_us):
            return None
        self.pending = False
        self.active = not self.active
        if self.active:
            self.state = UNACKED
        else:
            self.state = NORMAL if self.state == ACKED else RTN_UNACKED
        return self.state

    def invalid(self, t):  # no value: the delays run on (the next value decides)
        self._time(t)
        return None

    def ack(self, t):
        if self.state == UNACKED:
            self.state = ACKED
            return ACKED
        if self.state == RTN_UNACKED:
            self.state = NORMAL
            return NORMAL
        return None


def alarm_events(log, code):
    """Published state changes of `code` (the repeats with STATUS share the seq): sorted
    [(utime, instance, state, active, value)]."""
    seen, out = set(), []
    for _, a in log["ALARM"]:
        if a.code == code and a.seq not in seen:
            seen.add(a.seq)
            out.append((a.utime, a.instance, a.state, a.active, a.value))
    return sorted(out)


def expected_dexterity_alarms(dex, acks, cfg):
    """Simulate DEXTERITY_LOW [1] warning and [2] critical over the published series:
    valid sets update with I_mean at the set's utime, invalid ones leave the delays running;
    acks (the time dexmond applied each, code/instance) apply between the sets."""
    a = "alarms.DEXTERITY_LOW."
    db = float(cfg[a + "deadband_m"])
    on, off = round(float(cfg[a + "on_delay_s"]) * 1e6), round(float(cfg[a + "off_delay_s"]) * 1e6)
    m = {1: Machine(True, float(cfg[a + "warning_m"]), db, on, off),
         2: Machine(True, float(cfg[a + "critical_m"]), db, on, off)}
    if cfg.get(a + "enabled", "true") != "true":
        return []
    ev, k = [], 0
    acks = sorted(acks)
    for d in dex:
        while k < len(acks) and acks[k][0] < d.utime:
            t, code, inst = acks[k]
            for i in (1, 2):
                if code in (-1, CODE_DEXTERITY_LOW) and inst in (-1, i):
                    s = m[i].ack(t)
                    if s is not None:
                        ev.append((t, i, s, m[i].active, "ack"))
            k += 1
        for i in (1, 2):
            s = m[i].update(d.i_mean_m, d.utime) if d.valid else m[i].invalid(d.utime)
            if s is not None:
                ev.append((d.utime, i, s, m[i].active, "threshold"))
    return ev


def compare_alarms(pub, exp):
    """Pair published and expected changes in order per instance: same state, same time (a
    threshold change at its set's sample instant, an ack's at the time dexmond applied it);
    [(why)] of mismatches."""
    bad = []
    for inst in (1, 2):
        p = [e for e in pub if e[1] == inst]
        x = [e for e in exp if e[1] == inst]
        if len(p) != len(x):
            bad.append(f"instance {inst}: {len(p)} published changes, {len(x)} expected: "
                       f"published {[(e[0], STATE_NAME[e[2]]) for e in p]}, expected "
                       f"{[(e[0], STATE_NAME[e[2]], e[4]) for e in x]}")
            continue
        for (tp, _, sp, ap, _), (tx, _, sx, ax, why) in zip(p, x):
            if sp != sx or ap != ax or tp != tx:
                bad.append(f"instance {inst}: published {STATE_NAME[sp]} at {tp}, expected "
                           f"{STATE_NAME[sx]} ({why}) at {tx}")
    return bad


# ---- dexmon eval --------------------------------------------------------------------------

def eval_cmd(dexmon, config, js, d):
    deg = ",".join("%.17g" % math.degrees(x) for x in js.q_rad)
    qd = ",".join("%.17g" % x for x in js.qd_rad_s)
    qdd = ",".join("%.17g" % x for x in js.qdd_rad_s2)
    return [dexmon, "eval", "--config", config, "--q", deg, "--qd", qd, "--qdd", qdd,
            "--pressure-mpa", "%.17g" % d.pressure_mpa, "--oil", d.oil, "--json"]


def run_evals(cmds):
    """Run the dexmon eval commands two at a time (the VM has two CPUs)."""
    out, procs = [None] * len(cmds), []
    for i, c in enumerate(cmds):
        procs.append((i, subprocess.Popen(c, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)))
        if len(procs) == 2 or i == len(cmds) - 1:
            for j, p in procs:
                so, se = p.communicate()
                out[j] = (p.returncode, so, se)
            procs = []
    return out


def rel(a, b):
    return abs(a - b) / max(abs(b), 1e-300)


# ---- tank: plateaus and DEXTERITY_LOW ----------------------------------------------------

PLATEAUS_MPA = (0.01, 45.0, 70.0, 110.0)
# dexmond's own periods (not tolerances): the alarm tick (daemon/core.hpp kTickUs), a quiet
# socket's link check and the longest reopen backoff (can/socketcan_source.cpp), the snapshot
# period while no set forms (core.hpp kSnapshotUs).
TICK_US, LINK_CHECK_US, BACKOFF_MAX_US, SNAPSHOT_US = 10000, 1000000, 1000000, 100000


def ack_times(args, rec, net):
    """The acks as dexmond applied them: [(t_us, code, instance)], from its stderr (the time of
    the changes each caused), the agent's send times for the rest. TAP: every ack sent was
    applied, each within [its send time, the record's publish time of the change it caused]
    (lcm-logger's receive time is no bound: LCM stamps a message when its thread reads it)."""
    sent = [l.split() for l in open(args.acks) if l.startswith("ack ")]  # ack WALL_US CODE INST SEQ STATE
    applied = applied_acks(args.daemon_err)
    tap(len(applied) == len(sent), f"dexmond applied every acknowledgement the agent sent ({len(sent)})",
        f"sent {len(sent)}, dexmond's stderr names {len(applied)}")
    recv = {a.utime: t for t, a in net["ALARM_ACK"]}  # the agent's send time -> lcm-logger's receive time
    pub = alarm_publish_times(rec)
    seq_of = {(a.utime, a.instance, STATE_NAME[a.state]): a.seq for _, a in rec["ALARM"] if a.code == CODE_DEXTERITY_LOW}
    out, bad, lags = [], [], []
    for (wall, code, inst, _, _), (_, _, changes) in zip((l[1:] for l in sent), applied):
        t_sent = lo = int(wall)
        if not changes:
            out.append((lo, int(code), int(inst)))
            continue
        t, state, _, c_inst = changes[0]
        seq = seq_of.get((t, c_inst, state))
        hi = pub.get(seq)
        if hi is None or not lo <= t <= hi:
            bad.append(f"ack sent at {t_sent} (lcm-logger got it at {recv.get(t_sent)}) applied at {t}, "
                       f"its change published at {hi}")
        lags.append(t - lo)
        out.append((t, int(code), int(inst)))
    tap(not bad, f"each ack applied between its sending and the publication of the change it caused "
        f"(applied {max(lags, default=0) / 1000:.1f} ms after sending at most)", "\n".join(bad))
    note(f"{len(recv)} of the {len(sent)} ALARM_ACKs in lcm-logger's log")
    return out


def check_tank(args):
    cfg = yaml_scalars(args.config)
    log = read_log(args.record)  # every message dexmond published
    net = read_log(args.log, kinds=("ALARM_ACK",))  # lcm-logger's: the acks (check_peer: the rest)
    js, dex, st = log["JOINT_STATE"], log["DEXTERITY"], final_status(log)
    if not tap(st is not None and len(dex) > 0, "dexmond published DEXTERITY and STATUS",
               f"{len(dex)} DEXTERITY, {len(log['STATUS'])} STATUS"):
        return
    # Everything was published: a JOINT_STATE and (decimation 1) a DEXTERITY per evaluation
    # (each sample set, and each invalid snapshot published while no set forms).
    tap(len(js) == st.evaluations, "every evaluation's JOINT_STATE is in dexmond's record",
        f"{len(js)} JOINT_STATE recorded, STATUS says {st.evaluations} evaluations")
    by_t = {m.utime: m for _, m in js}
    sets = [m for _, m in dex if m.utime in by_t]
    tap(len(sets) == len(js) == len(dex) == st.evaluations,
        "one DEXTERITY per JOINT_STATE (same utime)",
        f"{len(dex)} DEXTERITY, {len(sets)} matching a JOINT_STATE, {st.evaluations} evaluations")
    check_peer(args.record, args.log, args.peer_miss_pct)
    valid = [d for d in sets if d.valid]
    tap(st.frames_total == args.frames, f"dexmond read all {args.frames} replayed frames",
        f"frames_total {st.frames_total}, kernel drops {st.kernel_drops}")
    tap(len(valid) >= 0.5 * len(sets), f"at least half of the sets valid ({len(valid)} of {len(sets)}, "
        f"{st.sample_sets_partial} partial: the rest come late from a busy VM)")
    lag = processing_lag_us(log)
    lags = sorted(l for _, l in lag)
    note(f"{st.frames_total} frames, {st.sample_sets} sets ({st.sample_sets_partial} partial), "
         f"{len(valid)} valid, kernel drops {st.kernel_drops}; published {lags[len(lags) // 2] / 1000:.1f} ms "
         f"(median), {lags[-1] / 1000:.1f} ms (max) after the sample instant")

    # At every plateau: a resting valid state, and (once) the fastest-moving valid state.
    picks = []
    for p in PLATEAUS_MPA:
        rest = [d for d in valid if abs(d.pressure_mpa - p) < 0.2 + 0.002 * p
                and max(abs(x) for x in by_t[d.utime].qd_rad_s) < 0.01]
        if not tap(len(rest) >= 100, f"{p:g} MPa plateau: resting valid sets published ({len(rest)})"):
            continue
        i_live = sorted(d.i_mean_m for d in rest)
        note(f"{p:g} MPa plateau: live I_mean median {i_live[len(i_live) // 2]:.4f} m "
             f"(min {i_live[0]:.4f}, max {i_live[-1]:.4f}) over {len(rest)} sets")
        picks.append((f"{p:g} MPa plateau at rest", rest[len(rest) // 2]))
    moving = max(valid, key=lambda d: max(abs(x) for x in by_t[d.utime].qd_rad_s))
    picks.append((f"fastest valid set ({moving.pressure_mpa:.3g} MPa, max |qd| "
                  f"{max(abs(x) for x in by_t[moving.utime].qd_rad_s):.3f} rad/s)", moving))
    results = run_evals([eval_cmd(args.dexmon, args.config, by_t[d.utime], d) for _, d in picks])
    for (what, d), (rc, so, se) in zip(picks, results):
        if not tap(rc == 0, f"dexmon eval runs for the {what}", se):
            continue
        e = json.loads(so)
        diffs = [("i_mean_m", d.i_mean_m, e["i_mean_m"])]
        diffs += [(f"dis_m[{i}]", d.dis_m[i], e["dis_m"][i]) for i in range(3)]
        diffs += [(f"axis_accel_m_s2[{i}]", d.axis_accel_m_s2[i], e["axes_m_s2"][i]) for i in range(3)]
        diffs += [(f"tau_mod_nm[{j}]", d.tau_mod_nm[j], e["tau_mod_nm"][j]) for j in range(6)]
        diffs += [("viscosity_cst", d.viscosity_cst, e["nu_cst"])]
        worst = max(diffs, key=lambda x: rel(x[1], x[2]))
        tap(rel(worst[1], worst[2]) <= 1e-6,
            f"{what}: I_mean {d.i_mean_m:.6f} m = dexmon eval {e['i_mean_m']:.6f} m (1e-6 relative, "
            f"and Dis, axes, tau_mod, nu; worst {worst[0]} {rel(worst[1], worst[2]):.1e})",
            f"live {worst[1]!r}, eval {worst[2]!r}")

    # DEXTERITY_LOW: the published changes against the machine driven by the published series
    # and the acks where dexmond applied them (when an ack lands depends on the machine's load;
    # tests/unit/test_daemon_excerpt.cpp pins the ack-caused kinds down at exact bus times).
    acks = ack_times(args, log, net) if args.acks else []
    exp = expected_dexterity_alarms([d for _, d in dex], acks, cfg)
    pub = alarm_events(log, CODE_DEXTERITY_LOW)
    bad = compare_alarms(pub, exp)
    tap(not bad, f"DEXTERITY_LOW: {len(pub)} published changes = the {len(exp)} the I_mean series, "
        f"thresholds, deadband, delays and {len(acks)} acks as applied imply (at the same times)", "\n".join(bad))
    for t, inst, s, act, why in exp:
        note(f"DEXTERITY_LOW #{inst} -> {STATE_NAME[s]} at {t} ({why})")
    kinds = {(i, STATE_NAME[s], w) for _, i, s, _, w in exp}
    if args.expect_alarms:
        want = {tuple(x.split(":")) for x in args.expect_alarms.split(",")}
        want = {(int(i), s, w) for i, s, w in want}
        tap(want <= kinds, f"the excerpt exercises {sorted(want)}", f"only {sorted(kinds)}")
        note(f"the kinds of change this run showed: {sorted(kinds)}")
    else:
        n_thr = sum(1 for e in exp if e[4] == "threshold")
        tap(n_thr == 0 and not pub, "no DEXTERITY_LOW change (I_mean stays above 0.30 m)",
            f"expected {exp}, published {pub}")


# ---- faults ------------------------------------------------------------------------------

def parse_expected(path):
    rows = []
    for line in open(path):
        w = line.split("#")[0].split()
        if w:
            rows.append((w[0], dict(kv.split("=", 1) for kv in w[1:] if "=" in kv)))
    return rows


def expected_counts(rows):
    """Per-id verdict counts a receiver must report for the injected faults. A 4-bit alive
    counter shows n lost frames as a jump of (n + 1) mod 15, so n frames of a silence count
    as ((n + 1) mod 15) - 1 lost; SYNC's 1..240 counter the same mod 240."""
    want = {}

    def add(can_id, key, n):
        want.setdefault(can_id, {}).setdefault(key, 0)
        want[can_id][key] += n

    for kind, kv in rows:
        if kind == "crc":
            i, n = int(kv["id"], 16), int(kv["applied"])
            add(i, "wrong_crc", n)
            add(i, "lost", n)          # the next accepted frame's counter jumps over them
            add(i, "ok_some_lost", 1)
        elif kind == "drop" and int(kv["id"], 16) < 0x700:
            i, n = int(kv["id"], 16), int(kv["applied"])
            add(i, "lost", n)
            add(i, "ok_some_lost", 1)
        elif kind == "repeat":
            add(int(kv["id"], 16), "repeated", int(kv["applied"]))
        elif kind == "silent":
            node = int(kv["node"])
            ids = [(0x190, int(kv["data"]))] if node == 16 else \
                [(0x180 + node, int(kv["data"])), (0x280 + node, int(kv["motor"]))]
            for i, n in ids:
                if n:
                    add(i, "lost", (n + 1) % 15 - 1)
                    add(i, "ok_some_lost", 1)
        elif kind == "sync_missing":
            n = int(kv["applied"])
            add(0x080, "lost", n % 240)
            add(0x080, "ok_some_lost", 1)
    return want


def src_to_out(windows, t_src):
    for w in windows:
        if w["src_start_s"] <= t_src < w["src_end_s"]:
            return t_src - w["src_start_s"] + w["out_start_s"]
    return None


def read_frames(path):
    """Lines '(log time) can0 id#data' of the replayed log (pre-filtered by the test) ->
    [(log_us, id, data)]."""
    out = []
    for line in open(path):
        m = re.match(r"\((\d+)\.(\d{6})\) \S+ ([0-9A-Fa-f]+)#(\S*)", line)
        if m:
            out.append((int(m.group(1)) * 1000000 + int(m.group(2)), int(m.group(3), 16), m.group(4)))
    return out


def log_to_wall(frames, js):
    """Map the replayed log's time to the receiver's clock: pair each published sample set
    (JOINT_STATE with a SYNC counter; utime = the kernel rx time of its SYNC) with its SYNC
    frame in the log (in order, by counter, skipping sets the logger may have missed), and
    return f(log_us) = log_us + the offset of the nearest pair (local: canplayer's lag)."""
    import bisect
    syncs = [(t, int(d[:2], 16)) for t, i, d in frames if i == 0x080 and len(d) >= 2]
    pairs, k = [], 0
    for m in js:
        if m.sync_counter < 0:
            continue
        while k < len(syncs) and syncs[k][1] != m.sync_counter:
            k += 1
        if k == len(syncs):
            break
        pairs.append((syncs[k][0], m.utime - syncs[k][0]))
        k += 1
    keys = [p[0] for p in pairs]

    def f(log_us):
        i = min(max(bisect.bisect_left(keys, log_us), 0), len(keys) - 1)
        if i > 0 and abs(keys[i - 1] - log_us) < abs(keys[i] - log_us):
            i -= 1
        return log_us + pairs[i][1]

    def jitter(log_us, span_us=1000000):
        """How much canplayer's lag changed between neighbouring SYNCs within span_us of
        log_us: the uncertainty of f for a frame between two SYNCs."""
        a, b = bisect.bisect_left(keys, log_us - span_us), bisect.bisect_right(keys, log_us + span_us)
        d = [abs(pairs[i][1] - pairs[i - 1][1]) for i in range(max(a, 1), min(b, len(pairs)))]
        return max(d, default=0)
    return f, len(pairs), jitter


def check_faults(args):
    cfg = yaml_scalars(args.config)
    log = read_log(args.record)
    ex = json.load(open(args.excerpt))
    rows = parse_expected(args.expected)
    st = final_status(log)
    if not tap(st is not None, "dexmond published STATUS"):
        return
    want = expected_counts(rows)
    frames = {int(k, 16): n for k, n in ex["frames_id"].items()}
    bad = []
    for k, can_id in enumerate(st.can_id):
        got = {"ok": st.frames_ok[k], "ok_some_lost": st.frames_ok_some_lost[k], "lost": st.frames_lost[k],
               "repeated": st.frames_repeated[k], "wrong_crc": st.frames_wrong_crc[k],
               "invalid": st.frames_invalid[k]}
        w = {key: 0 for key in got}
        w.update(want.get(can_id, {}))
        w["ok"] = frames.get(can_id, 0) - w["ok_some_lost"] - w["repeated"] - w["wrong_crc"] - w["invalid"]
        for key in got:
            if got[key] != w[key]:
                bad.append(f"0x{can_id:03X} {key}: {got[key]}, want {w[key]}")
    tap(not bad, "STATUS per-id verdicts = faults.expected (wrong CRC, lost, repeated, OK) for "
        f"all {len(st.can_id)} ids", "\n".join(bad))
    for kind in ("crc", "drop", "repeat"):
        n = sum(int(kv["applied"]) for k, kv in rows if k == kind)
        note(f"{kind}: {n} frames injected; dexmond counted "
             + {"crc": f"{sum(st.frames_wrong_crc)} wrong CRC", "drop": f"{sum(st.frames_lost)} lost (all causes)",
                "repeat": f"{sum(st.frames_repeated)} repeated"}[kind])
    tap(st.frames_total == ex["frames"], f"frames_total {st.frames_total} = the {ex['frames']} replayed")
    tap(st.kernel_drops == 0 and st.frames_unknown_id == 0, "no kernel drops, no unknown ids",
        f"kernel_drops {st.kernel_drops} (the VM could not keep up), unknown {st.frames_unknown_id}")
    check_peer(args.record, args.log, args.peer_miss_pct)

    # Timeouts: the receiver's time of the last frame before each silence (the log's time
    # mapped onto the sets' kernel timestamps), against the published flags and reasons.
    period_us = round(float(cfg["bus.sync_period_s"]) * 1e6)
    stale_j_us = int(cfg["bus.joint_stale_periods"]) * period_us
    stale_p_us = round(float(cfg["bus.pressure_stale_s"]) * 1e6)
    lost_us = round(float(cfg["bus.node_lost_s"]) * 1e6)
    partial_us = round(float(cfg["bus.partial_after_periods"]) * period_us)
    js = [m for _, m in log["JOINT_STATE"]]
    dex = [m for _, m in log["DEXTERITY"]]
    fr = read_frames(args.frames_file)
    to_wall, n_pairs, jitter = log_to_wall(fr, js)
    if not tap(n_pairs > 0.5 * frames.get(0x080, 0), f"{n_pairs} of {frames.get(0x080, 0)} sample sets in the log "
               "paired with their SYNC (the receiver's clock for the log's times)"):
        return
    W, epoch = ex["windows"], ex["epoch_us"]
    # recording time -> the excerpt's time -> the replayed log's (stretched from its first frame)
    log_at = lambda t_src_s: args.t0_us + round((epoch + src_to_out(W, t_src_s) * 1e6 - args.t0_us) * args.stretch)
    wall = lambda t_src_s: to_wall(log_at(t_src_s))

    def last_before(ids, t_log):
        c = [t for t, i, _ in fr if i in ids and t < t_log]
        return to_wall(c[-1]) if c else None

    def first_from(ids, t_log):
        return next((to_wall(t) for t, i, _ in fr if i in ids and t >= t_log), None)

    for kind, kv in rows:
        if kind == "silent":
            node, dur = int(kv["node"]), float(kv["duration_s"])
            t_ev = log_at(float(kv["t_s"]))
            ids = {0x190} if node == 16 else {0x180 + node}
            last = last_before(ids, t_ev + 1)
            back = first_from(ids, t_ev + round(dur * 1e6) - 5000)
            timeout = stale_p_us if node == 16 else stale_j_us
            if node == 16:
                seq = [(d.utime, bool(d.invalid_reasons & dexterity_t.INVALID_PRESSURE_STALE)) for d in dex]
            else:
                seq = [(m.utime, bool(m.flags[node - 1] & joint_state_t.FLAG_STALE)) for m in js]
            # No set flags it before the timeout, every one from the timeout (plus one period)
            # until the frames come back does. Staleness is judged when a set closes (sample_sets.hpp): with the silent
            # joint missing, at the next SYNC or at the partial deadline, whichever is first,
            # so a set is early only if it flags it and closed, at the latest, before the
            # timeout (the next set's utime is the next SYNC's rx time; a SYNC late on the bus
            # lets the deadline close the set).
            nxt = {t: u for (t, _), (u, _) in zip(seq, seq[1:])}
            closed_by = lambda t: min(nxt.get(t, t + partial_us), t + partial_us)
            early = [t - last for t, f in seq if last < t and f and closed_by(t) - last < timeout]
            late = [t - last for t, f in seq if last + timeout + period_us <= t < back - period_us and not f]
            first = next((t - last for t, f in seq if last < t < back and f), None)
            tap(not early and not late and first is not None,
                f"silent node {node} ({dur:g} s): stale flagged {(first or 0) / 1000:.1f} ms after its last frame "
                f"(timeout {timeout / 1000:g} ms; none flagged by a set closed before the timeout, all "
                "from timeout + 1 period on)",
                f"flagged early at {early[:3]} us, not flagged at {late[:3]} us after the last frame {last}")
            # every set that flags it stale is published invalid (on the receiver's clock the
            # silence can be shorter than in the log: canplayer late before it, on time after)
            stale_at = {t for t, f in seq if last < t < back and f}
            gap = [d for d in dex if d.utime in stale_at]
            tap(gap and len(gap) == len(stale_at) and not any(d.valid for d in gap),
                f"silent node {node}: DEXTERITY invalid at each of the {len(stale_at)} sets that flag it stale "
                f"(the silence lasted {(back - last) / 1000:.1f} ms as received)",
                f"{sum(d.valid for d in gap)} valid of {len(gap)}")
            if dur * 1e6 > lost_us:
                # its last HEARTBEAT on the receiver's clock, to within canplayer's jitter there;
                # then lost at the first set (a period apart) and the first alarm tick after it
                hb = last_before({0x700 + node}, t_ev + 1)
                j = jitter(t_ev)
                sets = [d.utime for d in dex if d.utime > hb and d.invalid_reasons & dexterity_t.INVALID_NODE_LOST]
                al = [a.utime for _, a in log["ALARM"] if a.code == alarm_t.CODE_NODE_LOST
                      and a.instance == node and a.active and a.utime > hb]
                early = [d.utime for d in dex if hb < d.utime < hb + lost_us - period_us - j
                         and d.invalid_reasons & dexterity_t.INVALID_NODE_LOST]
                ok = sets and al and not early and -period_us - j <= sets[0] - hb - lost_us <= period_us + j \
                    and -j <= al[0] - hb - lost_us <= TICK_US + j
                tap(ok, f"silent node {node}: NODE_LOST alarm {((al[0] if al else 0) - hb) / 1e6:.4f} s, first "
                    f"NODE_LOST set {((sets[0] if sets else 0) - hb) / 1e6:.4f} s after its last HEARTBEAT "
                    f"(node_lost_s {lost_us / 1e6:g}; none before; within a tick / a period after, "
                    f"+- canplayer's jitter there {j / 1000:.1f} ms)",
                    f"last heartbeat {hb}, first NODE_LOST set {sets[:1]}, alarm {al[:1]}, early {early[:2]}")
        elif kind in ("encoder_fault", "pressure_fault"):
            bit = dexterity_t.INVALID_ENCODER_FAULT if kind == "encoder_fault" else dexterity_t.INVALID_PRESSURE_FAULT
            a_us, b_us = wall(float(kv["first_s"])), wall(float(kv["last_s"]))
            j = max(jitter(log_at(float(kv["first_s"]))), jitter(log_at(float(kv["last_s"]))))
            inside = [d for d in dex if a_us + 3 * period_us + j <= d.utime <= b_us - j and d.sync_counter >= 0]
            near = [d for d in dex if a_us - j <= d.utime <= b_us + j + period_us]  # a fault shorter than the jitter
            what = f"joint {kv['joint']}" if kind == "encoder_fault" else f"pressure {kv['band']}"
            # A set that closed without the faulty node's frame (partial: the VM was late) cannot
            # know the fault; it is invalid for being partial.
            other = dexterity_t.INVALID_PARTIAL_SET | dexterity_t.INVALID_JOINT_STALE | dexterity_t.INVALID_PRESSURE_STALE
            bad = [(d.utime - a_us, d.invalid_reasons) for d in inside if d.valid or not d.invalid_reasons & (bit | other)]
            n_bit = sum(1 for d in inside if d.invalid_reasons & bit)
            seen = any(d.invalid_reasons & bit for d in near)
            tap(seen and not bad and n_bit >= 0.5 * len(inside),
                f"{kind} {what} ({float(kv['duration_s']):g} s): flagged; DEXTERITY invalid throughout, {n_bit} of "
                f"{len(inside)} sets more than canplayer's jitter ({j / 1000:.1f} ms) inside it with the fault's "
                "reason bit (the rest partial)",
                f"(us after the fault's first frame, reasons) not flagged: {bad[:4]}; reason bit seen: {seen}")
            after = [d for d in dex if d.utime > b_us + j][:250]
            tap(any(d.valid for d in after), f"{kind} {what}: DEXTERITY valid again afterwards")
        elif kind == "sync_missing" and float(kv["duration_s"]) >= 1.0:
            a_us, b_us = wall(float(kv["first_s"])), wall(float(kv["last_s"]))
            j = max(jitter(log_at(float(kv["first_s"]))), jitter(log_at(float(kv["last_s"]))))
            inside = [d for d in dex if a_us + j < d.utime < b_us - j]
            # a snapshot every SNAPSHOT_US from SNAPSHOT_US after the last set
            want = int((b_us - a_us - 2 * j) // SNAPSHOT_US) - 1
            tap(len(inside) >= want and not any(d.valid for d in inside),
                f"SYNC missing {float(kv['duration_s']):g} s: {len(inside)} DEXTERITY meanwhile (at least {want}: "
                f"one each {SNAPSHOT_US / 1000:g} ms), all invalid (never silence, never stale-valid)",
                f"{sum(d.valid for d in inside)} valid")


# ---- link down/up ------------------------------------------------------------------------

def check_link(args):
    """The events file holds the wall times around each `ip link` command (down_us, down_done_us,
    up_us, up_done_us). dexmond notices a down at once (ENETDOWN on its socket) or by its link
    check of a quiet socket, and an up by its next reopen attempt: within those periods and
    its processing lag (the longest this run: record time - sample instant) after the command."""
    log = read_log(args.record)
    ev = dict(l.split() for l in open(args.events) if len(l.split()) == 2)
    down, down_done, up, up_done = (int(ev[k]) for k in ("down_us", "down_done_us", "up_us", "up_done_us"))
    st = final_status(log)
    lag = max((l for _, l in processing_lag_us(log)), default=0)
    alarms = [a for _, a in log["ALARM"] if a.code == alarm_t.CODE_CAN_INTERFACE_DOWN]
    act = [a for a in alarms if a.active and a.state == UNACKED]
    clr = [a for a in alarms if not a.active]
    hi_down = down_done + LINK_CHECK_US + lag
    tap(act and down <= act[0].utime <= hi_down,
        f"CAN_INTERFACE_DOWN active {((act[0].utime if act else 0) - down) / 1e6:.3f} s after ip link down "
        f"(within the link check {LINK_CHECK_US / 1e6:g} s + the run's processing lag {lag / 1e6:.3f} s)",
        f"down at {down}..{down_done}, events {[(a.utime, a.state) for a in alarms]}")
    hi_up = up_done + BACKOFF_MAX_US + TICK_US + lag
    tap(clr and up <= clr[0].utime <= hi_up,
        f"CAN_INTERFACE_DOWN cleared {((clr[0].utime if clr else 0) - up) / 1e6:.3f} s after ip link up "
        f"(within the reopen backoff {BACKOFF_MAX_US / 1e6:g} s + a tick + the processing lag {lag / 1e6:.3f} s)",
        f"up at {up}..{up_done}, events {[(a.utime, a.state) for a in alarms]}")
    tap(st is not None and st.interface_reopens >= 1, f"STATUS counts the reopen ({st.interface_reopens if st else '-'})")
    check_peer(args.record, args.log, args.peer_miss_pct)
    dex = [m for _, m in log["DEXTERITY"]]
    meanwhile = [d for d in dex if down_done < d.utime < up]
    tap(meanwhile and not any(d.valid for d in meanwhile),
        f"while down: DEXTERITY still published ({len(meanwhile)}), all invalid")
    after = [d for d in dex if d.utime > up and d.valid]
    tap(bool(after), f"after up: valid DEXTERITY again ({len(after)}, first "
        f"{((after[0].utime if after else 0) - up) / 1e6:.2f} s after up)")


def check_status(args):
    """The final STATUS of one replay (STATUS.source = args.source) against the counts."""
    log = read_log(args.log)
    mine = [m for _, m in log["STATUS"] if m.source == args.source]
    if not tap(bool(mine), f"dexmond published STATUS for {args.source}"):
        return
    st = max(mine, key=lambda m: (m.frames_total + m.malformed_lines, m.utime))
    tap(st.malformed_lines == args.malformed, f"STATUS malformed_lines {st.malformed_lines} = {args.malformed} "
        "counted by the test's own grammar")
    tap(st.frames_total == args.frames, f"STATUS frames_total {st.frames_total} = {args.frames} frame lines")


def parser():
    ap = argparse.ArgumentParser(description="dexmond integration checks (TAP)")
    ap.add_argument("what", choices=["tank", "faults", "link", "status"])
    ap.add_argument("--name", default="")
    ap.add_argument("--log", required=True, help="lcm-logger's log")
    ap.add_argument("--record", help="dexmond's own record (--record)")
    ap.add_argument("--daemon-err", help="dexmond's stderr (the acks it applied)")
    ap.add_argument("--peer-miss-pct", type=float, default=2.0,
                    help="how much of what dexmond published lcm-logger may miss, %%")
    ap.add_argument("--config")
    ap.add_argument("--dexmon")
    ap.add_argument("--acks")
    ap.add_argument("--expect-alarms", default="")
    ap.add_argument("--excerpt")
    ap.add_argument("--excerpt-log")
    ap.add_argument("--expected")
    ap.add_argument("--frames-file")
    ap.add_argument("--stretch", type=float, default=1.0)
    ap.add_argument("--t0-us", type=int, default=0)
    ap.add_argument("--events")
    ap.add_argument("--malformed", type=int)
    ap.add_argument("--frames", type=int)
    ap.add_argument("--source")
    return ap


def main(argv):
    """Several checks in one process (Python starts slowly in the VM): separate them by ::."""
    global NAME
    jobs, cur = [], []
    for a in argv:
        if a == "::":
            jobs.append(cur)
            cur = []
        else:
            cur.append(a)
    jobs.append(cur)
    run = {"tank": check_tank, "faults": check_faults, "link": check_link, "status": check_status}
    for job in jobs:
        args = parser().parse_args(job)
        NAME = args.name
        try:
            run[args.what](args)
        except Exception as e:  # a crash of the checker is a failed check, not a silent skip
            tap(False, f"{args.what} checker ran to the end", f"{type(e).__name__}: {e}")
    return 1 if FAILED else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
