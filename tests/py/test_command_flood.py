"""A flood of forged and malformed commands with legitimate ones among them, over loopback udpm
(ttl=0): 10,000 bad ALARM_COMMANDs a second for 10 s (undecodable bytes, an operator dexmond has
no key for, alice's command with its MAC changed) with 20 of alice's `dexmon alarm ack all`
interleaved, sent by tools/dxm_flood.py (paced by count), and one more after them. Each
legitimate command gets its verdict on ALARM_RESULT, signed with alice's key (checked with
Python's hmac) and tied to its bytes by their SHA-256; forgeries get none; STATUS's command
counters add up exactly to what the sender counted (each kind in its own counter when none was
dropped). The last command orders the count: commands are taken in the order received, so once
its verdict is out and a STATUS counts it, every datagram before it is counted.

Loss: liblcm's receive thread empties the socket into its own queue, which holds seconds of the
flood (lcm_publisher.hpp); the socket's buffer is LCM's recv_buf_size of the URL (4 MiB,
net.core.rmem_max here) so the kernel drops nothing either. The kernel's RcvbufErrors
(/proc/net/snmp, every socket of the machine) tell if it did: then dexmond counted at least what
the sender sent less those (what a dropped datagram never reached dexmond to be counted)."""
import hashlib
import json
import os
import signal
import subprocess
import sys

import pytest

from test_command_verdicts import ARM, DEXMOND, ROOT, Bus, config, keygen, mac_of, signed_command

DATA = os.path.join(ROOT, "tests", "data")
FLOOD = os.path.join(ROOT, "tests", "py", "tools", "dxm_flood.py")
from dexmon import alarm_result_t  # noqa: E402

RATE, SECONDS, LEGIT = 10000, 10, 20
REJECTED = ["malformed", "unknown_operator", "bad_mac", "expired", "replayed", "other_arm", "seq_ahead"]


def url_and_port():
    port = 7100 + os.getpid() % 90
    return f"udpm://239.255.76.67:{port}?ttl=0&recv_buf_size={4 << 20}", port


def rcvbuf_errors():
    """The kernel's count of UDP datagrams dropped at a full socket buffer, any socket."""
    lines = [line.split() for line in open("/proc/net/snmp") if line.startswith("Udp:")]
    return int(lines[1][lines[0].index("RcvbufErrors")])


def counted(st):
    return st.commands_applied + st.commands_refused + st.commands_dropped + \
        sum(getattr(st, "commands_rejected_" + k) for k in REJECTED)


def bad_payloads(tmp_path, mallory, alice_data):
    """The three kinds of bad command, one file each, and the STATUS counter each must land in."""
    forged = bytearray(alice_data)
    forged[-1] ^= 0x5A
    kinds = {"malformed": b"\x00\x01not an alarm_command_t" * 3, "unknown_operator": mallory, "bad_mac": bytes(forged)}
    files = {}
    for kind, data in kinds.items():
        f = tmp_path / f"bad_{kind}.bin"
        f.write_bytes(data)
        files[str(f)] = kind
    return files


def verdicts(bus, secret):
    """{SHA-256 of a command: (outcome, text)} of the verdicts received, each checked to be
    signed with alice's key."""
    out = {}
    for raw in bus.results:
        assert raw[-32:] == mac_of(secret, "VRD_ALARM_RESULT", raw)
        m = alarm_result_t.decode(raw)
        out[bytes(b & 0xFF for b in m.command_sha256)] = (m.outcome, m.text)
    return out


@pytest.mark.no_san  # 100,000 datagrams: the verifier's paths are those test_command_verdicts runs under SAN
def test_command_flood_legit_commands_get_verdicts(tmp_path):
    keys = tmp_path / "operators.keys"
    key, secret = keygen(tmp_path, "alice", keys)
    mkey, _ = keygen(tmp_path, "mallory")
    url, port = url_and_port()
    bus = Bus(url, "VRD_")
    d = subprocess.Popen([DEXMOND, "--replay", os.path.join(DATA, "faults.log.gz"), "--speed", "1", "--config",
                          config(tmp_path, keys, tmp_path / "journal.sqlite"), "--lcm-url", url],
                         stderr=open(tmp_path / "dexmond.err", "w"), cwd=ROOT)
    try:
        bus.wait(lambda: bus.status is not None)
        # stamped once dexmond runs (a command stamped before its start is rejected)
        legit_dir = tmp_path / "legit"
        legit_dir.mkdir()
        legit = [signed_command(tmp_path, key, "ack", "all") for _ in range(LEGIT)]
        for k, data in enumerate(legit):
            (legit_dir / f"{k:02d}.bin").write_bytes(data)
        bad = bad_payloads(tmp_path, signed_command(tmp_path, mkey, "ack", "all"), legit[0])
        kernel_drops = rcvbuf_errors()
        sender = subprocess.Popen([sys.executable, FLOOD, str(port), "VRD_ALARM_COMMAND", str(RATE), str(SECONDS),
                                   str(legit_dir)] + list(bad), stdout=subprocess.PIPE, text=True)
        bus.wait(lambda: sender.poll() is not None, timeout_s=300)
        assert sender.returncode == 0
        sent = json.loads(sender.stdout.read())
        total = sum(sent["bad"].values()) + sent["legit"]
        assert sent["legit"] == LEGIT and total == RATE * SECONDS + LEGIT
        # one more command after the flood: commands are taken in the order received, so once its
        # verdict is out and a STATUS has counted it, every datagram before it is counted too
        marker = signed_command(tmp_path, key, "ack", "all")
        legit.append(marker)
        bus.lc.publish("VRD_ALARM_COMMAND", marker)
        bus.wait(lambda: hashlib.sha256(marker).digest() in verdicts(bus, secret))
        applied = sum(1 for outcome, _ in verdicts(bus, secret).values() if outcome == alarm_result_t.OUTCOME_APPLIED)
        bus.wait(lambda: bus.status.commands_applied >= applied)
        total += 1
        kernel_drops = rcvbuf_errors() - kernel_drops
        st = bus.status
        got = {k: getattr(st, "commands_rejected_" + k) for k in REJECTED}
        print(f"\nsent {total} in {sent['seconds']:.1f} s; applied {st.commands_applied}, refused "
              f"{st.commands_refused}, dropped {st.commands_dropped}, rejected {got}; {len(bus.results)} verdicts; "
              f"{kernel_drops} datagrams dropped by the kernel")
        if kernel_drops == 0:
            assert counted(st) == total
        else:
            assert total - kernel_drops <= counted(st) <= total
        if counted(st) == total and st.commands_dropped == 0:
            want = {k: 0 for k in REJECTED}
            for f, n in sent["bad"].items():
                want[bad[f]] += n
            assert (st.commands_applied, st.commands_refused, got) == (LEGIT + 1, 0, want)
        # each legitimate command's verdict, signed with alice's key, for its bytes
        got = verdicts(bus, secret)
        for data in legit:
            assert got.get(hashlib.sha256(data).digest()) == (alarm_result_t.OUTCOME_APPLIED, "applied")
        assert len(bus.results) == LEGIT + 1  # no answer to a forgery
        d.send_signal(signal.SIGTERM)
        assert d.wait(timeout=60) == 0
    finally:
        if d.poll() is None:
            d.kill()
