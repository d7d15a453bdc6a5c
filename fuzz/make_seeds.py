#!/usr/bin/env python3
"""Write the seed corpora fuzz/corpus/<target>/ from the repository's own inputs.

frames:  slices of tests/data/faults.log.gz (around each injected CRC / drop / repeat fault)
         and the worked examples of dxm_frames.h / dxm_e2e.h, as fuzz_frames.cpp records
candump: the header example lines, python-can's and can-utils' other shapes, lines at the length
         limits, tests/data/bad_logs/mixed.log(.gz), log slices
config:  host/config/deepsea_arm.yaml and a few edits of it (accepted and rejected ones)
urdf:    host/config/deepsea_arm.urdf and a few edits of it
command: signed alarm_command_t encodings of each action (needs build/lcm/python: run make first)
eval:    states for fuzz_eval.cpp: q_typ at each plateau, at rest and moving, zeros, NaN, +-inf,
         1e308, subnormals, every value in range
Deterministic: run it again and the files are byte-identical. Usage: fuzz/make_seeds.py
"""
import gzip
import os
import re
import shutil
import struct

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CORPUS = os.path.join(ROOT, "fuzz", "corpus")
LOG_RE = re.compile(r"^\((\d+)\.(\d+)\) \S+ ([0-9A-Fa-f]+)#([0-9A-Fa-f]*)\s*$")


