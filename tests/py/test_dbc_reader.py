"""The DBC reader (host/src/adapter) against cantools, on every DBC file of cantools' own test
suite (its source distribution's tests/files/dbc/, fetched with pip at the version the venv
runs): each file cantools loads is loaded by dxm_dbc_decode with the same messages and
signals (ids, bits, scaling, ranges, units, senders, receivers, comments, value names, cycle
times, multiplexers), and every message is decoded on seeded random payloads by both, raw
integers and physical values compared bit for bit; a file cantools refuses is refused with
FILE:LINE and a reason. The same on a DBC of 64-bit signals whose scalings round apart in
integers and doubles, and on the project's own firmware/protocol/dexmon.dbc.

cantools decodes with decode_choices=False (numbers, not names; the names are compared
apart) and scaling=True (its physical values; scaling=False gives its raw values). It refuses
a whole frame whose multiplexer has a value that selects no signal and has no name, and a frame
shorter than the message: the reader decodes such a frame's other signals but says so in its
status, which must then be the reason cantools gave. Signals a multiplexer does not select are
absent from cantools' result and must be absent ("present": false) from the reader's.

Physical values are compared exactly, as IEEE doubles: where cantools' result is a Python
integer (whole factor and offset) the reader's double must be that integer correctly rounded,
which is float(cantools_value); floats compare by their bits, NaN with any NaN (neither side
promises a NaN's payload bits)."""
import glob
import hashlib
import json
import math
import os
import random
import re
import struct
import subprocess
import sys
import tarfile
import zlib

import cantools
import pytest
from cantools.database.utils import create_encode_decode_formats, encode_data

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OUT = os.environ.get("OUT", "build/default")
BUILD = os.environ.get("BUILD", "build")
TOOL = os.path.join(ROOT, OUT, "bin", "dxm_dbc_decode")
VERSION = cantools.__version__
# The sdist of the pinned cantools (tests/requirements.txt), as PyPI serves it.
SDIST_SHA256 = {"45.1.0": "ea1619f3d6108a1c3ecd0f81c952ff2dffd023b244704f6f7a17c4f4dca75f73"}
# What that version's tests/files/dbc holds and what cantools refuses of it (strict load).
EXPECT_FILES = {"45.1.0": 89}
EXPECT_REFUSED = {"45.1.0": {"bad_message_length.dbc", "incorrect-sig_valtype.dbc", "incorrect-val.dbc",
                             "issue_199.dbc", "issue_199_extended.dbc", "issue_63.dbc"}}
PAYLOADS_PER_MESSAGE = 256
SPECIAL_FLOATS = [-0.0, math.inf, -math.inf, math.nan, 1e-45, -3.4e38, 5e-324]


def fetch_dbc_files():
    """tests/files/dbc/* of cantools' sdist, extracted once into BUILD/sdist."""
    dest = os.path.join(ROOT, BUILD, "sdist", f"cantools-{VERSION}")
    dbc_dir = os.path.join(dest, "dbc")
    if os.path.isfile(os.path.join(dbc_dir, ".complete")):
        return dbc_dir
    os.makedirs(dest, exist_ok=True)
    tgz = os.path.join(dest, f"cantools-{VERSION}.tar.gz")
    if not os.path.exists(tgz):
        subprocess.run([sys.executable, "-m", "pip", "download", "-q", "--disable-pip-version-check",
                        "--no-binary", ":all:", "--no-deps", "-d", dest, f"cantools=={VERSION}"], check=True)
    digest = hashlib.sha256(open(tgz, "rb").read()).hexdigest()
    assert digest == SDIST_SHA256.get(VERSION, digest), f"{tgz}: sha256 {digest}"
    os.makedirs(dbc_dir, exist_ok=True)
    with tarfile.open(tgz) as tar:
        for member in tar.getmembers():
            parts = member.name.split("/")
            if member.isfile() and parts[1:4] == ["tests", "files", "dbc"] and len(parts) == 5:
                with open(os.path.join(dbc_dir, parts[4]), "wb") as f:
                    f.write(tar.extractfile(member).read())
    open(os.path.join(dbc_dir, ".complete"), "w").close()
    return dbc_dir


