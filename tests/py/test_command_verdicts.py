"""Commands that tell the truth, from outside over loopback udpm (ttl=0) with a real SQLite
journal: `dexmon alarm --wait` trusts only a verdict on <prefix>ALARM_RESULT whose MAC is the
HMAC-SHA256 of the operator's key (checked here against Python's hmac, an independent
implementation), so a script answering on the bus cannot make it exit 0; dexmond's verdicts in
words with their exit codes (3 refused); and a command's bytes sent again after a restart of
dexmond (with the journal kept, replaced by a new one, or failing when it was applied) are
never applied twice."""
import hashlib
import hmac
import os
import signal
import sqlite3
import subprocess
import sys
import threading
import time

import lcm
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OUT = os.path.join(ROOT, os.environ.get("OUT", "build/default"))
DEXMON = os.path.join(OUT, "bin", "dexmon")
DEXMOND = os.path.join(OUT, "bin", "dexmond")
DATA = os.path.join(ROOT, "tests", "data")
sys.path.insert(0, os.path.join(ROOT, "build", "lcm", "python"))
from dexmon import alarm_ack_t, alarm_command_t, alarm_result_t, alarm_t, monitor_status_t  # noqa: E402

ARM = "test-arm-1"


def run(*args, **kw):
    return subprocess.run(list(args), capture_output=True, text=True, timeout=90, cwd=ROOT, **kw)


def url_for(offset):
    return f"udpm://239.255.76.67:{7800 + (os.getpid() * 3 + offset) % 150}?ttl=0"


def config(tmp_path, keys, journal='""', prefix="VRD_"):
    text = open(os.path.join(ROOT, "host", "config", "deepsea_arm.yaml")).read()
    text = text.replace("urdf: deepsea_arm.urdf", "urdf: " + os.path.join(ROOT, "host", "config", "deepsea_arm.urdf"))
    text = text.replace('  path: ""', f"  path: {journal}").replace('  keys_file: ""', f"  keys_file: {keys}")
    text = text.replace("  channel_prefix: DEXMON_", f"  channel_prefix: {prefix}")
    text = text.replace("  legacy_ack: false", f"  arm_id: {ARM}\n  legacy_ack: false", 1)
    p = tmp_path / "cfg.yaml"
    p.write_text(text)
    return str(p)


def keygen(tmp_path, op, keys=None, role="operator"):
    key = tmp_path / f"{op}.key"
    args = [DEXMON, "keygen", op, "--out", str(key), "--role", role] + (["--keys-file", str(keys)] if keys else [])
    r = run(*args)
    assert r.returncode == 0, r.stderr
    return key, bytes.fromhex(key.read_text().split()[1])


def mac_of(secret, channel, data):
    """HMAC-SHA256 of channel, NUL, the encoding with its last 32 bytes (the mac) zero."""
    return hmac.new(secret, channel.encode() + b"\0" + data[:-32] + bytes(32), hashlib.sha256).digest()


def result(cmd_data, outcome, text, secret, channel):
    cmd = alarm_command_t.decode(cmd_data)
    m = alarm_result_t()
    m.utime, m.arm_id, m.operator_id, m.seq = int(time.time() * 1e6), ARM, cmd.operator_id, cmd.seq
    m.command_sha256 = [b - 256 if b > 127 else b for b in hashlib.sha256(cmd_data).digest()]
    m.outcome, m.text, m.num_changed = outcome, text, 0
    m.changed_code, m.changed_instance, m.changed_state = [], [], []
    m.mac = [0] * 32
    data = m.encode()
    return data[:-32] + (mac_of(secret, channel, data) if secret else bytes(32))


class Answerer:
    """A script on the bus answering every command on PREFIX_ALARM_COMMAND with `answer(data)`."""

    def __init__(self, url, prefix, answer):
        self.lc, self.prefix, self.answer, self.answered, self.stop = lcm.LCM(url), prefix, answer, 0, False
        self.lc.subscribe(prefix + "ALARM_COMMAND", self.on_command)
        self.thread = threading.Thread(target=self.loop, daemon=True)
        self.thread.start()

    def on_command(self, channel, data):
        for reply in self.answer(data):
            self.lc.publish(self.prefix + "ALARM_RESULT", reply)
        self.answered += 1

    def loop(self):
        while not self.stop:
            self.lc.handle_timeout(50)

    def close(self):
        self.stop = True
        self.thread.join()


