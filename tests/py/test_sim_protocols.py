"""The simulator's three bus protocols (firmware/sim/README.md "Bus protocols") proved from
outside: tests/data/proto_{dexmon,canopen,vendor}.log.gz are one dive (same plant, motion and
seed) in dexmon's own frames, as CiA 402 drives + a CiA 404 sensor, and in a vendor's DBC.
Each is decoded with an independent peer -- cantools against firmware/protocol/dexmon.dbc, the
canopen package with the PDO mapping and scaling of examples/canopen/*.dcf / *.eds, cantools
against examples/dbc/vendor_arm.dbc -- and the positions, velocities, currents, torques,
pressure and temperature must equal dexmon's within half a step of the other encoding (the
bound computed per quantity from its scale), at every sample whose SYNC instant is the same in
both recordings (the frames' lengths differ, so a burst that runs into the next SYNC period
delays that SYNC by a different amount; those samples are counted, and must be rare). The
CiA 402 state machine, EMCYs, heartbeats, the vendor's counter and checksum and the silent
node are checked against the dexmon recording's own flags."""
import collections
import gzip
import math
import os
import re
import subprocess

import cantools
import canopen
import numpy as np
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OUT = os.environ.get("OUT", "build/default")
DATA = os.path.join(ROOT, "tests", "data")
SIM = os.path.join(ROOT, OUT, "bin", "dexmon-sim")
CO_DIR = os.path.join(ROOT, "examples", "canopen")
DEXMON_DBC = os.path.join(ROOT, "firmware", "protocol", "dexmon.dbc")
VENDOR_DBC = os.path.join(ROOT, "examples", "dbc", "vendor_arm.dbc")
PROTOCOLS = ["dexmon", "canopen", "vendor"]
LINE = re.compile(r"^\((\d{10})\.(\d{6})\) can0 ([0-9A-F]{3}|[0-9A-F]{8})#((?:[0-9A-F]{2}){0,8})$")
# doc/MODEL.md §5: peak motor torque per joint; the drives' nominal K_t = τ_mot_max / 10 A.
TAU_MOT_MAX_NM = [3.0, 6.0, 4.0, 1.5, 1.5, 0.8]
VELOCITY_MEMORY = 30  # SYNCs: the node's 50 Hz low-pass keeps 0.614^30 = 4e-7 of an old input
ENCODER_FAULT_JOINT, SILENT_JOINT = 3, 5  # proto_*.scenario


def frames(name):
    """[(t_us, id, is_extended, data)] of a recording, every line a strict candump -l line."""
    out = []
    with gzip.open(os.path.join(DATA, f"proto_{name}.log.gz"), "rt") as f:
        for n, line in enumerate(f, 1):
            m = LINE.match(line.rstrip("\n"))
            assert m, f"proto_{name}.log.gz:{n}: not a candump -l line: {line!r}"
            out.append((int(m[1]) * 1000000 + int(m[2]), int(m[3], 16), len(m[3]) == 8, bytes.fromhex(m[4])))
    return out


class Samples:
    """Per-joint samples keyed by the SYNC they answer, plus the SYNC instants."""

    def __init__(self):
        self.sync_t = []
        self.state = collections.defaultdict(dict)  # joint -> {sync index: {quantity: value}}
        self.motor = collections.defaultdict(dict)
        self.env = []  # (t_us, {quantity: value})
        self.other = []  # (t_us, id, data) of everything else, in order

    def add(self, table, joint, t, values):
        """A joint's sample belongs to the last SYNC before it, or to the one before that when
        the joint has answered that SYNC already (its burst ran past the next SYNC)."""
        k = len(self.sync_t) - 1
        if k > 0 and k - 1 not in table[joint] and self.delayed(k):
            k -= 1
        assert k not in table[joint], f"joint {joint}: two samples for SYNC {k}"
        table[joint][k] = values

    def delayed(self, k):
        """SYNC k ended later than its period allows on an idle bus (it waited for a frame)."""
        return self.sync_t[k] - self.sync_t[0] - 2000 * k > 10


