"""tests/README.md maps each module to its tests: every unit, pytest and VM test file of the tree
is named there exactly once, and every test file it names exists (a new test without a row, or a
row left behind by a renamed test, fails here)."""
import glob
import os
import re

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def on_disk():
    pats = ["tests/unit/test_*.c", "tests/unit/test_*.cpp", "tests/py/test_*.py", "tests/integration/test_*.sh"]
    return sorted(os.path.basename(f) for p in pats for f in glob.glob(os.path.join(ROOT, p)))


def named():
    text = open(os.path.join(ROOT, "tests", "README.md")).read()
    return re.findall(r"`(test_\w+\.(?:c|cpp|py|sh))`", text)


def test_tests_readme_names_every_test_once():
    n = named()
    dup = sorted({x for x in n if n.count(x) > 1})
    assert dup == [], dup
    assert sorted(set(on_disk()) - set(n)) == []


def test_tests_readme_names_only_files_that_exist():
    assert sorted(set(named()) - set(on_disk())) == []
    assert len(named()) > 60