@pytest.fixture(scope="module")
def dbc_files():
    assert os.path.exists(TOOL), f"{TOOL} not built (make {OUT}/bin/dxm_dbc_decode)"
    files = sorted(f for f in glob.glob(os.path.join(fetch_dbc_files(), "*")) if f.lower().endswith(".dbc"))
    assert len(files) == EXPECT_FILES.get(VERSION, len(files))
    return files


def load_cantools(path):
    try:
        return cantools.database.load_file(path, database_format="dbc"), None
    except Exception as e:  # cantools' refusals: its own errors, ValueError, KeyError ...
        return None, f"{type(e).__name__}: {e}"


def run_tool(path, lines=()):
    p = subprocess.run([TOOL, path], input="".join(l + "\n" for l in lines), capture_output=True, text=True)
    msgs, decoded = [], []
    for line in p.stdout.splitlines():
        if line.startswith("M "):
            msgs.append(json.loads(line[2:]))
        elif line.startswith("D "):
            decoded.append(json.loads(line[2:]))
    return p.returncode, p.stderr, msgs, decoded


def expand(ranges):
    return sorted({v for lo, hi in ranges for v in range(lo, hi + 1)})


def same_float(a, b):
    """a (the reader's double) is b (cantools' int or float) exactly."""
    b = float(b)
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    return struct.pack("<d", a) == struct.pack("<d", b)


def compare_signal(where, ours, sig, errors):
    fx = float.fromhex
    checks = [
        ("start", ours["start"], sig.start),
        ("length", ours["length"], sig.length),
        ("byte order", "big_endian" if ours["big_endian"] else "little_endian", sig.byte_order),
        ("float", ours["type"].startswith("float"), sig.is_float),
        ("factor", same_float(fx(ours["factor"]), sig.scale), True),
        ("offset", same_float(fx(ours["offset"]), sig.offset), True),
        ("minimum", fx(ours["minimum"]) if ours["has_range"] else None,
         None if sig.minimum is None else float(sig.minimum)),
        ("maximum", fx(ours["maximum"]) if ours["has_range"] else None,
         None if sig.maximum is None else float(sig.maximum)),
        ("unit", ours["unit"], sig.unit or ""),
        ("receivers", ours["receivers"], list(sig.receivers)),
        ("comment", ours["comment"], sig.comment or ""),
        ("value names", [(v, n) for v, n in ours["value_names"]],
         sorted((int(v), str(n)) for v, n in (sig.choices or {}).items())),
        ("is multiplexer", ours["is_multiplexer"], sig.is_multiplexer),
        ("multiplexer", ours["multiplexer"], sig.multiplexer_signal),
        ("multiplexer values", expand(ours["multiplexer_values"]), sorted(sig.multiplexer_ids or [])),
    ]
    if not sig.is_float:
        checks.append(("signed", ours["type"] == "signed", sig.is_signed))
    for what, got, want in checks:
        if got != want:
            errors.append(f"{where}.{sig.name}: {what} {got!r}, cantools {want!r}")


def compare_messages(name, db, msgs, errors):
    ours = {(m["id"], m["extended"]): m for m in msgs}
    theirs = {(m.frame_id, m.is_extended_frame): m for m in db.messages}
    if set(ours) != set(theirs):
        errors.append(f"{name}: messages {sorted(ours)}, cantools {sorted(theirs)}")
        return
    for key, m in theirs.items():
        o = ours[key]
        cycle = None if o["cycle_time_ms"] is None else float.fromhex(o["cycle_time_ms"])
        for what, got, want in [("name", o["name"], m.name), ("length", o["length"], m.length),
                                ("senders", o["senders"], list(m.senders)), ("comment", o["comment"], m.comment or ""),
                                ("cycle time", cycle, None if m.cycle_time is None else float(m.cycle_time))]:
            if got != want:
                errors.append(f"{name}:{m.name}: {what} {got!r}, cantools {want!r}")
        by_name = {s["name"]: s for s in o["signals"]}
        if sorted(by_name) != sorted(s.name for s in m.signals):
            errors.append(f"{name}:{m.name}: signals {sorted(by_name)}, cantools {sorted(s.name for s in m.signals)}")
            continue
        for s in m.signals:
            compare_signal(f"{name}:{m.name}", by_name[s.name], s, errors)