def decode_dexmon():
    db = cantools.database.load_file(DEXMON_DBC)
    s = Samples()
    for t, fid, ext, data in frames("dexmon"):
        assert not ext
        if fid == 0x080:
            s.sync_t.append(t)
            continue
        sig = db.decode_message(fid, data, decode_choices=False)
        if 0x181 <= fid <= 0x186:
            s.add(s.state, fid - 0x180, t, {"q_rad": sig["position"], "qd_rad_s": sig["velocity"],
                                            "enabled": sig["motor_enabled"], "fault": sig["encoder_fault"]})
        elif 0x281 <= fid <= 0x286:
            j = fid - 0x280
            s.add(s.motor, j, t, {"i_a": sig["motor_current"],
                                  "tau_nm": sig["motor_current"] * TAU_MOT_MAX_NM[j - 1] / 10.0})
        elif fid == 0x190:
            s.env.append((t, {"p_pa": sig["pressure"] * 1e3, "temp_c": sig["oil_temperature"],
                              "fault": sig["sensor_fault"]}))
        else:
            s.other.append((t, fid, data))
    return s


def decode_vendor():
    db = cantools.database.load_file(VENDOR_DBC)
    s = Samples()
    env_page = {}
    for t, fid, ext, data in frames("vendor"):
        if fid == 0x080 and not ext:
            s.sync_t.append(t)
            continue
        msg = db.get_message_by_frame_id(fid)
        assert msg.is_extended_frame == ext and msg.length == len(data), f"0x{fid:X}"
        sig = msg.decode(data, decode_choices=False)
        if msg.name.endswith("_STATE"):
            j = int(msg.name[3])
            s.add(s.state, j, t, {"q_rad": math.radians(sig["angle"]), "qd_rad_s": math.radians(sig["speed"]),
                                  "raw": data, "state": sig["drive_state"],
                                  "enabled": int(sig["drive_state"] == 2), "fault": sig["enc_fault"]})
        elif msg.name.endswith("_DRIVE"):
            s.add(s.motor, int(msg.name[3]), t, {"i_a": sig["current"], "tau_nm": sig["torque"]})
        elif msg.name == "ENV":
            env_page.update(sig)
            if sig["page"] == 2:
                assert set(env_page) >= {"pressure", "oil_temp"}, "page 2 without page 1 before it"
                s.env.append((t, {"p_pa": env_page["pressure"] * 1e5, "temp_c": env_page["oil_temp"],
                                  "fault": int(env_page["sensor_state"] == 2)}))
                env_page = {}
        else:
            s.other.append((t, fid, data))
    return s


def canopen_nodes():
    """The arm's nodes as the canopen package reads them: each joint from its DCF (PDO
    mapping and per-joint scaling), the pressure device from its EDS; PDO maps from the OD."""
    net = canopen.Network()
    nodes = {}
    for j in range(1, 7):
        od = canopen.import_od(os.path.join(CO_DIR, f"deepsea_drive_j{j}.dcf"))
        assert od.node_id == j
        nodes[j] = net.add_node(canopen.RemoteNode(j, od))
    nodes[16] = net.add_node(canopen.RemoteNode(16, canopen.import_od(os.path.join(CO_DIR, "pressure_device.eds"), 16)))
    for node in nodes.values():
        node.tpdo.read(from_od=True)
    return net, nodes


def od_value(var):
    return var.value if var.value is not None else var.default


def joint_scaling(node):
    """rad per increment, A per per-mille, N·m per per-mille: from 0x608F, 0x6091, 0x6075, 0x6076."""
    od = node.object_dictionary
    inc_per_motor_rev = od_value(od[0x608F][1]) / od_value(od[0x608F][2])
    motor_rev_per_joint_rev = od_value(od[0x6091][1]) / od_value(od[0x6091][2])
    rad_per_inc = 2 * math.pi / (inc_per_motor_rev * motor_rev_per_joint_rev)
    return rad_per_inc, od_value(od[0x6075]) * 1e-6, od_value(od[0x6076]) * 1e-6


