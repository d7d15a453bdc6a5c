"""The C codecs against the CAN database: frames packed by firmware/protocol/dxm_frames.c
(via the dxm_pack_frames tool) are read back with python-can's candump-log reader, decoded
with cantools against firmware/protocol/dexmon.dbc and must give the same raw integers and
physical values (to the last scaled bit), and a CRC recomputed here; the DBC itself is
checked against doc/PROTOCOL.md; the Cortex-M4 library references no heap or stdio symbol."""
import math
import os
import re
import subprocess

import can
import cantools
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OUT = os.environ.get("OUT", "build/default")
BUILD = os.environ.get("BUILD", "build")
DBC = os.path.join(ROOT, "firmware", "protocol", "dexmon.dbc")
PACK_TOOL = os.path.join(ROOT, OUT, "bin", "dxm_pack_frames")
ARM_LIB = os.path.join(ROOT, BUILD, "arm", "libdxm_fw.a")
FORBIDDEN = {"malloc", "calloc", "realloc", "free", "_malloc_r", "_free_r", "printf",
             "sprintf", "snprintf", "vprintf", "vsnprintf", "puts", "putchar", "fputs",
             "fwrite", "_sbrk", "sqrt", "sqrtf"}


def crc8_sae_j1850(data, crc=0xFF):
    """CRC-8/SAE-J1850 written from the catalogue parameters (poly 0x1D, init 0xFF,
    xorout 0xFF, not reflected), independent of the C code."""
    for byte in data:
        crc ^= byte
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc ^ 0xFF


def frame_crc(can_id, data):
    return crc8_sae_j1850(bytes([can_id & 0xFF, can_id >> 8]) + bytes(data[:7]))


@pytest.fixture(scope="module")
def db():
    return cantools.database.load_file(DBC)


@pytest.fixture(scope="module")
def packed(tmp_path_factory):
    """(python-can Message, name, {signal: (raw, phys, req)}) for every line of the tool."""
    assert os.path.exists(PACK_TOOL), f"{PACK_TOOL} not built (make {OUT}/bin/dxm_pack_frames)"
    out = subprocess.run([PACK_TOOL, "300"], check=True, capture_output=True, text=True).stdout
    lines = out.splitlines()
    log = tmp_path_factory.mktemp("dbc") / "packed.log"
    log.write_text("".join(" ".join(l.split()[:3]) + "\n" for l in lines))
    msgs = list(can.CanutilsLogReader(str(log)))
    assert len(msgs) == len(lines)
    cases = []
    for msg, line in zip(msgs, lines):
        fields = line.split()
        sigs = {}
        for kv in fields[4:]:
            name, vals = kv.split("=")
            raw, phys, req = vals.split(":")
            sigs[name] = (int(raw), float(phys), float(req))
        cases.append((msg, fields[3], sigs))
    return cases


def test_dbc_crc_check_value():
    assert crc8_sae_j1850(b"123456789") == 0x4B


def test_dbc_frames_of_protocol(db):
    want = {0x080: ("SYNC", 1, "Topside", 2)}
    for j in range(1, 7):
        want[0x180 + j] = (f"JOINT_STATE_{j}", 8, f"Joint{j}", 2)
        want[0x280 + j] = (f"JOINT_MOTOR_{j}", 8, f"Joint{j}", 20)
        want[0x700 + j] = (f"HEARTBEAT_{j}", 1, f"Joint{j}", 1000)
    want[0x190] = ("PRESSURE", 8, "PressureNode", 20)
    want[0x710] = ("HEARTBEAT_16", 1, "PressureNode", 1000)
    assert sorted(m.frame_id for m in db.messages) == sorted(want)
    for m in db.messages:
        name, dlc, sender, cycle = want[m.frame_id]
        assert (m.name, m.length, m.senders, m.cycle_time) == (name, dlc, [sender], cycle)
        assert m.dbc.attributes["GenMsgCycleTime"].value == cycle
        assert not m.is_extended_frame
    assert {n.name for n in db.nodes} == {"Topside", "PressureNode", "Dexmon"} | {
        f"Joint{j}" for j in range(1, 7)}


# (message, signal): (start bit, length, signed, scale, unit) from doc/PROTOCOL.md's tables.
LAYOUT = {
    ("JOINT_STATE_1", "position"): (0, 32, True, 2 * math.pi / 2 ** 20, "rad"),
    ("JOINT_STATE_1", "velocity"): (32, 16, True, 1e-4, "rad/s"),
    ("JOINT_STATE_1", "counter"): (48, 4, False, 1, None),
    ("JOINT_STATE_1", "encoder_fault"): (52, 1, False, 1, None),
    ("JOINT_STATE_1", "motor_enabled"): (53, 1, False, 1, None),
    ("JOINT_STATE_1", "over_temperature"): (54, 1, False, 1, None),
    ("JOINT_STATE_1", "limit_switch"): (55, 1, False, 1, None),
    ("JOINT_STATE_1", "crc"): (56, 8, False, 1, None),
    ("JOINT_MOTOR_1", "motor_current"): (0, 16, True, 1e-3, "A"),
    ("JOINT_MOTOR_1", "motor_speed"): (16, 16, True, 0.1, "rad/s"),
    ("JOINT_MOTOR_1", "winding_temperature"): (32, 16, True, 0.1, "degC"),
    ("JOINT_MOTOR_1", "counter"): (48, 4, False, 1, None),
    ("JOINT_MOTOR_1", "overcurrent"): (52, 1, False, 1, None),
    ("JOINT_MOTOR_1", "driver_fault"): (53, 1, False, 1, None),
    ("JOINT_MOTOR_1", "crc"): (56, 8, False, 1, None),
    ("PRESSURE", "pressure"): (0, 32, False, 1, "kPa"),
    ("PRESSURE", "oil_temperature"): (32, 16, True, 0.01, "degC"),
    ("PRESSURE", "counter"): (48, 4, False, 1, None),
    ("PRESSURE", "sensor_fault"): (52, 1, False, 1, None),
    ("PRESSURE", "over_range"): (53, 1, False, 1, None),
    ("PRESSURE", "crc"): (56, 8, False, 1, None),
    ("SYNC", "counter"): (0, 8, False, 1, None),
    ("HEARTBEAT_16", "nmt_state"): (0, 8, False, 1, None),
}


