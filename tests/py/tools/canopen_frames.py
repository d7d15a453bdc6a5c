"""The frames of tests/unit/test_canopen_adapter.cpp, encoded by the `canopen` package (not by
dexmon): LocalNodes built from examples/canopen/deepsea_drive_j3.dcf and pressure_device.eds
put their TPDOs, SYNCs, EMCYs and heartbeats on a python-can virtual bus, and each frame read
back is written as a row of the C++ table with what the adapter must make of it, the values
scaled from the objects as the canopen package reads them (0x608F, 0x6091, 0x6075, 0x6131,
0x6132). `python tests/py/tools/canopen_frames.py > tests/unit/canopen_frames.inc`;
tests/py/test_canopen_frames.py checks the committed table is this script's output."""
import math
import os
import sys

import can
import canopen

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
CO_DIR = os.path.join(ROOT, "examples", "canopen")
ENABLED, ENCODER_FAULT, DRIVER_FAULT, OVER_TEMP, LIMIT = 2, 1, 32, 4, 8


def value(var):
    return var.value if var.value is not None else var.default


class Bus:
    def __init__(self):
        self.net = canopen.Network()
        self.net.connect(interface="virtual", channel="canopen_frames", receive_own_messages=False)
        self.rx = can.Bus(interface="virtual", channel="canopen_frames")
        self.rows = []

    def node(self, node_id, path):
        node = canopen.LocalNode(node_id, canopen.import_od(path, node_id))
        self.net.add_node(node)
        node.tpdo.read(from_od=True)
        return node

    def take(self, what, verdict="DXM_E2E_OK", readings=(), lost=0, dlc=None, extended=False):
        m = self.rx.recv(5)
        assert m is not None, what
        data = bytes(m.data[:dlc] if dlc is not None else m.data)
        self.rows.append((what, m.arbitration_id, extended, data, verdict, lost, list(readings)))

    def drain(self):
        while self.rx.recv(0.05) is not None:
            pass

    def close(self):
        self.net.disconnect()
        self.rx.shutdown()


def joint(j, q, qd, flags, fault=False):
    return f"{{Reading::JOINT, {j}, {q!r}, {qd!r}, {flags}, {int(fault)}, -1, 0, 0, 0}}"