def decode_canopen():
    net, nodes = canopen_nodes()
    s = Samples()
    current = {}

    def on_tpdo(j):
        def cb(pdo):
            rad_per_inc, a_per_pm, nm_per_pm = joint_scaling(nodes[j])
            names = {v.name for v in pdo.map}
            if "Statusword" in names:
                sw = pdo["Statusword"].raw
                s.add(s.state, j, current["t"], {"q_rad": pdo["Position actual value"].raw * rad_per_inc,
                                                  "sw": sw, "enabled": int(sw & 0x6F == 0x27),
                                                  "fault": int(sw & 0x4F == 0x08)})
            elif "Velocity actual value" in names:
                k = len(s.sync_t) - 1
                k = k if k in s.state[j] and "qd_rad_s" not in s.state[j][k] else k - 1
                s.state[j][k]["qd_rad_s"] = pdo["Velocity actual value"].raw * rad_per_inc
            else:
                s.add(s.motor, j, current["t"], {"i_a": pdo["Current actual value"].raw * a_per_pm,
                                                  "tau_nm": pdo["Torque actual value"].raw * nm_per_pm})
        return cb

    for j in range(1, 7):
        for pdo in nodes[j].tpdo.map.values():
            if pdo.enabled and pdo.cob_id:
                pdo.add_callback(on_tpdo(j))
    od16 = nodes[16].object_dictionary
    assert (od_value(od16[0x6131][1]), od_value(od16[0x6131][2])) == (0x004E0000, 0x002D0000)  # bar, °C
    p_scale = 1e5 / 10 ** od_value(od16[0x6132][1])
    t_scale = 1.0 / 10 ** od_value(od16[0x6132][2])
    env = {}

    def on_env(pdo):
        if "AI input PV.Pressure" in {v.name for v in pdo.map}:
            env.update(p_pa=pdo["AI input PV.Pressure"].raw * p_scale, temp_c=pdo["AI input PV.Oil temperature"].raw * t_scale)
        else:
            s.env.append((current["t"], dict(env, fault=pdo["AI status.Pressure"].raw & 1)))

    for pdo in nodes[16].tpdo.map.values():
        if pdo.enabled and pdo.cob_id:
            pdo.add_callback(on_env)
    pdo_ids = {pdo.cob_id for node in nodes.values() for pdo in node.tpdo.map.values() if pdo.enabled and pdo.cob_id}
    for t, fid, ext, data in frames("canopen"):
        assert not ext
        current["t"] = t
        if fid == 0x080:
            s.sync_t.append(t)
        elif fid in pdo_ids:
            net.notify(fid, bytearray(data), t * 1e-6)
        else:
            s.other.append((t, fid, data))
    return s


@pytest.fixture(scope="module")
def rec():
    return {"dexmon": decode_dexmon(), "canopen": decode_canopen(), "vendor": decode_vendor()}


def half_step(proto, quantity, ref, joint):
    """Half a step of proto's encoding of quantity at the reference values (its bound)."""
    ratio = [160, 160, 160, 100, 100, 100][joint - 1] if joint else 0
    if proto == "canopen":
        co = {"q_rad": 2 * math.pi / (2 ** 20 * ratio) if ratio else 0, "i_a": 5.0 / 1000,
              "p_pa": 1e3, "temp_c": 1e-3}
        co["qd_rad_s"] = co["q_rad"]
        co["tau_nm"] = TAU_MOT_MAX_NM[joint - 1] / 10.0 * 5.0 / 1000 if joint else 0
        return np.full_like(ref, co[quantity] / 2)
    if quantity in ("q_rad", "tau_nm"):  # IEEE single: half an ulp at the value (deg for the angle)
        scale = math.pi / 180 if quantity == "q_rad" else 1.0
        val = np.degrees(ref) if quantity == "q_rad" else ref
        return np.spacing(np.abs(val).astype(np.float32)).astype(float) / 2 * scale
    steps = {"qd_rad_s": math.radians(0.002), "i_a": 0.0005, "p_pa": 1e3, "temp_c": 0.01}
    return np.full_like(ref, steps[quantity] / 2)


def compare(ref, other, table, quantity, memory):
    same = np.array(ref.sync_t) == np.array(other.sync_t)
    bad = np.convolve(~same, np.ones(memory + 1))[:len(same)] > 0
    res = []
    for j in range(1, 7):
        a, b = getattr(ref, table)[j], getattr(other, table)[j]
        assert sorted(a) == sorted(b), f"joint {j}: {table} samples at different SYNCs"
        ks = np.array([k for k in sorted(a) if not bad[k]])
        x = np.array([a[k][quantity] for k in ks])
        y = np.array([b[k][quantity] for k in ks])
        res.append((j, len(a), len(ks), x, y))
    return res, int(np.sum(~same))


QUANTITIES = [("state", "q_rad", 0), ("state", "qd_rad_s", VELOCITY_MEMORY), ("motor", "i_a", 0),
              ("motor", "tau_nm", 0)]