@pytest.mark.parametrize("case", ["zero mac", "another key", "true key, another command"])
def test_command_verdicts_forged_answer_exits_nonzero(tmp_path, case):
    """No dexmond runs: a script answers the shelve with an APPLIED verdict carrying its seq and
    digest. Unsigned, signed with another operator's key, or signed with alice's own key but for
    a different command: `--wait` prints no success, says it ignored the answer, exits 1."""
    _, secret = keygen(tmp_path, "alice")
    _, mallory = keygen(tmp_path, "mallory")
    url, prefix = url_for(0), "FRG_"
    ch = prefix + "ALARM_RESULT"

    def answer(data):
        if case == "zero mac":
            return [result(data, alarm_result_t.OUTCOME_APPLIED, "applied", None, ch)]
        if case == "another key":
            return [result(data, alarm_result_t.OUTCOME_APPLIED, "applied", mallory, ch)]
        return [result(data[:-1] + bytes([data[-1] ^ 1]), alarm_result_t.OUTCOME_APPLIED, "applied", secret, ch)]

    a = Answerer(url, prefix, answer)
    try:
        r = run(DEXMON, "alarm", "shelve", "DEXTERITY_LOW", "1", "--for", "30m", "--key", str(tmp_path / "alice.key"),
                "--prefix", prefix, "--arm", ARM, "--lcm-url", url, "--wait", "4")
    finally:
        a.close()
    assert a.answered == 1
    assert r.returncode == 1, (r.returncode, r.stdout, r.stderr)
    assert "applied" not in r.stdout and "no verdict from dexmond within 4 s" in r.stderr
    if case != "true key, another command":
        assert f"ignored 1 answer(s) on {ch} not signed with this key" in r.stderr, r.stderr


@pytest.mark.parametrize("outcome, text, rc", [
    (alarm_result_t.OUTCOME_APPLIED, "applied", 0),
    (alarm_result_t.OUTCOME_REFUSED, "refused: the reason", 3),
    (alarm_result_t.OUTCOME_REJECTED, "rejected: replayed", 4),
])
def test_command_verdicts_signed_answer_trusted(tmp_path, outcome, text, rc):
    """The answer signed by Python's hmac with alice's key (what dexmond does, computed
    independently) after a forged one: the forged one is ignored, the true one printed in words
    with its exit code."""
    _, secret = keygen(tmp_path, "alice")
    url, prefix = url_for(1), "TRU_"
    ch = prefix + "ALARM_RESULT"
    a = Answerer(url, prefix, lambda d: [result(d, alarm_result_t.OUTCOME_APPLIED, "applied", None, ch),
                                         result(d, outcome, text, secret, ch)])
    try:
        r = run(DEXMON, "alarm", "ack", "DEXTERITY_LOW", "1", "--key", str(tmp_path / "alice.key"), "--prefix", prefix,
                "--arm", ARM, "--lcm-url", url, "--wait", "30")
    finally:
        a.close()
    assert r.returncode == rc, (r.returncode, r.stdout, r.stderr)
    assert f"dexmond: {text}\n" in r.stdout
    assert "ignored 1 answer(s)" in r.stderr


class Bus:
    """dexmond's STATUS and ALARM_RESULT on one URL; publishes raw commands."""

    def __init__(self, url, prefix):
        self.lc, self.prefix, self.status, self.results, self.alarms = lcm.LCM(url), prefix, None, [], {}
        self.lc.subscribe(prefix + "STATUS", lambda c, d: setattr(self, "status", monitor_status_t.decode(d)))
        self.lc.subscribe(prefix + "ALARM", self.on_alarm)
        self.lc.subscribe(prefix + "ALARM_RESULT", lambda c, d: self.results.append(d))

    def on_alarm(self, channel, data):
        m = alarm_t.decode(data)
        self.alarms[(m.name, m.instance)] = m.state

    def wait(self, cond, timeout_s=60):
        deadline = time.monotonic() + timeout_s
        while not cond() and time.monotonic() < deadline:
            self.lc.handle_timeout(100)
        assert cond()

    def send(self, data, secret):
        """Publishes a command; its verdict, checked to be signed with the operator's key."""
        n = len(self.results)
        self.lc.publish(self.prefix + "ALARM_COMMAND", data)
        self.wait(lambda: len(self.results) > n)
        raw = self.results[n]
        assert raw[-32:] == mac_of(secret, self.prefix + "ALARM_RESULT", raw)
        m = alarm_result_t.decode(raw)
        assert bytes(b & 0xFF for b in m.command_sha256) == hashlib.sha256(data).digest()
        return m