def multiplexer_values(m):
    """Each multiplexer of M (parents first) with the values cantools knows for it."""
    out = []
    def walk(codec):
        for sig_name, by_value in codec["multiplexers"].items():
            out.append((m.get_signal_by_name(sig_name), sorted(by_value)))
            for child in by_value.values():
                walk(child)
    walk(m._codecs)
    seen, uniq = set(), []
    for sig, values in out:
        if sig.name not in seen:
            seen.add(sig.name)
            uniq.append((sig, values))
    return uniq


def payloads(m, rng):
    """Seeded payloads of M: random bytes; for a multiplexed message mostly random bytes with
    each multiplexer set (by cantools' own encoder) to one of its known values; all 0x00 and
    all 0xFF; each float set to the SPECIAL_FLOATS; one byte short and up to 64 bytes long
    (cantools ignores the excess)."""
    n = m.length
    out = [bytes(n), bytes([0xFF] * n)]
    for sig in (s for s in m.signals if s.is_float and not s.multiplexer_signal):
        fmt = create_encode_decode_formats([sig], n)
        for v in SPECIAL_FLOATS:
            out.append(encode_data({sig.name: v}, [sig], fmt, False).to_bytes(n, "big"))
    muxes = multiplexer_values(m)
    for k in range(PAYLOADS_PER_MESSAGE):
        data = rng.getrandbits(8 * n) if n else 0
        if muxes and k % 4:
            for sig, values in muxes:
                fmt = create_encode_decode_formats([sig], n)
                data = (data & fmt.padding_mask) | encode_data({sig.name: rng.choice(values)}, [sig], fmt, False)
        out.append(data.to_bytes(n, "big"))
    if n:
        out.append(out[-1][:-1])
    if n < 64:
        out.append(out[-2] + bytes(rng.getrandbits(8) for _ in range(rng.randint(1, 64 - n))))
    return out


def cantools_decode(m, data):
    try:
        return m.decode(data, decode_choices=False, scaling=True), m.decode(data, decode_choices=False, scaling=False), None
    except cantools.database.DecodeError as e:
        return None, None, str(e)


