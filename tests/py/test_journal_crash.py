"""Crash safety of dexmond's alarm journal: a loop of kill -9 at random points of its progress
while dexmond replays a recording whose alarms change every second (made here by dexmon-sim: pressure stepping
across DEPTH_RATING's threshold, nodes falling silent), each restart on the same journal.

After every kill the journal passes PRAGMA integrity_check; at the end, every ALARM change dexmond
published (on loopback udpm) is in the journal; each restart republishes
exactly the journal's non-NORMAL alarm states, and those equal the last published ones, but for
changes journaled and not yet published when the kill came (journal first, by construction;
counted). What was published is read off the udpm group by the test's own socket (no loss).

In 20 of the rounds the journal file is damaged: between two runs replaced by a new empty file or
by an older copy of the journal (the test keeps the one it replaces, as an operator's `mv` would),
or truncated; while dexmond runs replaced by a new empty file or truncated (dexmond keeps what it
had aside, PATH.kept-T or PATH.damaged-T, and writes a fresh journal). Every run also gets a
signed `ack all` and the previous run's command again (same operator, seq and utime): no seq is
applied twice, on the bus (ALARM_RESULT, MAC checked with Python's hmac) or in the journals, and
every applied verdict published is in a journal. What a truncation destroys is read by the test
just before it truncates, and counts as journaled only then (the bytes are gone: no program can
keep them).
DEXMON_CRASH_KILLS sets the number of kills (default 200)."""
import glob
import os
import random
import signal
import socket
import sqlite3
import struct
import subprocess
import sys
import threading
import time

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OUT = os.path.join(ROOT, os.environ.get("OUT", "build/default"))
DEXMOND = os.path.join(OUT, "bin", "dexmond")
SIM = os.path.join(OUT, "bin", "dexmon-sim")
sys.path.insert(0, os.path.join(ROOT, "build", "lcm", "python"))
from dexmon import alarm_command_t, alarm_result_t, alarm_t  # noqa: E402
from test_command_verdicts import mac_of  # noqa: E402

KILLS = int(os.environ.get("DEXMON_CRASH_KILLS", "200"))
SPEED = 20  # the 12-s recording in 0.6 s
ARM = "crash-arm"
OPERATOR = "alice"
# the rounds whose journal is damaged, and how: 4 of each kind, between runs or while one runs
FAULTS = ["empty file", "older copy", "truncated", "replaced live", "truncated live"]

SCENARIO = """duration_s 12
seed 5
oil hydraulic_22
posture_deg 0 30 -30 0 45 0
encoder_noise_counts 0.3
temperature 0 2.0
""" + "".join(f"pressure {t} {p}\npressure {t + 0.2} {q}\n" for t, p, q in
              [(k + 0.0, 100 if k % 2 == 0 else 115, 115 if k % 2 == 0 else 100) for k in range(1, 11)]) + \
    "".join(f"at {t} silent {n} 0.6\n" for t, n in [(0.5, 3), (2.5, 5), (4.5, 16), (6.5, 1), (8.5, 2), (10.5, 4)])


def config(path, prefix, journal, keys):
    text = open(os.path.join(ROOT, "host", "config", "deepsea_arm.yaml")).read()
    text = text.replace('  keys_file: ""', f"  keys_file: {keys}")
    text = text.replace("  legacy_ack: false", f"  arm_id: {ARM}\n  legacy_ack: false", 1)
    text = text.replace("urdf: deepsea_arm.urdf", "urdf: " + os.path.join(ROOT, "host", "config", "deepsea_arm.urdf"))
    text = text.replace("channel_prefix: DEXMON_", f"channel_prefix: {prefix}")
    text = text.replace("dexterity_decimation: 1 ", "dexterity_decimation: 50 ")
    text = text.replace('  path: ""', f"  path: {journal}")
    # DEPTH_RATING follows each pressure step
    head, _, tail = text.partition("  DEPTH_RATING:")
    tail = tail.replace("on_delay_s: 0.5", "on_delay_s: 0.1", 1).replace("off_delay_s: 2.0", "off_delay_s: 0.2", 1)
    with open(path, "w") as f:
        f.write(head + "  DEPTH_RATING:" + tail)