def start(cfg, url, tmp_path, name):
    d = subprocess.Popen([DEXMOND, "--replay", os.path.join(DATA, "faults.log.gz"), "--speed", "1", "--config", cfg,
                          "--lcm-url", url], stderr=open(tmp_path / f"{name}.err", "w"), cwd=ROOT)
    return d


def stop(d):
    d.send_signal(signal.SIGTERM)
    assert d.wait(timeout=60) == 0


def signed_command(tmp_path, key, *args):
    """The bytes `dexmon alarm` signs, written to an LCM log instead of the bus."""
    log = tmp_path / f"cmd{len(list(tmp_path.glob('cmd*.lcmlog')))}.lcmlog"
    r = run(DEXMON, "alarm", *args, "--key", str(key), "--prefix", "VRD_", "--arm", ARM,
            "--lcm-url", f"file://{log}?mode=w")
    assert r.returncode == 0, r.stderr
    (ev,) = list(lcm.EventLog(str(log), "r"))
    return ev.data


@pytest.mark.parametrize("journal_after", ["same", "new", "was failing"])
def test_command_verdicts_replay_after_restart_refused(tmp_path, journal_after):
    """A shelve is sent to dexmond; dexmond stops and starts again (journal kept; a new empty one;
    or the first run's journal could not be written: then the command is refused, not applied
    unrecorded); the same bytes sent again are rejected, and they are applied at most once."""
    keys = tmp_path / "operators.keys"
    key, secret = keygen(tmp_path, "alice", keys)
    journal = tmp_path / "journal.sqlite"
    if journal_after == "was failing":
        journal.write_text("not a journal: dexmond cannot write it\n" * 20)
    url = url_for(2)
    bus = Bus(url, "VRD_")
    d = start(config(tmp_path, keys, journal), url, tmp_path, "first")
    try:
        # DEXTERITY_LOW #1 is UNACKED from 5.7 s of the recording (returns at 41.5 s)
        bus.wait(lambda: bus.alarms.get(("DEXTERITY_LOW", 1)) == alarm_t.STATE_UNACKED)
        data = signed_command(tmp_path, key, "shelve", "DEXTERITY_LOW", "1", "--for", "30m")
        first = bus.send(data, secret)
        if journal_after == "was failing":
            assert first.outcome == alarm_result_t.OUTCOME_REFUSED, first.text
            assert first.text.startswith("refused: the journal cannot record it"), first.text
        else:
            assert (first.outcome, first.text) == (alarm_result_t.OUTCOME_APPLIED, "applied")
            assert [(c, s) for c, s in zip(first.changed_code, first.changed_state)] == [(1, 5)]  # SHELVED
        again = bus.send(data, secret)
        assert (again.outcome, again.text) == (alarm_result_t.OUTCOME_REJECTED, "rejected: replayed")
        stop(d)
        if journal_after != "same":
            os.rename(journal, tmp_path / "journal.first")
            for ext in ("-wal", "-shm"):
                if os.path.exists(f"{journal}{ext}"):
                    os.rename(f"{journal}{ext}", f"{tmp_path}/journal.first{ext}")
        bus.status = None
        d = start(config(tmp_path, keys, journal), url, tmp_path, "second")
        # the second dexmond's STATUS (the first one's last, still in the socket, counted its replay)
        bus.wait(lambda: bus.status is not None and bus.status.commands_rejected_replayed == 0)
        after = bus.send(data, secret)
        assert after.outcome == alarm_result_t.OUTCOME_REJECTED, after.text
        assert after.text in ("rejected: expired", "rejected: replayed"), after.text
        bus.wait(lambda: bus.status.commands_rejected_expired + bus.status.commands_rejected_replayed == 1)
        assert bus.status.commands_applied == 0
        stop(d)
    finally:
        if d.poll() is None:
            d.kill()
    applied = 0
    for j in [journal] + ([tmp_path / "journal.first"] if journal_after == "new" else []):
        con = sqlite3.connect(j)
        applied += con.execute("SELECT COUNT(*) FROM commands WHERE verdict = 'applied'").fetchone()[0]
        con.close()
    assert applied == (0 if journal_after == "was failing" else 1)