def write(target, name, data):
    d = os.path.join(CORPUS, target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def read(path):
    with open(os.path.join(ROOT, path), "rb") as f:
        return f.read()


def log_lines(path):
    with gzip.open(os.path.join(ROOT, path), "rt") as f:
        return f.read().splitlines()


def record(line, prev_us):
    """One candump line -> a 14-byte fuzz_frames record (flags, id, dlc, data, dt)."""
    m = LOG_RE.match(line)
    sec, frac, ident, hexdata = m.groups()
    us = int(sec) * 1000000 + int(frac.ljust(6, "0")[:6])
    ident = int(ident, 16)
    data = bytes.fromhex(hexdata)
    flags = 0x01  # raw id
    if len(m.group(3)) == 8:
        flags = 0x04 if ident & 0x20000000 else 0x08
        ident &= 0xFFFF
    dt = 0 if prev_us is None else min(max(us - prev_us, 0), 0xFFFF)
    rec = struct.pack("<BHB", flags, ident, len(data)) + data.ljust(8, b"\0") + struct.pack("<H", dt)
    return rec, us


def records(lines):
    out, prev = b"", None
    for ln in lines:
        rec, prev = record(ln, prev)
        out += rec
    return out


def frames_and_candump():
    examples = [  # dxm_frames.h and dxm_e2e.h worked examples, in their order
        "(1702460000.000000) can0 080#01",
        "(1702460000.000150) can0 181#00000400393023C9",
        "(1702460000.000300) can0 281#D2047B00C501055B",
        "(1702460000.000450) can0 190#A0860100F811076F",
        "(1702460000.000600) can0 701#05",
        "(1702460000.002150) can0 181#000004003930249A",
        "(1702460000.004150) can0 181#000004003930249A",
        "(1702460000.006150) can0 181#00000400393026A0",
        "(1702460000.008150) can0 181#00000400393027BC",
        "(1702460000.010150) can0 181#0000040039302806",
        "(1702460000.012150) can0 181#0000040039302F55",
        "(1702460000.014150) can0 181#00000400393029",
    ]
    write("frames", "header_examples", records(examples))
    # Error frames as candump logs them: bus-off, controller error-passive, restarted.
    errors = ["(1.000000) can0 20000040#0000000000000000", "(1.000100) can0 20000004#0030000000000000",
              "(1.000200) can0 20000100#0000000000000000", "(1.000300) can0 181#00000400393023C9",
              "(1.000400) can0 12345678#0102"]
    write("frames", "error_frames", records(errors))

    log = log_lines("tests/data/faults.log.gz")
    write("frames", "faults_start", records(log[:60]))
    write("candump", "faults_start.log", "\n".join(log[:40]) + "\n")
    # Slices around faults.expected's events (5 s crc 0x181, 9 s drop 0x182, 12 s repeat 0x183,
    # 20 s node 2 silent, 32 s SYNC missing).
    for t in (5, 9, 12, 20, 32):
        key = "(%d.%06d)" % (1765000000 + t, 0)
        i = next(k for k, ln in enumerate(log) if ln[: len(key) - 1] >= key[:-1])
        write("frames", "faults_%02ds" % t, records(log[max(i - 10, 0): i + 50]))
        write("candump", "faults_%02ds.log" % t, "\n".join(log[max(i - 5, 0): i + 20]) + "\n")

    write("candump", "header_examples.log",
          "(1702460000.123456) can0 181#A0B1C2D3E4F5A607\n(1702460000.123456) can0 080#01\n"
          "(1702460000.123456) can0 20000040#0000000000000000\n(1.5) vcan0 7FF#\n"
          "(1702460000.123456789) can0 12345678#0011223344556677\r\n  \t\n"
          "(1.5) vcan0 123##0\n(1.5) vcan0 123#R\n(1.5) vcan0 123#_1\n(1.5) vcan0 800#\n")
    # python-can's and can-utils' other shapes (candump_line.hpp), and lines at the limits
    write("candump", "foreign_shapes.log", "\n".join([
        "(2459565876.494607) can4368 4444444#5566778899AABBCC R", "(2.510001) can1 100#R T",
        "(1.5) can0 100#R8_9", "(30.005021) can0 300##111C2030405060708 R", "(30.806898) can4 20000080##0",
        "(2.501000) can0 20000080#", "(1.5) can0 181#A0B1C2D3E4F5A607_F", "(1.5)\tcan0\t080#01",
        "(1.5)   vcan0 42123#80:05:0000ABCD#11223344",
        "DROPCOUNT: dropped 3 CAN frames on 'can0' socket (total drops 3)",
        "(1765000000.000081) can0 1C0AF001#0011223344556677 T"]) + "\n")
    write("candump", "long_lines.log",
          "(1.5) can0 00123#80:00:00000000#" + "00" * 2048 + "\n(1.5) can0 4444444##3" + "AB" * 64 +
          " R\n(1.5) can0 181#" + "0" * 4400 + "\n")
    write("candump", "mixed.log", read("tests/data/bad_logs/mixed.log"))
    write("candump", "mixed.log.gz", read("tests/data/bad_logs/mixed.log.gz"))


def config():
    y = read("host/config/deepsea_arm.yaml").decode()
    write("config", "deepsea_arm.yaml", y)

    def edit(name, old, new):
        assert old in y, (name, old)
        write("config", name, y.replace(old, new, 1))

    edit("mass_override.yaml", "  # mass_kg: [14, 18, 10, 11, 6, 6]", "  mass_kg: [14, 18, 10, 11, 6, 6]")
    edit("oil_none.yaml", "oil: hydraulic_22 ", "oil: none ")
    edit("oil_unknown.yaml", "oil: hydraulic_22 ", "oil: castor ")
    edit("efficiency_above_1.yaml", "efficiency:           [0.75,", "efficiency:           [1.3,")
    edit("five_ratios.yaml", "[160, 160, 160, 100, 100, 100]", "[160, 160, 160, 100, 100]")
    edit("nan_radius.yaml", "radius_m:  [0.080,", "radius_m:  [.nan,")
    edit("measured.yaml", "speed_mode: limit", "speed_mode: measured")
    edit("unknown_field.yaml", "tool_link: tool", "tool_link: tool\ncolour: yellow")
    edit("syntax_error.yaml", "links:", "links: [")
    edit("pressures_decrease.yaml", "p_mpa:  [0, 45, 70, 110]", "p_mpa:  [0, 70, 45, 110]")
    edit("anchors.yaml", "ratio:                [160, 160, 160, 100, 100, 100]",
         "ratio: &r [160, 160, 160, 100, 100, 100]\n  c_v_m3_alias: *r")


def urdf():
    u = read("host/config/deepsea_arm.urdf").decode()
    write("urdf", "deepsea_arm.urdf", u)

    def edit(name, old, new):
        assert old in u, (name, old)
        write("urdf", name, u.replace(old, new, 1))

    joint = re.search(r'<joint name="([^"]+)" type="revolute"', u).group(0)
    edit("continuous.urdf", joint, joint.replace("revolute", "continuous"))
    edit("prismatic.urdf", joint, joint.replace("revolute", "prismatic"))
    edit("no_tool.urdf", '"tool"', '"tool_renamed"')
    axis = re.search(r'<axis xyz="[^"]*"', u).group(0)
    edit("zero_axis.urdf", axis, '<axis xyz="0 0 0"')
    edit("inf_axis.urdf", axis, '<axis xyz="inf 0 0"')
    mass = re.search(r'<mass value="[^"]*"', u).group(0)
    edit("zero_mass.urdf", mass, '<mass value="0"')
    edit("not_xml.urdf", "</robot>", "")
    # A moving branch off the chain, and a fixed one (merged into its body).
    first_link = re.search(r'<link name="([^"]+)"', u).group(1)
    for name, jtype in (("moving_branch.urdf", "revolute"), ("fixed_branch.urdf", "fixed")):
        extra = ('  <link name="extra"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" '
                 'iyy="0.01" iyz="0" izz="0.01"/></inertial></link>\n'
                 '  <joint name="extra_joint" type="%s"><parent link="%s"/><child link="extra"/>'
                 '<origin xyz="0 0.1 0"/><axis xyz="0 0 1"/>'
                 '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>\n</robot>') % (jtype, first_link)
        write("urdf", name, u.replace("</robot>", extra, 1))


def command():
    """alarm_command_t encodings (lcm-gen's Python types, build/lcm/python): signed with the
    harness's key (operator "fuzz", key 0x5a x 32, arm "fuzz-arm", channel FUZZ_ALARM_COMMAND) for every action,
    one of another operator, one cut short."""
    import hashlib
    import hmac
    import sys
    sys.path.insert(0, os.path.join(ROOT, "build", "lcm", "python"))
    from dexmon import alarm_command_t  # noqa: E402  (make builds it; run make first)
    for action in range(1, 6):
        m = alarm_command_t()
        m.utime, m.seq, m.operator_id, m.action = 1765000000000000 + action, action, "fuzz", action
        m.arm_id = "fuzz-arm"
        m.code, m.instance = (1, 1) if action != 1 else (-1, -1)
        m.duration_us = 3600000000 if action == 2 else 0
        m.comment, m.mac = "seed %d" % action, [0] * 32
        body = m.encode()
        mac = hmac.new(b"\x5a" * 32, b"FUZZ_ALARM_COMMAND\0" + body, hashlib.sha256).digest()
        write("command", "signed_action_%d" % action, body[:-32] + mac)
    m.operator_id = "somebody.else@ship"
    write("command", "other_operator", m.encode())
    write("command", "cut_short", m.encode()[:40])



def evaluator_inputs():
    """fuzz_eval.cpp records: flags, then 20 x (mode byte, 8 bytes)."""
    def rec(flags, values, mode=0):
        out = bytes([flags])
        for v in values:
            out += bytes([mode]) + struct.pack("<d", v)
        return out

    def state(q, qd, p, t=2.0):
        return list(q) + list(qd) + [0.0] * 6 + [p, t]

    q_typ, moving = (0, 30, -30, 0, 45, 0), (0.1, -0.2, 0.3, -0.4, 0.5, -0.6)
    for p in (0.01, 45, 70, 110, 150):
        write("eval", f"q_typ_{p:g}mpa", rec(0, state(q_typ, [0] * 6, p)))
        write("eval", f"moving_{p:g}mpa_temp", rec(0b0100, state(q_typ, moving, p, 30.0)))
    write("eval", "zeros", rec(0, [0.0] * 20))
    for name, v in (("nan", float("nan")), ("inf", float("inf")), ("neg_inf", float("-inf")), ("huge", 1e308),
                    ("subnormal", 5e-324)):
        write("eval", f"q1_{name}", rec(0, [v] + state(q_typ, [0] * 6, 45)[1:]))
        write("eval", f"qd2_{name}", rec(0, state(q_typ, [0, v, 0, 0, 0, 0], 45)))
        write("eval", f"pressure_{name}", rec(0b1000, state(q_typ, moving, v)))
    write("eval", "all_subnormal", rec(0b0100, [5e-324] * 20))
    write("eval", "in_range", rec(0b10000, [0.5] * 20, mode=1))


def main():
    for t in ("frames", "candump", "config", "urdf", "command", "eval"):
        shutil.rmtree(os.path.join(CORPUS, t), ignore_errors=True)
    frames_and_candump()
    config()
    urdf()
    command()
    evaluator_inputs()
    for t in sorted(os.listdir(CORPUS)):
        files = os.listdir(os.path.join(CORPUS, t))
        size = sum(os.path.getsize(os.path.join(CORPUS, t, f)) for f in files)
        print(f"{t}: {len(files)} seeds, {size} bytes")


if __name__ == "__main__":
    main()
