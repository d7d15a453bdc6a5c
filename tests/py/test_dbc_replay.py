"""dexmond with `bus.protocol: dbc` (examples/dbc/vendor_arm.dbc and its signal map
vendor_arm_map.yaml) on tests/data/proto_vendor.log.gz against dexmond with its own protocol on
proto_dexmon.log.gz (the same simulated dive): the same sample sets, validity and invalid
reasons, and I_mean the model at each run's inputs.

The vendor's encodings are coarser than dexmon's (firmware/sim/README.md "Bus protocols"):
speeds in steps of 3.5e-5 rad/s, the absolute pressure in 0.01 bar (dexmon's gauge pressure in
1 kPa: the two grids 325 Pa apart), sampled in the set of their SYNC or
the next by each bus's arbitration. So the runs are compared where both sampled alike (not
near a SYNC the vendor's longer frames moved, pressures within half a step of each) and I_mean is
checked against `dexmon eval` at each run's own inputs at the sets that differ most: what is
left between them is the encodings' quantisation."""
import os
import re

import numpy as np
import pytest

import test_canopen_replay as co

ROOT = co.ROOT
DBC_DIR = os.path.join(ROOT, "examples", "dbc")


def dbc_yaml(tmp_path):
    """deepsea_arm.yaml with bus.protocol dbc and the example's DBC and map (paths absolute)."""
    text = open(co.YAML).read()
    text = text.replace("urdf: deepsea_arm.urdf", "urdf: " + os.path.join(ROOT, "host", "config", "deepsea_arm.urdf"))
    text, n = re.subn(r"(?m)^  protocol: dexmon.*$", "  protocol: dbc", text)
    assert n == 1
    text, n = re.subn(r"(?m)^  # dbc: .*$", f"  dbc: {DBC_DIR}/vendor_arm.dbc", text)
    assert n == 1
    text, n = re.subn(r"(?m)^  # signal_map: .*$", f"  signal_map: {DBC_DIR}/vendor_arm_map.yaml", text)
    assert n == 1
    path = tmp_path / "vendor_arm.yaml"
    path.write_text(text)
    return str(path)


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("dbc")
    vd = co.replay(tmp, os.path.join(co.DATA, "proto_vendor.log.gz"), dbc_yaml(tmp), "vendor")
    dx = co.replay(tmp, os.path.join(co.DATA, "proto_dexmon.log.gz"), co.YAML, "dexmon")
    return dx, vd


@pytest.mark.no_san
def test_dbc_replay_same_sets(runs):
    """Every SYNC set of the dexmon run has its twin in the vendor's: the same SYNC counter, the
    same instant but at the SYNCs the longer frames moved, the same validity and reasons."""
    (dx, _), (vd, _) = runs
    a, b = co.sets(dx), co.sets(vd)
    assert len(a) == len(b) > 10000
    assert [x.sync_counter for x in a] == [y.sync_counter for y in b]
    dt = np.array([y.utime - x.utime for x, y in zip(a, b)])
    assert 0 <= dt.min() and dt.max() < 200 and np.count_nonzero(dt) <= 30
    assert [x.valid for x in a] == [y.valid for y in b]
    assert [x.invalid_reasons for x in a] == [y.invalid_reasons for y in b]
    assert sum(x.valid for x in a) > 0.8 * len(a)


@pytest.mark.no_san
def test_dbc_replay_status_names_adapter(runs):
    """Every STATUS of the vendor's run names the DBC adapter and dexmond's version."""
    (_, _), (vd, _) = runs
    assert co.status_names(vd) == {("dbc", co.changelog_version())} and len(vd["DEXMON_STATUS"]) > 10


@pytest.mark.no_san
def test_dbc_replay_dexterity(runs):
    """DEXTERITY where both runs sampled alike: pressures within half a step of each grid, and at
    the ten sets whose I_mean differs most `dexmon eval` at each run's inputs gives that run's
    I_mean (so the difference is the inputs', not the adapter's)."""
    (dx, _), (vd, _) = runs
    a, b = co.sets(dx), co.sets(vd)
    ja = [m for m in dx["DEXMON_JOINT_STATE"] if m.sync_counter > 0]
    jb = [m for m in vd["DEXMON_JOINT_STATE"] if m.sync_counter > 0]
    p1, p2 = np.array([x.pressure_mpa for x in a]), np.array([y.pressure_mpa for y in b])
    ok = co.compared(a, b) & (np.abs(p1 - p2) <= 1e-3 + 1e-12) & np.array([x.valid and y.valid for x, y in zip(a, b)])
    assert ok.sum() > 0.6 * len(a)
    i1, i2 = np.array([x.i_mean_m for x in a]), np.array([y.i_mean_m for y in b])
    d = np.where(ok, np.abs(i1 - i2), 0)
    print(f"{ok.sum()}/{len(a)} valid sets compared: max |dI_mean| {d.max():.3g} m, median "
          f"{np.median(d[ok]):.3g} m, I_mean {i1[ok].min():.3f}..{i1[ok].max():.3f} m")
    assert np.median(d[ok]) < 1e-5 * np.median(i1[ok])
    for k in np.argsort(d)[-10:]:
        for js, dex in ((ja[k], a[k]), (jb[k], b[k])):
            e = co.eval_i_mean(js, dex)
            assert abs(e - dex.i_mean_m) <= 1e-9 * abs(dex.i_mean_m), (k, e, dex.i_mean_m)


@pytest.mark.parametrize("edit, want", [
    (("  signal_map: ", "  # signal_map: "), "bus.protocol: dbc needs bus.signal_map"),
    (("vendor_arm_map.yaml", "no_such_map.yaml"), "no_such_map.yaml"),
])
def test_dbc_replay_bad_settings(tmp_path, edit, want):
    """A DBC route the YAML does not complete, or a map that is not there: exit 2 at start,
    naming what is missing, before a frame is read."""
    path = tmp_path / "bad.yaml"
    path.write_text(open(dbc_yaml(tmp_path)).read().replace(*edit, 1))
    p = co.subprocess.run([co.DEXMOND, "--replay", os.path.join(co.DATA, "proto_vendor.log.gz"), "--fast",
                           "--exit-at-end", "--config", str(path), "--lcm-url", "memq://"],
                          capture_output=True, text=True, timeout=60)
    assert p.returncode == 2 and want in p.stderr, p.stderr