def compare_decoded(where, m, o_msg, data, got, errors, tally):
    phys, raw, err = cantools_decode(m, data)
    tally["payloads"] += 1
    if err is not None:
        want = "short_frame" if err.startswith("Wrong data size") else "unknown_multiplexer_value"
        tally[want] += 1
        if got["status"] != want:
            errors.append(f"{where} {data.hex()}: status {got['status']}, cantools: {err}")
        return
    if got["status"] != "ok":
        errors.append(f"{where} {data.hex()}: status {got['status']}, cantools decodes it")
    for osig, value in zip(o_msg["signals"], got["values"]):
        name = osig["name"]
        if (value is None) != (name not in phys):
            errors.append(f"{where} {data.hex()}: {name} present={value is not None}, cantools {name in phys}")
            continue
        if value is None:
            tally["absent"] += 1
            continue
        tally["values"] += 1
        our_raw, our_phys, our_name = value[0], float.fromhex(value[1]), value[2]
        sig = m.get_signal_by_name(name)
        if sig.is_float:
            fmt = "<f" if sig.length == 32 else "<d"
            ok_raw = same_float(struct.unpack(fmt, (our_raw & (2**sig.length - 1)).to_bytes(sig.length // 8, "little"))[0],
                                raw[name])
        else:
            ok_raw = our_raw == raw[name]
        want_name = None if sig.is_float or not sig.choices or raw[name] not in sig.choices else str(sig.choices[raw[name]])
        if not ok_raw or not same_float(our_phys, phys[name]) or our_name != want_name:
            errors.append(f"{where}.{name} {data.hex()}: raw {our_raw} phys {our_phys!r} name {our_name!r}, "
                          f"cantools {raw[name]!r} {phys[name]!r} {want_name!r}")


def new_tally():
    return dict.fromkeys(["files", "messages", "signals", "payloads", "values", "absent", "short_frame",
                          "unknown_multiplexer_value"], 0)


def check_file(path, tally, errors, refusals):
    name = os.path.basename(path)
    db, refusal = load_cantools(path)
    if db is None:
        rc, err, _, _ = run_tool(path)
        refusals[name] = (refusal, err.strip())
        if rc != 2 or not re.match(re.escape(path) + r":\d+: \S", err):
            errors.append(f"{name}: cantools refuses it ({refusal}); the reader: exit {rc}, {err!r}")
        return
    rng = random.Random(zlib.crc32(name.encode()))
    cases = [(m, data) for m in db.messages for data in payloads(m, rng)]
    lines = [f"{m.frame_id:x} {int(m.is_extended_frame)} {data.hex()}" for m, data in cases]
    rc, err, msgs, decoded = run_tool(path, lines)
    if rc != 0:
        errors.append(f"{name}: cantools loads it, the reader refuses it: {err.strip()}")
        return
    tally["files"] += 1
    tally["messages"] += len(db.messages)
    tally["signals"] += sum(len(m.signals) for m in db.messages)
    compare_messages(name, db, msgs, errors)
    ours = {(o["id"], o["extended"]): o for o in msgs}
    assert len(decoded) == len(cases), f"{name}: {len(decoded)} decoded lines for {len(cases)}"
    for (m, data), got in zip(cases, decoded):
        compare_decoded(f"{name}:{m.name}", m, ours[(m.frame_id, m.is_extended_frame)], data, got, errors, tally)


def test_dbc_reader_matches_cantools_on_its_test_files(dbc_files):
    tally = new_tally()
    errors, refusals = [], {}
    for path in dbc_files:
        check_file(path, tally, errors, refusals)
    print(f"\ncantools {VERSION}: {len(dbc_files)} DBC files, {tally['files']} loaded by both, "
          f"{len(refusals)} refused by both")
    print("compared: " + ", ".join(f"{k} {v}" for k, v in tally.items()))
    for name, (theirs, ours) in sorted(refusals.items()):
        print(f"refused {name}\n  cantools: {theirs}\n  reader:   {ours}")
    assert not errors, f"{len(errors)} differences:\n" + "\n".join(errors[:40])
    assert set(refusals) == EXPECT_REFUSED.get(VERSION, set(refusals))
    assert tally["values"] > 100000 and tally["unknown_multiplexer_value"] > 0 and tally["absent"] > 0


# Scalings whose rounding differs between Python's exact integers and doubles on 64-bit raw
# values, and floats with NaN, -0.0 and infinities among their random bits: none of cantools'
# own files has a raw value past 2^53 nor a float the payloads make special.
SCALINGS = [("3", "1"), ("7", "0.5"), ("1.0", "0.5"), ("0.001", "0"), ("-3", "1099511627776"), ("2", "-0.25"),
            ("1e3", "0"), ("1", "0"), ("0.5", "1e15"), ("10", "0.0")]
LAYOUTS = [("0|64@1+", None), ("0|64@1-", None), ("7|64@0+", None), ("6|63@0-", None), ("0|32@1-", 1), ("7|32@0+", 1),
           ("0|64@1+", 2), ("7|64@0-", 2)]


def scaling_dbc():
    lines, types, msg_id = ['VERSION ""', "BU_: E"], [], 1
    for layout, valtype in LAYOUTS:
        for factor, offset in SCALINGS:
            lines += [f"BO_ {msg_id} M{msg_id}: 8 E", f' SG_ S : {layout} ({factor},{offset}) [0|0] "" E']
            if valtype:
                types.append(f"SIG_VALTYPE_ {msg_id} S : {valtype};")
            msg_id += 1
    return "\n".join(lines + types) + "\n"


def test_dbc_reader_scaling_like_cantools(tmp_path):
    assert os.path.exists(TOOL), f"{TOOL} not built (make {OUT}/bin/dxm_dbc_decode)"
    path = str(tmp_path / "scaling.dbc")
    with open(path, "w") as f:
        f.write(scaling_dbc())
    tally = new_tally()
    errors, refusals = [], {}
    check_file(path, tally, errors, refusals)
    print(f"\nscaling: {tally}")
    assert not refusals and not errors, "\n".join(errors[:40])
    assert tally["messages"] == len(LAYOUTS) * len(SCALINGS) and tally["values"] > 20000


def test_dbc_reader_matches_cantools_on_dexmon_dbc():
    """The project's own protocol (firmware/protocol/dexmon.dbc), which dexmon's adapter reads."""
    assert os.path.exists(TOOL), f"{TOOL} not built (make {OUT}/bin/dxm_dbc_decode)"
    tally = new_tally()
    errors, refusals = [], {}
    check_file(os.path.join(ROOT, "firmware", "protocol", "dexmon.dbc"), tally, errors, refusals)
    print(f"\ndexmon.dbc: {tally}")
    assert not refusals and not errors, "\n".join(errors[:40])
    assert tally["files"] == 1 and tally["values"] > 10000
