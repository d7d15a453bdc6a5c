"""The logs users already have (issue 23, "The logs users already have"): every log file of
python-can's and cantools' source distributions' test data that python-can reads is replayed
by dexmond, Vector ASC / BLF and PEAK TRC converted first by the one documented step
(`python -m can.logconvert IN OUT.log`, host/README.md "Logs from other tools"), and every
frame python-can reads arrives: the final STATUS's frames_total is python-can's message count,
its bus_errors python-can's error frames, its frames_unknown_id the frames that are not the
protocol's (29-bit, remote, CAN FD, or an 11-bit id firmware/protocol/dexmon.dbc does not
list, read with cantools), and no line is malformed.

A file's messages are what can.LogReader yields, those python-can's own check of a message
(can.Message(..., check=True)) refuses included (issue_1299.asc's classic frame with DLC 32
and 8 bytes, a TRC's FD frame with DLC 9 and 12 bytes): logconvert writes them like the
others and they must arrive too. cantools 45.1.0 ships no log file; its tests keep their logs
inline: every line of their string constants that python-can's candump reader reads is
replayed as one candump log per test file, the lines it reads but its check refuses (a
classic frame of 10 data bytes) being the only ones dexmond may count malformed, and each
inline PEAK TRC block python-can reads is converted and replayed like a file. Error frames
are counted as can-utils' lib.c reads candump lines: python-can reads `20000004#...` (a
controller error) as a data frame of 29-bit id 4."""
import ast
import gzip
import io
import os
import subprocess
import sys
import tarfile

import can
import cantools
import lcm
import pytest
from can.io.canutils import CanutilsLogReader

from sdists import fetch_sdist

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OUT = os.environ.get("OUT", "build/default")
DEXMOND = os.path.join(ROOT, OUT, "bin", "dexmond")
sys.path.insert(0, os.path.join(ROOT, "build", "lcm", "python"))
from dexmon import monitor_status_t  # noqa: E402

PYTHON_CAN = ("python-can", "4.6.1", "290fea135d04b8504ebff33889cc6d301e2181a54099116609f940825ffe5005")
CANTOOLS = ("cantools", cantools.__version__,
            {"45.1.0": "ea1619f3d6108a1c3ecd0f81c952ff2dffd023b244704f6f7a17c4f4dca75f73"}.get(cantools.__version__))
# python-can 4.6.1's test/data: the logs python-can reads (the rest: Python, JSON).
EXPECT_PYTHON_CAN_LOGS = 25
PROTOCOL_IDS = {m.frame_id for m in
                cantools.database.load_file(os.path.join(ROOT, "firmware", "protocol", "dexmon.dbc")).messages}


def checked(msg):
    """python-can's own verdict on a message it read: None if valid, else its reason."""
    try:
        can.Message(timestamp=msg.timestamp, arbitration_id=msg.arbitration_id, is_extended_id=msg.is_extended_id,
                    is_remote_frame=msg.is_remote_frame, is_error_frame=msg.is_error_frame, is_fd=msg.is_fd,
                    dlc=msg.dlc, data=msg.data, bitrate_switch=msg.bitrate_switch,
                    error_state_indicator=msg.error_state_indicator, check=True)
        return None
    except ValueError as e:
        return str(e)


def expected(msgs, error_lines=()):
    """What the final STATUS must count for python-can's messages; error_lines: the indices of
    the ones whose candump line is an error frame by can-utils' lib.c (an 8-digit id with
    CAN_ERR_FLAG) where python-can's reader takes only class CAN_ERR_BUSERROR as one."""
    error = [m.is_error_frame or k in error_lines for k, m in enumerate(msgs)]
    unknown = sum(not e and (m.is_extended_id or m.is_remote_frame or m.is_fd or m.arbitration_id not in PROTOCOL_IDS)
                  for e, m in zip(error, msgs))
    return {"frames_total": len(msgs), "bus_errors": sum(error), "frames_unknown_id": unknown}


def replay(log, tmp_path):
    """dexmond on a candump log: (exit status, stderr, the final STATUS)."""
    rec = tmp_path / (os.path.basename(log) + ".lcmlog")
    p = subprocess.run([DEXMOND, "--replay", str(log), "--fast", "--exit-at-end", "--lcm-url", "memq://",
                        "--record", str(rec)], capture_output=True, text=True, timeout=120)
    st = [monitor_status_t.decode(e.data) for e in lcm.EventLog(str(rec), "r") if e.channel.endswith("STATUS")]
    return p.returncode, p.stderr, st[-1] if st else None