def test_command_verdicts_refused_shelve_says_why(tmp_path):
    """A shelve beyond commands.shelve_max_s (8 h) by a key of role operator: `--wait` prints
    dexmond's reason and exits 3; an engineer's out-of-service of JOURNAL_FAILED is refused too."""
    keys = tmp_path / "operators.keys"
    key, _ = keygen(tmp_path, "alice", keys)
    eng, _ = keygen(tmp_path, "erin", keys, role="engineer")
    url = url_for(3)
    bus = Bus(url, "VRD_")
    d = start(config(tmp_path, keys), url, tmp_path, "dexmond")
    try:
        bus.wait(lambda: bus.status is not None)
        r = run(DEXMON, "alarm", "shelve", "DEXTERITY_LOW", "1", "--for", "30h", "--key", str(key), "--prefix", "VRD_",
                "--arm", ARM, "--lcm-url", url, "--wait", "30")
        assert r.returncode == 3, (r.returncode, r.stdout, r.stderr)
        assert "dexmond: refused: role operator: shelves longer than commands.shelve_max_s need the engineer role" \
            in r.stdout
        r = run(DEXMON, "alarm", "oos", "JOURNAL_FAILED", "--key", str(eng), "--prefix", "VRD_", "--arm", ARM,
                "--lcm-url", url, "--wait", "30")
        assert r.returncode == 3 and "dexmond: refused: JOURNAL_FAILED stays in service" in r.stdout, r.stdout
        r = run(DEXMON, "alarm", "oos", "DEXTERITY_LOW", "1", "--key", str(key), "--prefix", "VRD_", "--arm", ARM,
                "--lcm-url", url, "--wait", "30")
        assert r.returncode == 3 and "dexmond: refused: role operator: out of service" in r.stdout, r.stdout
        bus.wait(lambda: bus.status.commands_refused == 3)
        stop(d)
    finally:
        if d.poll() is None:
            d.kill()



def test_command_verdicts_hostile_operator_id_escaped(tmp_path):
    """An operator name carrying a newline, a forged log line and ESC/OSC sequences, as anyone
    on the LAN can send it: in an ALARM_COMMAND the decoder rejects it as malformed (nothing of
    it logged); in an unauthenticated ALARM_ACK (ignored, commands.legacy_ack false) dexmond's
    log line and `dexmon alarms history` of the journal show it escaped (\\x0a, \\x1b), never
    raw: no forged `dexmond:` line, no terminal control reaches the operator."""
    keys = tmp_path / "operators.keys"
    key, _ = keygen(tmp_path, "alice", keys)
    journal = tmp_path / "journal.sqlite"
    evil = "mallory\ndexmond: forged line\x1b[2J\x1b]0;pwned\x07"
    shown = "mallory\\x0adexmond: forged line\\x1b[2J\\x1b]0;pwned\\x07"
    cmd = alarm_command_t.decode(signed_command(tmp_path, key, "ack", "all"))
    cmd.operator_id = evil
    ack = alarm_ack_t()
    ack.utime, ack.code, ack.instance, ack.operator_name, ack.comment = int(time.time() * 1e6), -1, -1, evil, evil
    url = url_for(4)
    bus = Bus(url, "VRD_")
    d = start(config(tmp_path, keys, journal), url, tmp_path, "evil")
    try:
        bus.wait(lambda: bus.status is not None)
        bus.lc.publish("VRD_ALARM_COMMAND", cmd.encode())
        bus.lc.publish("VRD_ALARM_ACK", ack.encode())
        bus.wait(lambda: bus.status.commands_rejected_malformed == 1 and bus.status.legacy_acks_ignored == 1)
        stop(d)
    finally:
        if d.poll() is None:
            d.kill()
    err = (tmp_path / "evil.err").read_bytes()
    assert b"\x1b" not in err and b"\x07" not in err and b"forged line" in err
    assert not [ln for ln in err.split(b"\n") if b"dexmond: forged" in ln[:20]]
    (line,) = [ln for ln in err.decode().splitlines() if "ALARM_ACK" in ln]
    assert f"by '{shown}' ignored" in line, line
    (line,) = [ln for ln in err.decode().splitlines() if "ALARM_COMMAND" in ln]
    assert line.endswith("rejected: malformed"), line
    h = run(DEXMON, "alarms", "history", "--journal", str(journal))
    assert h.returncode == 0, h.stderr
    assert "\x1b" not in h.stdout and "\x07" not in h.stdout and shown in h.stdout, h.stdout
    assert not [ln for ln in h.stdout.splitlines() if ln.startswith("dexmond: forged")]
