"""pytest's set-up shared by every file of tests/py, so that each file runs alone as it runs in
the suite (`pytest tests/py/test_x.py`): the generated LCM Python types ($BUILD/lcm/python,
package `dexmon`) and this directory's helpers (spy_harness) are importable."""
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
for path in (os.path.join(ROOT, os.environ.get("BUILD", "build"), "lcm", "python"), HERE):
    if path not in sys.path:
        sys.path.insert(0, path)


def pytest_configure(config):
    config.addinivalue_line(
        "markers",
        "no_san: runs in the default build only; `make test SAN=1` deselects it (tests/run_all.py): "
        "it runs no program of $OUT, or what it adds to the tests run there is nothing a sanitizer "
        "sees (the reason beside it)",
    )