def convert(src, tmp_path):
    """The documented step: python -m can.logconvert SRC OUT.log (python-can's candump writer)."""
    out = tmp_path / (os.path.basename(src) + ".log")
    subprocess.run([sys.executable, "-m", "can.logconvert", str(src), str(out)], check=True, capture_output=True,
                   timeout=120)
    return out


def check_replay(name, log, msgs, tmp_path, malformed=0, error_lines=()):
    rc, err, st = replay(log, tmp_path)
    want = expected(msgs, error_lines)
    got = {k: getattr(st, k) for k in want} if st else {}
    kinds = (f"{sum(m.is_error_frame for m in msgs)} error, {sum(m.is_remote_frame for m in msgs)} remote, "
             f"{sum(m.is_fd for m in msgs)} FD, {sum(m.is_extended_id for m in msgs)} 29-bit")
    print(f"{name}: python-can reads {len(msgs)} frames ({kinds}); dexmond: frames_total "
          f"{st.frames_total if st else '-'}, malformed_lines {st.malformed_lines if st else '-'}, "
          f"frames_unknown_id {st.frames_unknown_id if st else '-'}, bus_errors {st.bus_errors if st else '-'}")
    assert rc == 0 and st, err
    assert got == want and st.malformed_lines == malformed and st.read_errors == 0, (name, got, want, err)


def python_can_logs(tmp_path_factory):
    """[(name, path)] of python-can's test/data files, extracted."""
    dest = tmp_path_factory.mktemp("python_can_data")
    files = []
    with tarfile.open(fetch_sdist(*PYTHON_CAN)) as tar:
        for m in tar.getmembers():
            parts = m.name.split("/")
            if m.isfile() and parts[1:3] == ["test", "data"] and len(parts) == 4:
                path = dest / parts[3]
                path.write_bytes(tar.extractfile(m).read())
                files.append((parts[3], path))
    return sorted(files)


def read_all(path):
    """python-can's messages of a log (can.LogReader by its suffix), or None if it cannot read it."""
    try:
        with can.LogReader(str(path)) as r:
            return list(r)
    except Exception:  # an unknown suffix, or a file its reader refuses: not a log python-can reads
        return None


def test_foreign_logs_python_can_test_data(tmp_path_factory, tmp_path):
    """Each log of python-can's test/data, converted (ASC, BLF, TRC) and replayed."""
    files = python_can_logs(tmp_path_factory)
    readable = []
    for name, path in files:
        msgs = read_all(path)
        if msgs is None:
            print(f"{name}: python-can reads no log from it")
            continue
        for m in msgs:
            if checked(m):
                print(f"{name}: python-can's check refuses {m}: {checked(m)}")
        readable.append(name)
        log = convert(path, tmp_path)
        lines = log.read_text().splitlines()
        assert len(lines) == len(msgs), (name, len(lines), len(msgs))
        check_replay(name, log, msgs, tmp_path)
    assert len(readable) == EXPECT_PYTHON_CAN_LOGS, readable


def cantools_tests(tmp_path_factory):
    """{test file name: its source} of cantools' sdist tests/*.py."""
    out = {}
    with tarfile.open(fetch_sdist(*CANTOOLS)) as tar:
        for m in tar.getmembers():
            parts = m.name.split("/")
            if m.isfile() and parts[1:2] == ["tests"] and len(parts) == 3 and parts[2].endswith(".py"):
                out[parts[2]] = tar.extractfile(m).read().decode()
    return out


def string_constants(source):
    return [n.value for n in ast.walk(ast.parse(source)) if isinstance(n, ast.Constant) and isinstance(n.value, str)]


def candump_line(line):
    """python-can's candump reader on one line: (message, its check's reason or None), or None."""
    try:
        msgs = list(CanutilsLogReader(io.StringIO(line + "\n")))
    except Exception:  # not a line python-can reads
        return None
    return (msgs[0], checked(msgs[0])) if msgs else None


