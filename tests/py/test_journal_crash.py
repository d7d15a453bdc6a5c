"""Crash safety of dexmond's alarm journal: a loop of kill -9 at random points of its progress
while dexmond replays a recording whose alarms change every second (made here by dexmon-sim: pressure stepping
across DEPTH_RATING's threshold, nodes falling silent), each restart on the same journal.

After every kill the journal passes PRAGMA integrity_check; at the end, every ALARM change dexmond
published (on loopback udpm) is in the journal; each restart republishes
exactly the journal's non-NORMAL alarm states, and those equal the last published ones, but for
changes journaled and not yet published when the kill came (journal first, by construction;
counted). What was published is read off the udpm group by the test's own socket (no loss).
DEXMON_CRASH_KILLS sets the number of kills (default 200)."""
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
from dexmon import alarm_t  # noqa: E402

KILLS = int(os.environ.get("DEXMON_CRASH_KILLS", "200"))
SPEED = 20  # the 12-s recording in 0.6 s

SCENARIO = """duration_s 12
seed 5
oil hydraulic_22
posture_deg 0 30 -30 0 45 0
encoder_noise_counts 0.3
temperature 0 2.0
""" + "".join(f"pressure {t} {p}\npressure {t + 0.2} {q}\n" for t, p, q in
              [(k + 0.0, 100 if k % 2 == 0 else 115, 115 if k % 2 == 0 else 100) for k in range(1, 11)]) + \
    "".join(f"at {t} silent {n} 0.6\n" for t, n in [(0.5, 3), (2.5, 5), (4.5, 16), (6.5, 1), (8.5, 2), (10.5, 4)])


def config(path, prefix, journal):
    text = open(os.path.join(ROOT, "host", "config", "deepsea_arm.yaml")).read()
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
        self.alarms, self.others, self.dropped, self.stop = {}, {}, 0, False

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
            else:
                self.others[run] = self.others.get(run, 0) + 1


def run_loop(tmp, url, log, journal, rec):
    """Each run killed at a random point of its progress, not of the wall clock: one in eight at
    once (before it may have written anything), the others once the recorder has seen a random
    number of its messages (1 .. the replay's ~6100), or at its end; so what a run got done
    before its kill does not depend on the machine's load."""
    rng = random.Random(16)
    after_kill = []
    for i in range(KILLS):
        cfg = os.path.join(tmp, "run.yaml")
        config(cfg, f"K{i}_", journal)
        target = 0 if rng.random() < 0.125 else rng.randint(1, 6000)
        with open(os.path.join(tmp, "dexmond.err"), "w") as err:
            p = subprocess.Popen([DEXMOND, "--replay", log, "--speed", str(SPEED), "--exit-at-end", "--config", cfg,
                                  "--lcm-url", url], stderr=err, cwd=ROOT)
            end = time.monotonic() + 120
            while target and rec.others.get(i, 0) < target and p.poll() is None and time.monotonic() < end:
                time.sleep(0.002)
            os.kill(p.pid, signal.SIGKILL)
            p.wait()
        after_kill.append(journal_state(journal))
    return after_kill


# Under SAN=1 it would repeat 200 starts of the same replay and journal code that test_alarm_cli,
# test_dexmond_replay and the journal's unit tests run there; what it checks is what survives a
# SIGKILL, which no sanitizer sees.
@pytest.mark.no_san
def test_journal_crash_kill9_loop(tmp_path):
    scen, log, journal = tmp_path / "crash.scenario", str(tmp_path / "crash.log"), str(tmp_path / "journal.sqlite")
    scen.write_text(SCENARIO)
    subprocess.run([SIM, str(scen), "--log", log, "--quiet"], check=True, timeout=60)
    port = 7600 + os.getpid() % 100
    url = f"udpm://239.255.76.67:{port}?ttl=0"
    rec = Recorder(port)
    rec.start()
    try:
        after_kill = run_loop(str(tmp_path), url, log, journal, rec)
        time.sleep(1.0)  # the last datagrams are read
    finally:
        rec.stop = True
        rec.join()
    assert rec.dropped == 0, f"the kernel dropped {rec.dropped} datagrams of the recorder's: the record is incomplete"
    assert all(ok == "ok" for ok, _ in after_kill), [i for i, (ok, _) in enumerate(after_kill) if ok != "ok"]
    alarms, others = rec.alarms, rec.others
    con = sqlite3.connect(journal)
    journaled = {seq: (c, i, s, t) for seq, c, i, s, t in
                 con.execute("SELECT seq, code, instance, state, utime_us FROM transitions")}
    con.close()
    # every change published before a kill is in the journal, as published
    missing, seen = [], set()
    for run, msgs in alarms.items():
        for m in msgs:
            if m.seq in seen:
                continue  # a repeat (after STATUS, or republished at a restart)
            seen.add(m.seq)
            if journaled.get(m.seq) != (m.code, m.instance, m.state, m.utime):
                missing.append((run, m.seq, m.name, m.instance, m.state))
    assert not missing, missing[:10]
    n_pub = len(seen)
    # restore: run i+1 republishes the journal's non-NORMAL states at kill i (when it lived long
    # enough to publish anything else after them); they are the last published, but in flight
    last_pub, restored_runs, in_flight, mismatched = {}, 0, 0, []
    for i in range(KILLS):
        _, st = after_kill[i]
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
            top = max((s for s, _ in st.values()), default=0)
            got = {}
            for m in alarms.get(i + 1, []):
                if m.seq <= top:
                    got.setdefault((m.code, m.instance), (m.seq, m.state))
            want = {k: v for k, v in st.items() if v[1] != alarm_t.STATE_NORMAL}
            assert got == want, (i, sorted(set(got.items()) ^ set(want.items()))[:6])
    assert not mismatched, mismatched[:10]
    print(f"\n{KILLS} kills: journal intact after each; {n_pub} published changes, all journaled; "
          f"{restored_runs} restarts republished the journal's states; {in_flight} alarm states journaled "
          f"but not yet published at a kill")
    assert restored_runs > KILLS // 2 and n_pub > KILLS
