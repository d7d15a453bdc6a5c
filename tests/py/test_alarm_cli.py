"""dexmon keygen / alarm / alarms and dexmond's command path, from outside: the key files' modes,
the command's MAC against Python's hmac (an independent HMAC-SHA256), the CLI's seqs, bad
arguments, and a replay over loopback udpm that an operator shelves and acknowledges with the
CLI while an unauthenticated ALARM_ACK is ignored, all of it in the journal (read with Python's
sqlite3) and in `dexmon alarms list|history|report`."""
import hashlib
import hmac
import os
import sqlite3
import stat
import subprocess
import sys
import time

import lcm
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OUT = os.path.join(ROOT, os.environ.get("OUT", "build/default"))
DEXMON = os.path.join(OUT, "bin", "dexmon")
DEXMOND = os.path.join(OUT, "bin", "dexmond")
DATA = os.path.join(ROOT, "tests", "data")
sys.path.insert(0, os.path.join(ROOT, "build", "lcm", "python"))
from dexmon import alarm_ack_t, alarm_command_t, alarm_t  # noqa: E402


def run(*args, **kw):
    return subprocess.run(list(args), capture_output=True, text=True, timeout=60, cwd=ROOT, **kw)


def config(tmp_path, **sections):
    """The shipped YAML with an absolute urdf and journal/commands fields replaced."""
    text = open(os.path.join(ROOT, "host", "config", "deepsea_arm.yaml")).read()
    text = text.replace("urdf: deepsea_arm.urdf", "urdf: " + os.path.join(ROOT, "host", "config", "deepsea_arm.urdf"))
    for key, value in sections.items():
        old = {"journal": '  path: ""', "keys": '  keys_file: ""', "prefix": "  channel_prefix: DEXMON_"}[key]
        new = {"journal": f"  path: {value}", "keys": f"  keys_file: {value}", "prefix": f"  channel_prefix: {value}"}
        text = text.replace(old, new[key])
    p = tmp_path / "cfg.yaml"
    p.write_text(text)
    return str(p)


def test_alarm_cli_keygen(tmp_path):
    mine, daemon = tmp_path / "alice.key", tmp_path / "operators.keys"
    r = run(DEXMON, "keygen", "alice", "--out", str(mine), "--keys-file", str(daemon))
    assert r.returncode == 0, r.stderr
    for p in (mine, daemon):
        assert stat.S_IMODE(os.stat(p).st_mode) == 0o600
    line = mine.read_text()
    op, key = line.split()
    assert op == "alice" and len(bytes.fromhex(key)) == 32 and daemon.read_text() == line
    r = run(DEXMON, "keygen", "bob", "--out", str(tmp_path / "bob.key"), "--keys-file", str(daemon))
    assert r.returncode == 0 and daemon.read_text().count("\n") == 2
    # never overwritten, never twice in the daemon's file, a bad name
    assert run(DEXMON, "keygen", "carol", "--out", str(mine)).returncode == 2
    r = run(DEXMON, "keygen", "alice", "--out", str(tmp_path / "a2.key"), "--keys-file", str(daemon))
    assert r.returncode == 2 and "already has a key for 'alice'" in r.stderr
    r = run(DEXMON, "keygen", "al ice", "--out", str(tmp_path / "x.key"))
    assert r.returncode == 2 and "not an operator name" in r.stderr


def read_commands(log):
    out = []
    for ev in lcm.EventLog(str(log), "r"):
        out.append((ev.channel, ev.data, alarm_command_t.decode(ev.data)))
    return out


def test_alarm_cli_command_mac_is_hmac_sha256(tmp_path):
    key = tmp_path / "alice.key"
    assert run(DEXMON, "keygen", "alice", "--out", str(key)).returncode == 0
    secret = bytes.fromhex(key.read_text().split()[1])
    log = tmp_path / "cmd.lcmlog"
    t0 = time.time()
    r = run(DEXMON, "alarm", "shelve", "DEXTERITY_LOW", "1", "--for", "2h", "--comment", "tank test",
            "--key", str(key), "--prefix", "ARM7_", "--lcm-url", f"file://{log}?mode=w")
    assert r.returncode == 0, r.stderr
    assert "sent shelve DEXTERITY_LOW #1 as alice" in r.stdout and "on ARM7_ALARM_COMMAND" in r.stdout
    (ch, data, m), = read_commands(log)
    assert ch == "ARM7_ALARM_COMMAND"
    assert (m.operator_id, m.action, m.code, m.instance, m.duration_us, m.comment) == \
        ("alice", alarm_command_t.ACTION_SHELVE, 1, 1, 7200 * 10**6, "tank test")
    assert abs(m.utime / 1e6 - t0) < 10
    mac = bytes(b & 0xFF for b in m.mac)
    want = hmac.new(secret, ch.encode() + b"\0" + data[:-32] + bytes(32), hashlib.sha256).digest()
    assert mac == want and data[-32:] == want
    # the next command has a higher seq (KEY.seq), ack all is code -1
    log2 = tmp_path / "cmd2.lcmlog"
    assert run(DEXMON, "alarm", "ack", "all", "--key", str(key), "--prefix", "ARM7_",
               "--lcm-url", f"file://{log2}?mode=w").returncode == 0
    (_, _, m2), = read_commands(log2)
    assert m2.seq > m.seq and m2.code == -1 and m2.instance == -1 and m2.action == alarm_command_t.ACTION_ACK
    assert int((tmp_path / "alice.key.seq").read_text()) == m2.seq