def journal_state(path):
    """(integrity_check, {(code, instance): (seq, state)}); a kill before dexmond made the file
    or wrote its schema leaves no state (read-only: the test creates nothing)."""
    if not os.path.exists(path):
        return "ok", {}
    con = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    try:
        ok = con.execute("PRAGMA integrity_check").fetchone()[0]
        if not con.execute("SELECT 1 FROM sqlite_master WHERE name = 'alarm_state'").fetchone():
            return ok, {}
        st = {(c, i): (seq, s) for c, i, seq, s in con.execute("SELECT code, instance, seq, state FROM alarm_state")}
        return ok, st
    finally:
        con.close()


def journal_rows(path):
    """(transitions as (seq, code, instance, state, utime_us), applied commands as (operator, seq,
    recv_us)) of one journal file; a file SQLite cannot read holds none."""
    try:
        con = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
        try:
            tr = set(con.execute("SELECT seq, code, instance, state, utime_us FROM transitions"))
            cmds = set(con.execute("SELECT operator_id, seq, recv_us FROM commands WHERE verdict = 'applied'"))
            return tr, cmds
        finally:
            con.close()
    except sqlite3.DatabaseError:
        return set(), set()


def start_state(path):
    """What a start restores from the journal at path: its states when SQLite reads it whole,
    none when it cannot (dexmond then keeps it aside and starts a fresh one)."""
    try:
        ok, st = journal_state(path)
    except sqlite3.DatabaseError:
        return {}
    return st if ok == "ok" else {}


def signed_ack_all(secret, channel, utime_us, seq):
    """alarm_command_t `ack all` with its MAC (mac_of: Python's hmac over the channel, NUL,
    the encoding with the mac zero)."""
    m = alarm_command_t()
    m.utime, m.seq, m.operator_id, m.arm_id = utime_us, seq, OPERATOR, ARM
    m.action, m.code, m.instance, m.duration_us, m.comment = alarm_command_t.ACTION_ACK, -1, -1, 0, "crash test"
    m.mac = [0] * 32
    data = m.encode()
    return data[:-32] + mac_of(secret, channel, data)


def lcm_datagram(channel, data, n):
    """LCM's short message: magic LC02, sequence number, channel, NUL, payload."""
    return b"LC02" + struct.pack(">I", n) + channel.encode() + b"\0" + data


class Recorder(threading.Thread):
    """What dexmond publishes on the udpm group, without loss: a UDP socket of its own on the
    group's port (8 MiB buffer; lcm-logger's user-space ring drops messages at dexmond's rate),
    LCM's short-message format (magic LC02, sequence number, channel, NUL, payload; ALARM and
    STATUS are short), SO_RXQ_OVFL counting what the kernel dropped (must stay 0)."""
    SO_RXQ_OVFL = 40

    def __init__(self, port):
        super().__init__(daemon=True)
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 8 << 20)
        self.sock.setsockopt(socket.SOL_SOCKET, self.SO_RXQ_OVFL, 1)
        self.sock.bind(("", port))
        mreq = socket.inet_aton("239.255.76.67") + socket.inet_aton("0.0.0.0")
        self.sock.setsockopt(socket.IPPROTO_IP, socket.IP_ADD_MEMBERSHIP, mreq)
        self.sock.settimeout(0.2)
        self.alarms, self.others, self.results, self.dropped, self.stop = {}, {}, {}, 0, False

    def run(self):
        while not self.stop:
            try:
                data, anc, _, _ = self.sock.recvmsg(65536, socket.CMSG_SPACE(4))
            except socket.timeout:
                continue
            for level, kind, value in anc:
                if level == socket.SOL_SOCKET and kind == self.SO_RXQ_OVFL:
                    self.dropped = struct.unpack("I", value[:4])[0]
            if data[:4] != b"LC02" or not data[8:9] == b"K":
                continue
            end = data.index(b"\0", 8)
            channel = data[8:end].decode()
            run = int(channel[1:channel.index("_")])
            if channel.endswith("_ALARM"):
                self.alarms.setdefault(run, []).append(alarm_t.decode(data[end + 1:]))
            elif channel.endswith("_ALARM_COMMAND"):
                continue  # the test's own
            elif channel.endswith("_ALARM_RESULT"):
                self.results.setdefault(run, []).append((channel, data[end + 1:]))
            else:
                self.others[run] = self.others.get(run, 0) + 1