@pytest.mark.no_san
@pytest.mark.parametrize("proto", ["canopen", "vendor"])
@pytest.mark.parametrize("table,quantity,memory", QUANTITIES)
def test_sim_protocols_joint_values(rec, proto, table, quantity, memory):
    """Each joint quantity equals dexmon's within half a step of proto's encoding."""
    ref, other = rec["dexmon"], rec[proto]
    assert len(ref.sync_t) == len(other.sync_t) == 24 * 500 - 1
    res, n_moved = compare(ref, other, table, quantity, memory)
    assert n_moved <= 24  # one SYNC per heartbeat second at most
    for j, n_all, n_cmp, x, y in res:
        bound = half_step(proto, quantity, x, j) + 1e-12 * np.abs(x)
        d = np.abs(y - x)
        worst = int(np.argmax(d - bound))
        print(f"{proto} {quantity} joint {j}: {n_cmp}/{n_all} samples, max |diff| {d.max():.3g}, "
              f"bound {bound.max():.3g}")
        assert n_cmp >= n_all - (memory + 1) * n_moved
        assert d[worst] <= bound[worst], f"joint {j} sample {worst}: {y[worst]} vs {x[worst]}"
        if quantity in ("q_rad", "qd_rad_s"):
            assert np.ptp(x) > 0.1  # every joint moves


@pytest.mark.no_san
@pytest.mark.parametrize("proto", ["canopen", "vendor"])
def test_sim_protocols_environment(rec, proto):
    """Pressure and oil temperature: every 20 ms sample equals dexmon's within half a step;
    the pressure covers the dive's 0 -> 70 MPa."""
    ref, other = rec["dexmon"], rec[proto]
    assert len(ref.env) == len(other.env) == 24 * 50
    for q in ("p_pa", "temp_c"):
        x = np.array([v[q] for _, v in ref.env])
        y = np.array([v[q] for _, v in other.env])
        bound = half_step(proto, q, x, 0) + 1e-12 * np.abs(x)
        print(f"{proto} {q}: max |diff| {np.abs(y - x).max():.3g}, bound {bound.max():.3g}")
        assert np.all(np.abs(y - x) <= bound)
    p = np.array([v["p_pa"] for _, v in ref.env])
    assert p.min() < 1e5 and p.max() > 69e6
    assert [v["fault"] for _, v in ref.env] == [v["fault"] for _, v in other.env]


@pytest.mark.no_san
@pytest.mark.parametrize("proto", ["canopen", "vendor"])
def test_sim_protocols_drive_state(rec, proto):
    """FAULT exactly while dexmon's encoder_fault is set (joint 3); operation enabled / ACTIVE
    wherever dexmon's motor_enabled is, except (CiA 402) the three SYNCs of switch on disabled,
    ready to switch on and switched on after power-up and after the fault."""
    ref, other = rec["dexmon"], rec[proto]
    for j in range(1, 7):
        ks = sorted(ref.state[j])
        fault_ref = [ref.state[j][k]["fault"] for k in ks]
        fault = [other.state[j][k]["fault"] for k in ks]
        assert fault == fault_ref
        assert sum(fault) == (150 if j == ENCODER_FAULT_JOINT else 0)
        on = [other.state[j][k]["enabled"] for k in ks]
        off = [i for i, e in enumerate(on) if not e and not fault[i]]
        if proto == "vendor":
            assert off == []
            continue
        sw = [other.state[j][k]["sw"] & 0x6F for k in ks]
        assert sw[:4] == [0x40, 0x21, 0x23, 0x27]  # switch on disabled .. operation enabled
        want_off = [0, 1, 2]
        if j == ENCODER_FAULT_JOINT:
            end = max(i for i, f in enumerate(fault) if f) + 1
            assert sw[end:end + 4] == [0x40, 0x21, 0x23, 0x27]
            want_off += [end, end + 1, end + 2]
        assert off == want_off


@pytest.mark.no_san
def test_sim_protocols_canopen_emcy_heartbeat(rec):
    """One EMCY 0x7305 (error register 0x21) from node 3 at the SYNC its fault starts and one
    error reset 0x0000 when it ends, none from the others; heartbeats equal dexmon's
    (boot-up 0x00, then operational 0x05 each second; node 5 silent 14-18 s)."""
    ref, co = rec["dexmon"], rec["canopen"]
    emcy = [(t, fid, d) for t, fid, d in co.other if 0x081 <= fid <= 0x0FF]
    assert [(fid, d[:4]) for _, fid, d in emcy] == [(0x083, bytes([0x05, 0x73, 0x21, 3])),
                                                   (0x083, bytes([0x00, 0x00, 0x00, 3]))]
    ks = sorted(ref.state[3])
    first = next(k for k in ks if ref.state[3][k]["fault"])
    last = max(k for k in ks if ref.state[3][k]["fault"])
    # the SYNC counter in the manufacturer bytes is that of the SYNC the sample answers
    assert [d[4] for _, _, d in emcy] == [first % 240 + 1, (last + 1) % 240 + 1]
    hb = lambda s: [(fid, d) for _, fid, d in s.other if 0x700 <= fid <= 0x77F]
    assert hb(co) == hb(ref)
    assert [d for fid, d in hb(ref) if fid == 0x705] == [b"\x00"] + [b"\x05"] * (23 - 4)
    assert {fid for _, fid, _ in co.other} == {0x083, 0x701, 0x702, 0x703, 0x704, 0x705, 0x706, 0x710}