@pytest.mark.parametrize("args, msg", [
    (["alarm", "shelve", "DEXTERITY_LOW", "1"], "shelve needs --for DURATION"),
    (["alarm", "oos", "all"], "only ack takes every alarm"),
    (["alarm", "ack", "NO_SUCH", "1"], "'NO_SUCH' is not an alarm (DEXTERITY_LOW,"),
    (["alarm", "mute", "DEXTERITY_LOW"], "'mute' is not ack, shelve, unshelve, oos or rts"),
    (["alarm", "shelve", "DEXTERITY_LOW", "--for", "-5m"], "is not a positive duration"),
    (["alarm", "ack", "DEXTERITY_LOW", "x"], "'x' is not an instance"),
    (["alarm", "ack", "DEXTERITY_LOW", "--bogus"], "unknown option '--bogus'"),
    (["alarms", "tally"], "'tally' is not list, history or report"),
    (["alarms", "list"], "journal.path is \"\": give --journal FILE"),
    (["alarms", "history", "--journal", "/nonexistent/j.sqlite"], "/nonexistent/j.sqlite: cannot open"),
])
def test_alarm_cli_bad_arguments(tmp_path, args, msg):
    key = tmp_path / "k.key"
    run(DEXMON, "keygen", "op", "--out", str(key))
    r = run(DEXMON, *args, *(["--key", str(key)] if args[0] == "alarm" else []),
            env=dict(os.environ, DEXMON_CONFIG=os.path.join(ROOT, "host", "config", "deepsea_arm.yaml")))
    assert r.returncode in (1, 2) and msg in r.stderr, (r.returncode, r.stderr)


def test_alarm_cli_key_files_must_be_private(tmp_path):
    key = tmp_path / "k.key"
    run(DEXMON, "keygen", "op", "--out", str(key))
    os.chmod(key, 0o640)
    r = run(DEXMON, "alarm", "ack", "all", "--key", str(key), "--prefix", "X_", "--lcm-url", "memq://")
    assert r.returncode == 2 and f"{key}: readable or writable by group or others (mode 0640)" in r.stderr
    cfg = config(tmp_path, keys=str(key))
    r = run(DEXMOND, "--replay", os.path.join(DATA, "faults.log.gz"), "--fast", "--exit-at-end", "--config", cfg,
            "--lcm-url", f"file://{tmp_path}/x.lcmlog?mode=w")
    assert r.returncode == 2 and "(mode 0640): chmod 600" in r.stderr


class Alarms:
    """The ALARM messages of a channel: each alarm instance's latest state."""

    def __init__(self, url, channel):
        self.lc, self.states = lcm.LCM(url), {}
        self.lc.subscribe(channel, self.on_alarm)

    def on_alarm(self, channel, data):
        m = alarm_t.decode(data)
        self.states[(m.name, m.instance)] = m.state

    def wait(self, name, instance, state, timeout_s=120):
        deadline = time.monotonic() + timeout_s
        while self.states.get((name, instance)) != state and time.monotonic() < deadline:
            self.lc.handle_timeout(100)
        assert self.states.get((name, instance)) == state, (name, instance, self.states)


