"""The configuration's schema is the one home of every key: host/README.md's reference table,
the man page dexmon.yaml(5) and the shipped YAML's keys are compared with what `dexmon config
--describe` says, and `dexmon config --check` judges files as dexmond's loader does."""
import json
import os
import re
import subprocess

import pytest
import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OUT = os.environ.get("OUT", "build/default")
DEXMON = os.path.join(ROOT, OUT, "bin", "dexmon")
MAN = os.path.join(ROOT, OUT, "man", "dexmon.yaml.5")
YAML = os.path.join(ROOT, "host", "config", "deepsea_arm.yaml")
README = os.path.join(ROOT, "host", "README.md")
BEGIN = "<!-- dexmon config --describe --markdown: begin -->"
END = "<!-- dexmon config --describe --markdown: end -->"


def dexmon(*args):
    return subprocess.run([DEXMON, "config", *args], capture_output=True, text=True, timeout=60)


@pytest.fixture(scope="module")
def schema():
    r = dexmon("--describe", "--json")
    assert r.returncode == 0, r.stderr
    rows = json.loads(r.stdout)
    keys = [row for row in rows if not row["section"]]
    assert len(keys) > 100, len(keys)  # every section's keys, the alarms' too
    return rows


def yaml_keys(node, path=""):
    """The key paths of a YAML mapping, the entries of `oils` as NAME (the schema's map)."""
    out = set()
    for k, v in node.items():
        p = f"{path}.{k}" if path else str(k)
        if path == "oils":
            p = "oils.NAME"
        if p != "oils":  # the mapping of the oils' sections, oils.NAME in the schema
            out.add(p)
        if isinstance(v, dict):
            out |= yaml_keys(v, p)
    return out


def test_config_readme_table_is_the_schema():
    """`make docs` writes the table; a row removed, added or changed by hand fails here."""
    text = open(README, encoding="utf-8").read()
    table = text[text.index(BEGIN) + len(BEGIN):text.index(END)].strip("\n")
    r = dexmon("--describe", "--markdown")
    assert r.returncode == 0, r.stderr
    want = r.stdout.strip("\n")
    if table != want:
        missing = set(want.splitlines()) - set(table.splitlines())
        extra = set(table.splitlines()) - set(want.splitlines())
        pytest.fail(f"host/README.md's configuration table differs from the schema (run `make docs`):\n"
                    f"  missing: {sorted(missing)[:5]}\n  not in the schema: {sorted(extra)[:5]}")


def test_config_man_page_keys_are_the_schema(schema):
    """dexmon.yaml(5) is built from the schema; its keys (.B lines) and sections (.SS) are the
    schema's, in its order, and it renders with man(1)."""
    page = open(MAN, encoding="utf-8").read()
    unescape = lambda s: s.replace("\\-", "-").replace("\\e", "\\")
    keys = [unescape(l[3:]) for l in page.splitlines() if l.startswith(".B ")]
    sections = [unescape(l[4:]) for l in page.splitlines() if l.startswith(".SS ")]
    assert keys == [r["key"] for r in schema if not r["section"]]
    assert sections == [r["key"] for r in schema if r["section"]]
    out = subprocess.run(["man", "-l", "-P", "cat", MAN], capture_output=True, text=True, timeout=60,
                         env=dict(os.environ, MANWIDTH="100"))
    assert out.returncode == 0, out.stderr
    assert "bus.sync_period_s" in out.stdout and "alarms.DEXTERITY_LOW.warning_m" in out.stdout


def test_config_shipped_yaml_keys_are_the_schema(schema):
    """Every key of the shipped YAML is in the schema, every required key is in the YAML, and
    every optional one it leaves out is named in a comment (`# mass_kg: ...`, "Optional per
    alarm: latching ...")."""
    text = open(YAML, encoding="utf-8").read()
    have = yaml_keys(yaml.safe_load(text))
    rows = {r["key"]: r for r in schema}
    assert have - set(rows) == set(), "keys of the YAML the schema does not have"
    # the keys of an optional section (record, bus.canopen) are required only when it is given
    optional = [k + "." for k, r in rows.items() if r["section"] and not r["required"]]
    required = {k for k, r in rows.items() if r["required"] and not any(k.startswith(o) for o in optional)}
    assert required - have == set(), "required keys the YAML lacks"
    commented = {w for line in text.splitlines() if "#" in line for w in re.findall(r"\w+", line.split("#", 1)[1])}
    for k, r in rows.items():
        if k not in have and (not r["required"] or k.startswith("record")):
            assert k.split(".")[-1] in commented, f"{k}: optional, neither in the YAML nor in a comment"


def test_config_describe_text_names_every_key(schema):
    r = dexmon("--describe")
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    for row in schema:
        if row["section"]:
            assert any(l.startswith(row["key"] + " (") for l in lines), row["key"]
        else:
            leaf = row["key"].split(".")[-1]
            assert any(l.split()[:1] == [leaf] for l in lines), row["key"]


CHECKS = [
    # (an edit of the shipped YAML, the exit status, a part of the message)
    (lambda s: s, 0, "ok"),
    (lambda s: s.replace("  c_r: 1.1", "  c_r: 11"), 2, "hydrodynamics.c_r: 11 is above 10, must be <= 10"),
    (lambda s: s.replace("  status_period_s: 1.0", "  status_period_s: 0"), 2,
     "publish.status_period_s: 0 is zero, must be > 0"),
    (lambda s: s.replace("synchronous: normal", "synchronous: always"), 2,
     "journal.synchronous: 'always' is not normal or full"),
    (lambda s: s.replace("    threshold_mpa: 110", "    threshold_mpa: 110\n    threshold_bar: 1100"), 2,
     "alarms.DEPTH_RATING.threshold_bar: unknown field"),
    # the URDF is loaded too: its error names the URDF (a YAML's line does not apply)
    (lambda s: s.replace("urdf: deepsea_arm.urdf", "urdf: missing.urdf"), 2, "missing.urdf: cannot open the file"),
]


@pytest.mark.parametrize("case", range(len(CHECKS)))
def test_config_check_judges_a_file(tmp_path, case):
    edit, status, part = CHECKS[case]
    text = open(YAML, encoding="utf-8").read().replace("urdf: deepsea_arm.urdf",
                                                       "urdf: " + os.path.join(ROOT, "host", "config",
                                                                               "deepsea_arm.urdf"))
    text = edit(text) if case != len(CHECKS) - 1 else edit(open(YAML, encoding="utf-8").read())
    path = tmp_path / "dexmon.yaml"
    path.write_text(text, encoding="utf-8")
    r = dexmon("--check", str(path))
    assert r.returncode == status, r.stdout + r.stderr
    assert part in (r.stdout if status == 0 else r.stderr), r.stdout + r.stderr
    if status == 2 and case != len(CHECKS) - 1:
        assert re.search(re.escape(str(path)) + r":\d+: ", r.stderr), r.stderr  # the file and the line


def test_config_usage_errors_exit_2():
    for args in ([], ["--describe", "--xml"], ["--check"], ["--bogus"]):
        r = dexmon(*args)
        assert r.returncode == 2 and "usage: dexmon config" in r.stderr, (args, r.stderr)