def move_journal(journal, to):
    """The journal and its -wal and -shm renamed, as a whole database is moved."""
    for ext in ("", "-wal", "-shm"):
        if os.path.exists(journal + ext):
            os.rename(journal + ext, to + ext)


def recovered(journal, damaged_ino):
    """dexmond has kept the damaged journal aside and writes a fresh one: the file at the path is
    another than the one the test damaged, and its event says what was kept where (written
    once the copy aside is complete)."""
    try:
        if os.stat(journal).st_ino == damaged_ino:
            return False
        con = sqlite3.connect(f"file:{journal}?mode=ro", uri=True)
        try:
            return con.execute("SELECT COUNT(*) FROM events WHERE kind = 'journal' AND text LIKE '%kept as%'") \
                .fetchone()[0] > 0
        finally:
            con.close()
    except (OSError, sqlite3.DatabaseError):
        return False


class Faults:
    """The journal damage of the faulted rounds, and what a truncation destroyed (read just
    before it)."""

    def __init__(self, journal):
        self.journal, self.copy, self.destroyed, self.detected = journal, None, (set(), set()), 0

    def keep_copy(self, i):
        if os.path.exists(self.journal):
            self.copy = f"{self.journal}.copy-{i}"
            src, dst = sqlite3.connect(f"file:{self.journal}?mode=ro", uri=True), sqlite3.connect(self.copy)
            src.backup(dst)
            src.close()
            dst.close()

    def truncate(self):
        if os.path.exists(self.journal):
            tr, cmds = journal_rows(self.journal)
            self.destroyed[0].update(tr)
            self.destroyed[1].update(cmds)
            os.truncate(self.journal, os.path.getsize(self.journal) // 2)

    def between(self, kind, i):
        if kind == "empty file":
            move_journal(self.journal, f"{self.journal}.moved-{i}")
            open(self.journal, "w").close()
        elif kind == "older copy" and self.copy:
            move_journal(self.journal, f"{self.journal}.moved-{i}")
            os.rename(self.copy, self.journal)
            self.copy = None
        elif kind == "truncated":
            self.truncate()

    def live(self, kind, p, i):
        """While dexmond runs; then until it has kept the damaged journal aside (or exited)."""
        if kind == "replaced live":
            open(f"{self.journal}.new-{i}", "w").close()
            os.rename(f"{self.journal}.new-{i}", self.journal)
        else:
            self.truncate()
        ino = os.stat(self.journal).st_ino
        end = time.monotonic() + 60
        while not recovered(self.journal, ino) and p.poll() is None and time.monotonic() < end:
            time.sleep(0.002)
        self.detected += recovered(self.journal, ino)


def send_commands(i, secret, prev, sock, addr):
    """This run's `ack all` and the previous run's command again (its operator, seq and utime,
    signed for this run's channel), once the run has published (so it started before both)."""
    ch = f"K{i}_ALARM_COMMAND"
    now = int(time.time() * 1e6)
    fresh = (now, max(now, prev[1] + 1 if prev else 0))
    for n, (utime, seq) in enumerate(([prev] if prev else []) + [fresh]):
        sock.sendto(lcm_datagram(ch, signed_ack_all(secret, ch, utime, seq), n), addr)
    return fresh


def run_loop(tmp, url, log, journal, rec, keys, secret):
    """Each run killed at a random point of its progress, not of the wall clock: one in eight at
    once (before it may have written anything), the others once the recorder has seen a random
    number of its messages (1 .. the replay's ~6100), or at its end; so what a run got done
    before its kill does not depend on the machine's load. Rounds 5, 15, 25 ... (20 of 200)
    damage the journal, by FAULTS in turn; a live fault comes at half the run's target."""
    rng = random.Random(16)
    after_kill, at_start, faults, prev = [], [], Faults(journal), None
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL, 0)
    addr = ("239.255.76.67", int(url.split(":")[2].split("?")[0]))
    for i in range(KILLS):
        cfg = os.path.join(tmp, "run.yaml")
        config(cfg, f"K{i}_", journal, keys)
        target = 0 if rng.random() < 0.125 else rng.randint(1, 6000)
        kind = FAULTS[(i // 10) % len(FAULTS)] if i % 10 == 5 else None
        if i % 10 == 0:
            faults.keep_copy(i)
        live = kind if kind and kind.endswith("live") else None
        if kind and not live:
            faults.between(kind, i)
        if kind:
            target = max(target, 2)  # dexmond opens the journal
        at_start.append(start_state(journal))
        with open(os.path.join(tmp, "dexmond.err"), "w") as err:
            p = subprocess.Popen([DEXMOND, "--replay", log, "--speed", str(SPEED), "--exit-at-end", "--config", cfg,
                                  "--lcm-url", url], stderr=err, cwd=ROOT)
            end, sent, hit = time.monotonic() + 120, not target, False
            while (target and rec.others.get(i, 0) < target or live and not hit) and p.poll() is None \
                    and time.monotonic() < end:
                if not sent and rec.others.get(i, 0) > 0:
                    prev, sent = send_commands(i, secret, prev, sock, addr), True
                if live and not hit and rec.others.get(i, 0) >= target // 2:
                    faults.live(live, p, i)
                    hit = True
                time.sleep(0.002)
            os.kill(p.pid, signal.SIGKILL)
            p.wait()
        try:
            after_kill.append(journal_state(journal))
        except sqlite3.DatabaseError as e:
            after_kill.append((f"{e} ({kind} at round {i}, {os.path.exists(journal)})", {}))
    sock.close()
    return after_kill, at_start, faults


# Under SAN=1 it would repeat 200 starts of the same replay and journal code that test_alarm_cli,
# test_dexmond_replay and the journal's unit tests run there; what it checks is what survives a
# SIGKILL, which no sanitizer sees.
@pytest.mark.no_san
def test_journal_crash_kill9_loop(tmp_path):
    scen, log, journal = tmp_path / "crash.scenario", str(tmp_path / "crash.log"), str(tmp_path / "journal.sqlite")
    scen.write_text(SCENARIO)
    subprocess.run([SIM, str(scen), "--log", log, "--quiet"], check=True, timeout=60)
    keys = tmp_path / "operators.keys"
    r = subprocess.run([os.path.join(OUT, "bin", "dexmon"), "keygen", OPERATOR, "--out", str(tmp_path / "alice.key"),
                        "--keys-file", str(keys)], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    secret = bytes.fromhex((tmp_path / "alice.key").read_text().split()[1])
    port = 7600 + os.getpid() % 100
    url = f"udpm://239.255.76.67:{port}?ttl=0"
    rec = Recorder(port)
    rec.start()
    try:
        after_kill, at_start, faults = run_loop(str(tmp_path), url, log, journal, rec, keys, secret)
        time.sleep(1.0)  # the last datagrams are read
    finally:
        rec.stop = True
        rec.join()
    assert rec.dropped == 0, f"the kernel dropped {rec.dropped} datagrams of the recorder's: the record is incomplete"
    assert all(ok == "ok" for ok, _ in after_kill), [(i, ok) for i, (ok, _) in enumerate(after_kill) if ok != "ok"]
    faulted = {i for i in range(KILLS) if i % 10 == 5}
    live = sum(1 for i in faulted if FAULTS[(i // 10) % len(FAULTS)].endswith("live"))
    assert faults.detected == live, f"dexmond kept {faults.detected} of {live} journals damaged while it ran aside"
    # every journal: the live one, those dexmond kept aside, those the test moved or copied
    files = [f for f in glob.glob(journal + "*") if not f.endswith(("-wal", "-shm"))]
    journaled, applied_rows = set(faults.destroyed[0]), set(faults.destroyed[1])
    for f in files:
        tr, cmds = journal_rows(f)
        journaled |= tr
        applied_rows |= cmds
    alarms, others = rec.alarms, rec.others
    # every change published before a kill is in a journal, as published
    missing, seen = [], set()
    for run, msgs in alarms.items():
        for m in msgs:
            if (m.seq, m.code, m.instance, m.state) in seen:
                continue  # a repeat (after STATUS, or republished at a restart)
            seen.add((m.seq, m.code, m.instance, m.state))
            if (m.seq, m.code, m.instance, m.state, m.utime) not in journaled:
                missing.append((run, m.seq, m.name, m.instance, m.state))
    assert not missing, missing[:10]
    n_pub = len(seen)
    n_applied, n_rejected = check_commands(rec, secret, applied_rows)
    # restore: run i+1 republishes the journal's non-NORMAL states it found at its start (at
    # kill i, or after the damage of round i+1) when it lived long enough to publish anything
    # else after them; they are the last published, but in flight. A damaged journal starts the
    # alarms' seqs afresh: at a faulted round and the next, the last published are what the run
    # restored.
    last_pub, restored_runs, in_flight, mismatched = {}, 0, 0, []
    for i in range(KILLS):
        _, st = after_kill[i]
        if i in faulted or i - 1 in faulted:
            last_pub = dict(at_start[i])  # what this run restored
        for m in alarms.get(i, []):
            if m.seq > last_pub.get((m.code, m.instance), (0, 0))[0]:
                last_pub[(m.code, m.instance)] = (m.seq, m.state)
        for k, (seq, state) in st.items():
            pub = last_pub.get(k, (0, alarm_t.STATE_NORMAL))
            if seq > pub[0]:
                in_flight += 1  # journaled, the kill came before it was published
                if os.environ.get("DEXMON_CRASH_DEBUG"):
                    print("in flight", i, k, seq, state, pub, [(m.seq, m.state) for m in alarms.get(i, [])][-5:])
            elif (seq, state) != pub:
                mismatched.append((i, k, (seq, state), pub))
        if i + 1 < KILLS and others.get(i + 1, 0) > 0:
            restored_runs += 1
            st = at_start[i + 1]
            top = max((s for s, _ in st.values()), default=0)
            got = {}
            for m in alarms.get(i + 1, []):
                if m.seq <= top:
                    got.setdefault((m.code, m.instance), (m.seq, m.state))
            want = {k: v for k, v in st.items() if v[1] != alarm_t.STATE_NORMAL}
            assert got == want, (i, sorted(set(got.items()) ^ set(want.items()))[:6])
    assert not mismatched, mismatched[:10]
    print(f"\n{KILLS} kills, {len(faulted)} with the journal damaged ({live} while dexmond ran, each kept aside): "
          f"journal intact after each; {n_pub} published changes, all journaled; {restored_runs} restarts "
          f"republished the journal's states; {in_flight} alarm states journaled but not yet published at a kill; "
          f"{n_applied} commands applied once each, {n_rejected} rejected")
    assert restored_runs > KILLS // 2 and n_pub > KILLS
    assert n_applied > KILLS // 4 and n_rejected > KILLS // 4


def check_commands(rec, secret, applied_rows):
    """The verdicts on the bus: each signed with alice's key; no (operator, seq) applied twice,
    on the bus or in the journals (one recv_us each); each applied one journaled."""
    applied, rejected = [], 0
    for run, results in rec.results.items():
        for channel, raw in results:
            assert raw[-32:] == mac_of(secret, channel, raw), (run, channel)
            m = alarm_result_t.decode(raw)
            if m.outcome == alarm_result_t.OUTCOME_APPLIED:
                applied.append((m.operator_id, m.seq))
            rejected += m.outcome == alarm_result_t.OUTCOME_REJECTED
    twice = [k for k in set(applied) if applied.count(k) > 1]
    assert not twice, f"applied twice on the bus: {twice[:5]}"
    by_seq = {}
    for op, seq, recv_us in applied_rows:
        by_seq.setdefault((op, seq), set()).add(recv_us)
    twice = [k for k, v in by_seq.items() if len(v) > 1]
    assert not twice, f"applied twice in the journals: {twice[:5]}"
    unjournaled = [k for k in applied if k not in by_seq]
    assert not unjournaled, f"applied on the bus, in no journal: {unjournaled[:5]}"
    return len(applied), rejected