def test_alarm_cli_shelve_and_ack_a_live_replay(tmp_path):
    """dexmond replays the fault recording at 2x on loopback udpm. Once DEXTERITY_LOW #1 is UNACKED
    (5.7 s of the recording; it returns at 41.5 s) alice shelves it with --wait; bob (not in the
    keys) and an unauthenticated ALARM_ACK try to acknowledge everything; once SENSOR_STALE #1
    has returned (UNACKED 36.3 s, RTN_UNACKED 38.5 s, to the end at 58 s) alice acknowledges it,
    which clears it. Each step waits for the state it needs; each command then has 9 s or more
    of the replay's wall time to land."""
    alice, bob = tmp_path / "alice.key", tmp_path / "bob.key"
    keys = tmp_path / "operators.keys"
    run(DEXMON, "keygen", "alice", "--out", str(alice), "--keys-file", str(keys))
    run(DEXMON, "keygen", "bob", "--out", str(bob))  # not in dexmond's keys
    journal = tmp_path / "journal.sqlite"
    cfg = config(tmp_path, journal=str(journal), keys=str(keys), prefix="CLI_")
    url = f"udpm://239.255.76.67:{7700 + os.getpid() % 90}?ttl=0"
    alarms = Alarms(url, "CLI_ALARM")
    d = subprocess.Popen([DEXMOND, "--replay", os.path.join(DATA, "faults.log.gz"), "--speed", "2", "--exit-at-end",
                          "--config", cfg, "--lcm-url", url], stderr=open(tmp_path / "dexmond.err", "w"), cwd=ROOT)
    try:
        alarms.wait("DEXTERITY_LOW", 1, alarm_t.STATE_UNACKED)
        r = run(DEXMON, "alarm", "shelve", "DEXTERITY_LOW", "1", "--for", "30m", "--comment", "seen, tank test",
                "--key", str(alice), "--config", cfg, "--lcm-url", url, "--wait", "15")
        assert r.returncode == 0 and "dexmond: applied\n  DEXTERITY_LOW #1 now SHELVED\n" in r.stdout, r.stdout
        r = run(DEXMON, "alarm", "ack", "all", "--key", str(bob), "--operator", "bob", "--config", cfg,
                "--lcm-url", url)
        assert r.returncode == 0  # sent; dexmond rejects it
        ack = alarm_ack_t()
        ack.utime, ack.code, ack.instance, ack.operator_name, ack.comment = int(time.time() * 1e6), -1, -1, "lan", ""
        alarms.lc.publish("CLI_ALARM_ACK", ack.encode())
        alarms.wait("SENSOR_STALE", 1, alarm_t.STATE_RTN_UNACKED)
        r = run(DEXMON, "alarm", "ack", "SENSOR_STALE", "1", "--key", str(alice), "--config", cfg,
                "--lcm-url", url, "--wait", "9")
        assert r.returncode == 0 and "dexmond: applied\n  SENSOR_STALE #1 now NORMAL\n" in r.stdout, r.stdout + r.stderr
        assert d.wait(timeout=120) == 0
    finally:
        if d.poll() is None:
            d.kill()
    con = sqlite3.connect(journal)
    assert con.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
    verdicts = [v for v, in con.execute("SELECT verdict FROM commands ORDER BY id")]
    # bob's command and the raw ALARM_ACK come from two senders on two channels, one right after
    # the other: dexmond may receive them in either order.
    assert verdicts[0] == verdicts[3] == "applied" and len(verdicts) == 4, verdicts
    assert sorted(verdicts[1:3]) == ["ignored: unauthenticated ALARM_ACK (commands.legacy_ack is false)",
                                     "rejected: unknown operator"], verdicts
    shelved = con.execute("SELECT state, operator_id, shelved_until_us - utime_us FROM transitions "
                          "WHERE name = 'DEXTERITY_LOW' AND instance = 1 AND cause = 2").fetchall()
    assert shelved == [(alarm_t.STATE_SHELVED, "alice", 1800 * 10**6)]
    acked = con.execute("SELECT state, operator_id FROM transitions WHERE name = 'SENSOR_STALE' AND instance = 1 "
                        "AND cause = 1").fetchall()
    assert acked == [(alarm_t.STATE_NORMAL, "alice")]  # it had returned (RTN_UNACKED from 38.5 s)
    seq = con.execute("SELECT seq FROM operator_seq WHERE operator_id = 'alice'").fetchone()[0]
    assert seq == int(open(str(alice) + ".seq").read())
    con.close()
    lst = run(DEXMON, "alarms", "list", "--config", cfg)
    assert lst.returncode == 0 and "DEXTERITY_LOW #1" in lst.stdout and "SHELVED" in lst.stdout
    hist = run(DEXMON, "alarms", "history", "--config", cfg, "--operator", "alice")
    assert hist.returncode == 0 and "command shelve" in hist.stdout and "seen, tank test" in hist.stdout
    assert "SHELVED DEXTERITY_LOW #1" in hist.stdout and "4 record(s)" in hist.stdout, hist.stdout
    rep = run(DEXMON, "alarms", "report", "--config", cfg, "--out", str(tmp_path / "rep"))
    assert rep.returncode == 0, rep.stderr
    assert "annunciated before the first frame after a start: 0" in rep.stdout
    assert (tmp_path / "rep" / "alarm_rate.png").stat().st_size > 10000
