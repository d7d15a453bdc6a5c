"""tools/lcm_columns.py, the report's many-at-once decoder from the .lcm layouts, against
lcm-gen's own Python types: random messages of every type the report reads (strings and array
sizes varying, so several layouts in one batch) decode to the values lcm-gen's decoder gives,
in input order; a foreign fingerprint or a short message is counted, not decoded; a layout
that disagrees with the generated decoder is an error; without the .lcm files the same columns
come from lcm-gen's decoder message by message."""
import os
import shutil
import sys

import numpy as np
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TYPES = os.path.join(ROOT, "build", "lcm", "python")
sys.path.insert(0, os.path.join(ROOT, "tools"))
sys.path.insert(0, TYPES)
import dexmon  # noqa: E402
from lcm_columns import Columns, LayoutError, parse  # noqa: E402

KINDS = [dexmon.dexterity_t, dexmon.joint_state_t, dexmon.actuator_health_t, dexmon.monitor_status_t]


def random_message(cls, rng):
    """A message of lcm-gen's class with every field random, as its .lcm declares it (count
    fields 0..3, strings 0..11 characters)."""
    m, value = cls(), {}
    for typ, name, dims in parse(open(os.path.join(TYPES, "dexmon", cls.__name__ + ".lcm")).read()):
        shape = [value.get(d, d) for d in dims]
        n = int(np.prod(shape, dtype=int))
        if typ == "string":
            v = "x" * int(rng.integers(0, 12))
        elif typ == "double":
            v = rng.normal(size=n).tolist()
        elif typ == "boolean":
            v = [bool(x) for x in rng.integers(0, 2, n)]
        elif name.startswith("num_"):
            v = [int(rng.integers(0, 4))]
        else:
            v = [int(x) for x in rng.integers(-100, 100, n)]
        if typ != "string":
            v = v[0] if not dims else (np.reshape(v, shape).tolist() if len(shape) > 1 else v)
        value[name] = v
        setattr(m, name, v)
    return m


def as_list(v):
    return list(v) if isinstance(v, (map, tuple, list)) else v


@pytest.mark.parametrize("cls", KINDS, ids=lambda c: c.__name__)
def test_lcm_columns_equal_lcm_gen(cls):
    rng = np.random.default_rng(5)
    msgs = [random_message(cls, rng) for _ in range(300)]
    for i, m in enumerate(msgs):
        m.utime = 1_765_000_000_000_000 + i  # a key to find each one among the layouts
    datas = [m.encode() for m in msgs]
    names = [n for n in cls.__slots__]
    cols, bad = Columns(TYPES).decode(cls, datas + [b"\x00" * 40, datas[0][:20]], names)
    assert bad == 2
    got = {}
    for c in cols:
        for i in range(len(c["utime"])):
            got.setdefault(int(c["utime"][i]), []).append({k: as_list(np.asarray(c[k][i]).tolist()) for k in names})
    assert sum(map(len, got.values())) == len(msgs)
    for d in datas:
        want = cls.decode(d)
        row = got[want.utime].pop(0)
        for k in names:
            w = as_list(getattr(want, k))
            w = [as_list(x) for x in w] if isinstance(w, list) else w
            assert row[k] == w, (k, row[k], w)


def test_lcm_columns_keep_input_order_in_a_shape():
    rng = np.random.default_rng(9)
    msgs = [random_message(dexmon.joint_state_t, rng) for _ in range(200)]
    for i, m in enumerate(msgs):
        m.num_joints = 6
        for k in ("q_rad", "qd_rad_s", "qdd_rad_s2", "motor_current_a", "motor_speed_rad_s", "winding_temp_c"):
            setattr(m, k, [float(i)] * 6)
        m.flags, m.valid, m.utime = [0] * 6, [True] * 6, 1000 - i
    (c,), bad = Columns(TYPES).decode(dexmon.joint_state_t, [m.encode() for m in msgs], ["utime", "q_rad"])
    assert bad == 0 and c["utime"].tolist() == [1000 - i for i in range(200)] and c["q_rad"][:, 0].tolist() == \
        [float(i) for i in range(200)]


def test_lcm_columns_layout_out_of_step_is_an_error(tmp_path):
    shutil.copytree(TYPES, tmp_path / "types")
    lcm = tmp_path / "types" / "dexmon" / "joint_state_t.lcm"
    lcm.write_text(lcm.read_text().replace("double  q_rad[num_joints];", "double  qd_rad_s[num_joints];", 1)
                   .replace("double  qd_rad_s[num_joints];", "double  q_rad[num_joints];", 2)
                   .replace("double  q_rad[num_joints];", "double  qd_rad_s[num_joints];", 1))
    m = random_message(dexmon.joint_state_t, np.random.default_rng(1))
    m.num_joints, m.q_rad, m.qd_rad_s = 1, [1.0], [2.0]
    for k in ("qdd_rad_s2", "motor_current_a", "motor_speed_rad_s", "winding_temp_c"):
        setattr(m, k, [0.0])
    m.flags, m.valid = [0], [True]
    with pytest.raises(LayoutError, match="lcm-gen's decoder"):
        Columns(str(tmp_path / "types")).decode(dexmon.joint_state_t, [m.encode()], ["utime"])


def test_lcm_columns_without_lcm_files(tmp_path):
    shutil.copytree(TYPES, tmp_path / "types", ignore=shutil.ignore_patterns("*.lcm"))
    rng = np.random.default_rng(3)
    datas = [random_message(dexmon.dexterity_t, rng).encode() for _ in range(50)]
    names = ["utime", "oil", "tau_mod_nm", "valid"]
    fast, _ = Columns(TYPES).decode(dexmon.dexterity_t, datas, names)
    slow, _ = Columns(str(tmp_path / "types")).decode(dexmon.dexterity_t, datas, names)

    def rows(cols):
        return sorted((int(c["utime"][i]), str(c["oil"][i]), tuple(np.asarray(c["tau_mod_nm"][i]).tolist()),
                       bool(c["valid"][i])) for c in cols for i in range(len(c["utime"])))

    assert rows(fast) == rows(slow) and len(rows(fast)) == 50
