"""Options are strict (issue 14, "silently accepted"): `dexmon eval`, `dexmond` and `dexmon-sim`
refuse an option given twice (the last one used to win) and an empty value (`--config ""` used
to fall back to the default), and `dexmon eval` every number outside its documented range
(--help): exit 2, the first line of stderr naming the option, nothing on stdout."""
import os
import subprocess

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OUT = os.environ.get("OUT", "build/default")
BIN = os.path.join(ROOT, OUT, "bin")
LOG = os.path.join(ROOT, "tests", "data", "bad_logs", "mixed.log")
SCENARIO = os.path.join(ROOT, "tests", "data", "tank_synthetic.scenario")
FAULTS = os.path.join(ROOT, "tests", "data", "faults.scenario")  # its first crc event on line 20
Q = "0,30,-30,0,45,0"

CASES = [
    # dexmon eval
    ("eval_q_twice", ["dexmon", "eval", "--q", Q, "--q", Q], "dexmon eval: --q: given twice (each option at most once)"),
    ("eval_json_twice", ["dexmon", "eval", "--json", "--json"], "dexmon eval: --json: given twice (each option at most once)"),
    ("eval_config_empty", ["dexmon", "eval", "--config", ""], "dexmon eval: --config: empty value"),
    ("eval_json_with_value", ["dexmon", "eval", "--json=yes"], "dexmon eval: --json: takes no value"),
    ("eval_unknown", ["dexmon", "eval", "--pressure", "10"], "dexmon eval: --pressure: unknown option (see dexmon eval --help)"),
    ("eval_oil_empty_with_equals", ["dexmon", "eval", "--oil="], "dexmon eval: --oil: empty value"),
    ("eval_qd_1e308", ["dexmon", "eval", "--qd", "1e308,0,0,0,0,0"],
     "dexmon eval: --qd: '1e308' is outside [-100, 100] rad/s"),
    ("eval_q_1e308", ["dexmon", "eval", "--q", "1e308,0,0,0,0,0"],
     "dexmon eval: --q: '1e308' is outside [-3600, 3600] deg"),
    ("eval_qdd_beyond", ["dexmon", "eval", "--qdd", "0,0,0,0,0,10001"],
     "dexmon eval: --qdd: '10001' is outside [-10000, 10000] rad/s^2"),
    ("eval_pressure_1e9", ["dexmon", "eval", "--pressure-mpa", "1e9"],
     "dexmon eval: --pressure-mpa: '1e9' is outside [-0.1, 200] MPa"),
    ("eval_oil_temp_below_absolute_zero", ["dexmon", "eval", "--oil-temp", "-300"],
     "dexmon eval: --oil-temp: '-300' is outside [-40, 150] deg C"),
    ("eval_q_nan", ["dexmon", "eval", "--q", "nan,0,0,0,0,0"], "dexmon eval: --q: 'nan' is not a finite number"),
    # dexmond
    ("dexmond_replay_twice", ["dexmond", "--replay", LOG, "--replay", LOG], "dexmond: --replay given twice (each option at most once)"),
    ("dexmond_fast_twice", ["dexmond", "--replay", LOG, "--fast", "--fast"], "dexmond: --fast given twice (each option at most once)"),
    ("dexmond_config_empty", ["dexmond", "--replay", LOG, "--config", ""], "dexmond: --config: empty value"),
    ("dexmond_iface_empty", ["dexmond", "--iface", ""], "dexmond: --iface: empty value"),
    ("dexmond_lcm_url_empty", ["dexmond", "--replay", LOG, "--lcm-url", ""], "dexmond: --lcm-url: empty value"),
    # dexmon-sim
    ("sim_log_twice", ["dexmon-sim", SCENARIO, "--log", "a.log", "--log", "b.log"],
     "dexmon-sim: --log given twice (each option at most once)"),
    ("sim_log_empty", ["dexmon-sim", SCENARIO, "--log", ""], "dexmon-sim: --log: empty value"),
    ("sim_seed_twice", ["dexmon-sim", SCENARIO, "--log", "-", "--seed", "1", "--seed", "2"],
     "dexmon-sim: --seed given twice (each option at most once)"),
    ("sim_quiet_twice", ["dexmon-sim", SCENARIO, "--log", "-", "--quiet", "--quiet"], "dexmon-sim: --quiet given twice (each option at most once)"),
    ("sim_protocol_twice", ["dexmon-sim", SCENARIO, "--log", "-", "--protocol", "vendor", "--protocol", "vendor"],
     "dexmon-sim: --protocol given twice (each option at most once)"),
    ("sim_protocol_unknown", ["dexmon-sim", SCENARIO, "--log", "-", "--protocol", "ethercat"],
     "dexmon-sim: --protocol: expected dexmon, canopen or vendor, got 'ethercat'"),
    ("sim_protocol_with_crc_event", ["dexmon-sim", FAULTS, "--log", "-", "--protocol", "canopen"],
     f"dexmon-sim: {FAULTS}:20: field 'can_id': crc names a frame of the dexmon protocol; not with protocol "
     "canopen (--protocol canopen)"),
]


@pytest.mark.parametrize("name, cmd, first_line", CASES, ids=[c[0] for c in CASES])
def test_cli_strict(tmp_path, name, cmd, first_line):
    r = subprocess.run([os.path.join(BIN, cmd[0])] + cmd[1:], cwd=tmp_path, capture_output=True, text=True,
                       timeout=30)
    assert r.returncode == 2, r.stderr
    assert r.stdout == ""
    assert r.stderr.split("\n")[0] == first_line
    assert not any(tmp_path.iterdir())  # nothing written (dexmon-sim's logs)


def test_cli_strict_ranges_are_inclusive():
    """The edges of each documented range still evaluate (exit 0); above the oil's table with
    the warning it always had."""
    r = subprocess.run([os.path.join(BIN, "dexmon"), "eval", "--q", "3600,-3600,0,0,0,0", "--qd",
                        "100,-100,0,0,0,0", "--qdd", "10000,-10000,0,0,0,0", "--pressure-mpa", "200", "--oil-temp",
                        "-40"], capture_output=True, text=True, timeout=30)
    assert r.returncode == 0, r.stderr
    assert "warning: pressure 200 MPa is outside the hydraulic_22 table [0, 110] MPa (viscosity extrapolated)" in r.stdout