def test_dbc_signal_layout(db):
    for j in range(1, 7):
        for kind in ("JOINT_STATE", "JOINT_MOTOR"):
            a, b = db.get_message_by_name(f"{kind}_1"), db.get_message_by_name(f"{kind}_{j}")
            assert [(s.name, s.start, s.length, s.scale) for s in a.signals] == \
                   [(s.name, s.start, s.length, s.scale) for s in b.signals]
    for (msg, sig), (start, length, signed, scale, unit) in LAYOUT.items():
        s = db.get_message_by_name(msg).get_signal_by_name(sig)
        assert (s.start, s.length, s.is_signed, s.byte_order) == \
               (start, length, signed, "little_endian"), (msg, sig)
        assert s.scale == pytest.approx(scale, rel=1e-15) and s.offset == 0, (msg, sig)
        assert s.unit == unit, (msg, sig)
    hb = db.get_message_by_name("HEARTBEAT_3").get_signal_by_name("nmt_state")
    assert {int(k): str(v) for k, v in hb.choices.items()} == {
        0: "BOOTUP", 4: "STOPPED", 5: "OPERATIONAL", 127: "PRE_OPERATIONAL"}


def test_dbc_decode_c_packed_frames(db, packed):
    kinds = set()
    for msg, name, sigs in packed:
        m = db.get_message_by_frame_id(msg.arbitration_id)
        assert m.name == name and msg.dlc == m.length
        kinds.add(re.sub(r"_\d+$", "", name))
        raw = m.decode(msg.data, decode_choices=False, scaling=False)
        phys = m.decode(msg.data, decode_choices=False)
        assert set(raw) == set(sigs), name
        for s in m.signals:
            c_raw, c_phys, c_req = sigs[s.name]
            assert raw[s.name] == c_raw, (name, s.name, msg.data.hex())
            # The same scaled bit: cantools' raw*scale and the C helper's agree to rounding.
            assert phys[s.name] == pytest.approx(c_phys, rel=1e-12, abs=1e-12), (name, s.name)
            # The to-raw helper rounded to the nearest step (requested values in range).
            assert abs(phys[s.name] - c_req) <= s.scale * (0.5 + 1e-6), (name, s.name, c_req)
        if m.length == 8:
            assert msg.data[7] == frame_crc(msg.arbitration_id, msg.data), (name, msg.data.hex())
        assert m.encode(phys, scaling=True, strict=False) == bytes(msg.data), name
    assert kinds == {"SYNC", "JOINT_STATE", "JOINT_MOTOR", "PRESSURE", "HEARTBEAT"}
    assert len(packed) > 1000


def test_dbc_header_examples(db):
    """The worked examples of dxm_frames.h decode to what the header says."""
    ex = {
        "181#00000400393023C9": ("JOINT_STATE_1", {"position": math.pi / 2, "velocity": 1.2345,
                                                   "counter": 3, "motor_enabled": 1,
                                                   "encoder_fault": 0, "crc": 0xC9}),
        "281#D2047B00C501055B": ("JOINT_MOTOR_1", {"motor_current": 1.234, "motor_speed": 12.3,
                                                   "winding_temperature": 45.3, "counter": 5}),
        "190#A0860100F811076F": ("PRESSURE", {"pressure": 100000, "oil_temperature": 46.0,
                                              "counter": 7, "sensor_fault": 0}),
        "080#01": ("SYNC", {"counter": 1}),
        "701#05": ("HEARTBEAT_1", {"nmt_state": 5}),
    }
    text = open(os.path.join(ROOT, "firmware", "protocol", "dxm_frames.h")).read()
    for line, (name, want) in ex.items():
        assert line in text
        ident, data = line.split("#")
        m = db.get_message_by_frame_id(int(ident, 16))
        got = m.decode(bytes.fromhex(data), decode_choices=False)
        assert m.name == name
        for k, v in want.items():
            assert got[k] == pytest.approx(v, abs=1e-9), (line, k)
        if m.length == 8:
            assert bytes.fromhex(data)[7] == frame_crc(int(ident, 16), bytes.fromhex(data))


def test_dbc_firmware_arm_no_heap_no_stdio():
    assert os.path.exists(ARM_LIB), f"{ARM_LIB} missing: run make firmware-arm"
    undef = subprocess.run(["arm-none-eabi-nm", "-u", ARM_LIB], check=True,
                           capture_output=True, text=True).stdout.split()
    defined = subprocess.run(["arm-none-eabi-nm", "--defined-only", ARM_LIB], check=True,
                             capture_output=True, text=True).stdout.split()
    external = {s for s in undef if not s.endswith(":") and s != "U"} - set(defined)
    assert not external & FORBIDDEN, external & FORBIDDEN
    assert "memset" in external  # the check sees real references
    assert {"dxm_joint_node_on_frame", "dxm_pressure_node_tick", "dxm_e2e_check",
            "dxm_crc8"} <= set(defined)