@pytest.mark.no_san
def test_sim_protocols_vendor_counter_checksum_alive(rec):
    """JNTn_STATE: the nibble XOR checks, and the counter is the number of SYNCs answered
    before, mod 16 (joint 5 counts on while silent: the node runs on); ALIVE_n says BOOT once
    then RUN, like the heartbeats."""
    ref, ve = rec["dexmon"], rec["vendor"]
    db = cantools.database.load_file(VENDOR_DBC)
    for j in range(1, 7):
        for k, v in ve.state[j].items():
            d = v["raw"]
            x = d[7] >> 4
            for b in d[:7]:
                x ^= (b >> 4) ^ (b & 15)
            assert (x, d[7] >> 4) == (d[7] & 15, k % 16), f"joint {j} SYNC {k}: {d.hex()}"
    alive = [(fid - 0x1C0AF000, db.decode_message(fid, d)["node_state"]) for _, fid, d in ve.other]
    hb = [(fid - 0x700, {0: "BOOT", 5: "RUN"}[d[0]]) for _, fid, d in ref.other if 0x700 <= fid <= 0x77F]
    assert [(n, str(s)) for n, s in alive] == hb


@pytest.mark.no_san
def test_sim_protocols_silent_node(rec):
    """Joint node 5 is silent 14-18 s in all three: no sample of it answers a SYNC in between."""
    for proto in PROTOCOLS:
        s = rec[proto]
        ks = sorted(s.state[SILENT_JOINT])
        gap = [k for k in range(len(s.sync_t)) if k not in s.state[SILENT_JOINT]]
        assert len(gap) == 2000 and 14e6 <= s.sync_t[gap[0]] - 1765000000000000 < 14.002e6, proto
        assert len(ks) == len(s.sync_t) - 2000


def test_sim_protocols_regenerate(tmp_path):
    """The three scenarios differ only in their protocol line, and dexmon-sim regenerates the
    committed recordings byte for byte (also with --protocol overriding the scenario's)."""
    texts = {p: open(os.path.join(DATA, f"proto_{p}.scenario")).read() for p in PROTOCOLS}
    for p in PROTOCOLS:
        assert texts[p].replace(f"\nprotocol {p}\n", "\nprotocol X\n") == \
            texts["dexmon"].replace("\nprotocol dexmon\n", "\nprotocol X\n")
    for p in PROTOCOLS:
        log = tmp_path / f"{p}.log"
        subprocess.run([SIM, os.path.join(DATA, "proto_dexmon.scenario"), "--protocol", p, "--log", str(log),
                        "--quiet"], check=True)
        with gzip.open(os.path.join(DATA, f"proto_{p}.log.gz"), "rb") as f:
            assert log.read_bytes() == f.read(), f"proto_{p}: regenerated log differs: run make recordings"


@pytest.mark.no_san
def test_sim_protocols_vendor_dbc_features():
    """vendor_arm.dbc differs from dexmon.dbc in every way a DBC can: its own ids, extended
    ids, big-endian, float, multiplexed, scaled + offset signals, value tables, cycle times,
    a different counter/checksum (and none elsewhere)."""
    ve = cantools.database.load_file(VENDOR_DBC)
    dx = cantools.database.load_file(DEXMON_DBC)
    ids = {m.frame_id for m in ve.messages}
    assert ids & {m.frame_id for m in dx.messages} == {0x080}  # the controller's SYNC only
    sigs = [s for m in ve.messages for s in m.signals]
    assert any(m.is_extended_frame for m in ve.messages)
    assert any(s.byte_order == "big_endian" for s in sigs) and any(s.is_float for s in sigs)
    assert any(m.is_multiplexed() for m in ve.messages)
    assert any(s.offset != 0 and s.scale != 1 for s in sigs)
    assert any(s.choices for s in sigs)
    assert all(m.cycle_time for m in ve.messages)
    assert not any("crc" in s.name for s in sigs)