def main():
    bus = Bus()
    d3 = bus.node(3, os.path.join(CO_DIR, "deepsea_drive_j3.dcf"))
    pr = bus.node(16, os.path.join(CO_DIR, "pressure_device.eds"))
    od = d3.object_dictionary
    rad = 2 * math.pi * value(od[0x608F][2]) / value(od[0x608F][1]) * value(od[0x6091][2]) / value(od[0x6091][1])
    gear = value(od[0x6091][1]) / value(od[0x6091][2])
    amp = value(od[0x6075]) * 1e-6
    t1, t2, t3 = d3.tpdo[1], d3.tpdo[2], d3.tpdo[3]

    def pdo1(sw, pos, what, readings=(), **kw):
        t1["Statusword"].raw = sw
        t1["Position actual value"].raw = pos
        t1.transmit()
        bus.take(what, readings=readings, **kw)

    def pdo3(vel, what, readings=()):
        t3["Velocity actual value"].raw = vel
        t3.transmit()
        bus.take(what, readings=readings)

    def sync(n, what, verdict="DXM_E2E_OK", lost=0, readings=None):
        bus.net.sync.transmit(n)
        bus.take(what, verdict, [f"{{Reading::SYNC, 0, 0, 0, 0, 0, {n}, 0, 0, 0}}"] if readings is None else readings,
                 lost)

    sync(1, "SYNC 1")
    pdo1(0x0237, -123456, "TPDO1 joint 3, operation enabled: the group waits for TPDO3")
    pdo3(98765, "TPDO3 joint 3: JOINT", [joint(3, -123456 * rad, 98765 * rad, ENABLED)])
    t2["Current actual value"].raw = -200
    t2["Torque actual value"].raw = 150
    t2.transmit()
    bus.take("TPDO2 joint 3: MOTOR",
             readings=[f"{{Reading::MOTOR, 3, {-200 * amp!r}, {98765 * rad * gear!r}, 0, 0, -1, 0, 0, 0}}"])
    sync(2, "SYNC 2")
    pdo1(0x0218, 2 ** 31 - 1, "TPDO1 joint 3 FAULT, the largest position")
    pdo3(-(2 ** 31), "TPDO3: JOINT with the fault",
         [joint(3, (2 ** 31 - 1) * rad, -(2 ** 31) * rad, ENCODER_FAULT | DRIVER_FAULT, True)])
    sync(3, "SYNC 3")
    pdo3(-5, "TPDO3 first this time")
    pdo1(0x0A33 | 0x80, 7, "TPDO1 switched on, warning, internal limit: JOINT",
         [joint(3, 7 * rad, -5 * rad, OVER_TEMP | LIMIT)])
    sync(4, "SYNC 4")
    pdo3(11, "TPDO3 of SYNC 4 whose TPDO1 is lost")
    sync(5, "SYNC 5: the group starts again")
    pdo1(0x0237, 8, "TPDO1 of SYNC 5: still waits for its TPDO3")
    pdo3(12, "TPDO3 of SYNC 5: JOINT", [joint(3, 8 * rad, 12 * rad, ENABLED)])
    sync(5, "SYNC 5 again", "DXM_E2E_REPEATED", readings=[])
    sync(8, "SYNC 8: 6 and 7 lost", "DXM_E2E_OK_SOME_LOST", lost=2)
    pdo1(0x0237, 9, "TPDO1 one byte short", verdict="DXM_E2E_INVALID", dlc=5)
    d3.emcy.send(0x7305, 0x21, b"\x03\x08")
    bus.take("EMCY 0x7305 from node 3", readings=["{Reading::EMCY, 3, 0, 0, 0, 0, -1, 0, 0x7305, 0x21}"])
    d3.emcy.reset()
    bus.take("EMCY error reset", readings=["{Reading::EMCY, 3, 0, 0, 0, 0, -1, 0, 0x0000, 0x00}"])
    for state, code in (("PRE-OPERATIONAL", 0x7F), ("OPERATIONAL", 0x05), ("STOPPED", 0x04)):
        d3.nmt.state = state
        d3.nmt.start_heartbeat(1000)
        bus.take(f"heartbeat {state}", readings=[f"{{Reading::NMT, 0, 0, 0, 0, 0, -1, {code}, 0, 0}}"])
        d3.nmt.stop_heartbeat()
        bus.drain()  # the periodic task's later beats
    pod = pr.object_dictionary
    p_scale = 1e5 / 10 ** value(pod[0x6132][1])
    t_scale = 1.0 / 10 ** value(pod[0x6132][2])
    for raw_p, raw_t, status in ((123456, 4321, 0), (-150, -2000, 0x02), (7000000, 0, 0x01)):
        e1, e2 = pr.tpdo[1], pr.tpdo[2]
        e1["AI input PV.Pressure"].raw = raw_p
        e1["AI input PV.Oil temperature"].raw = raw_t
        e1.transmit()
        bus.take(f"pressure TPDO1 {raw_p}: waits for the status")
        e2["AI status.Pressure"].raw = status
        e2.transmit()
        bus.take(f"pressure TPDO2 status {status}: PRESSURE",
                 readings=[f"{{Reading::PRESSURE, 0, {raw_p * p_scale!r}, {raw_t * t_scale!r}, 0, {int(status != 0)},"
                           " -1, 0, 0, 0}"])
    bus.close()
    print("// Generated by tests/py/tools/canopen_frames.py (canopen %s): do not edit." % canopen.__version__)
    print("// {what, id, extended, dlc, data, verdict, lost, n, readings {kind, joint, a, b, flags, fault,")
    print("//  counter, nmt, code, error_register}}")
    for what, cid, ext, data, verdict, lost, readings in bus.rows:
        body = ", ".join(f"0x{b:02X}" for b in data)
        r = ", ".join(readings)
        print(f'{{"{what}", 0x{cid:03X}, {str(ext).lower()}, {len(data)}, {{{body}}}, {verdict}, {lost}, {len(readings)},'
              f" {{{r}}}}},")


if __name__ == "__main__":
    sys.exit(main())