def lib_c_error_frame(line):
    """can-utils' lib.c parse_canframe: an 8-digit id with CAN_ERR_FLAG (0x20000000) set."""
    ident = line.split()[2].split("#")[0]
    return len(ident) == 8 and int(ident, 16) & 0xE0000000 == 0x20000000


def test_foreign_logs_cantools_inline_candump(tmp_path_factory, tmp_path):
    """cantools' inline candump lines, one log per test file: python-can's valid frames all
    arrive, the lines its check refuses are the only malformed ones."""
    logs = 0
    for name, source in sorted(cantools_tests(tmp_path_factory).items()):
        valid, refused = [], []
        for c in string_constants(source):
            for line in c.split("\n"):
                r = candump_line(line) if line.strip() else None
                if r:
                    (refused if r[1] else valid).append((line, r[0]))
        if not valid:
            continue
        logs += 1
        log = tmp_path / f"cantools_{name}.log"
        log.write_text("".join(line.strip() + "\n" for line, _ in valid + refused))
        for line, _ in refused:
            print(f"cantools {name}: python-can reads but refuses {line.strip()!r}: {checked(_)}")
        errors = {k for k, (line, _) in enumerate(valid) if lib_c_error_frame(line)}
        check_replay(f"cantools {name} (inline candump lines)", log, [m for _, m in valid], tmp_path,
                     malformed=len(refused), error_lines=errors)
    assert logs == 3  # test_command_line.py, test_logreader.py, test_plot.py


def test_foreign_logs_cantools_inline_trc(tmp_path_factory, tmp_path):
    """cantools' inline PEAK TRC logs that python-can reads: converted, replayed."""
    read = 0
    for name, source in sorted(cantools_tests(tmp_path_factory).items()):
        for k, c in enumerate(s for s in string_constants(source) if s.lstrip().startswith(";") and "\n" in s):
            trc = tmp_path / f"cantools_{name}_{k}.trc"
            trc.write_text(c)
            msgs = read_all(trc)
            if msgs is None:
                print(f"cantools {name} TRC block {k}: python-can reads no log from it")
                continue
            for m in msgs:
                if checked(m):
                    print(f"cantools {name} TRC block {k}: python-can's check refuses {m}: {checked(m)}")
            read += 1
            check_replay(f"cantools {name} TRC block {k} ({c.splitlines()[0].strip()})", convert(trc, tmp_path), msgs,
                         tmp_path)
    assert read == 4


@pytest.mark.parametrize("suffix", [".log", ".log.gz"])
def test_foreign_logs_python_can_writer(tmp_path, suffix):
    """python-can's candump writer (can.Logger by suffix, plain and gzip) on every kind of frame
    it writes: all arrive, none malformed."""
    std = {"is_extended_id": False}
    msgs = [
        can.Message(timestamp=1765000000.0001, arbitration_id=0x181, data=bytes(range(8)), channel="can0", **std),
        can.Message(timestamp=1765000000.0002, arbitration_id=0x80, data=b"\x01", is_rx=False, **std),
        can.Message(timestamp=1765000000.0003, arbitration_id=0x1C0AF001, data=b"\x00"),
        can.Message(timestamp=1765000000.0004, arbitration_id=0x4444444, data=b""),
        can.Message(timestamp=1765000000.0005, arbitration_id=0x100, is_remote_frame=True, dlc=8, **std),
        can.Message(timestamp=1765000000.0006, arbitration_id=0x7FF, is_fd=True, bitrate_switch=True,
                    data=bytes(range(64)), **std),
        can.Message(timestamp=1765000000.0007, arbitration_id=0x18EBFF00, is_fd=True, error_state_indicator=True,
                    data=bytes(12)),
        can.Message(timestamp=1765000000.0008, is_error_frame=True),
        can.Message(timestamp=1765000000.0009, arbitration_id=0x701, data=b"\x05", channel="PCAN_USBBUS1", **std),
        can.Message(timestamp=1765000000.0010, arbitration_id=0x123, data=b"\x11\x22", channel="vector_channel_12",
                    **std),
    ]
    path = tmp_path / f"written{suffix}"
    with can.Logger(str(path)) as w:
        for m in msgs:
            w.on_message_received(m)
    text = gzip.decompress(path.read_bytes()).decode() if suffix.endswith(".gz") else path.read_text()
    print(text)
    check_replay(f"python-can's writer ({suffix})", path, msgs, tmp_path)
