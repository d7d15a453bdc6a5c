#!/usr/bin/env python3
"""Run every dexmon test suite and print one summary line `N passed, N failed`.

Suites: the C/C++ format check (tools/format.sh), CMocka unit binaries (argv, TAP output), pytest under tests/py (JUnit XML),
and the vcan/LCM integration tests (tests/integration/run.sh, TAP, inside the
micro-VM when the host kernel has no vcan). Exit status 1 if anything failed.
Before the summary: each suite's duration (the integration suite's with the time until the
VM ran its first line) and the five slowest tests: a pytest case (its JUnit time), a unit
binary, an integration script (from its "# NAME" line to its "# NAME: exit" line).
"""
import os
import re
import subprocess
import sys
import time
import xml.etree.ElementTree as ET

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.environ.get("OUT", "build/default")
TAP = re.compile(r"^(not ok|ok)\b(?:\s+\d+)?(?:\s+-)?\s*(.*?)\s*(?:#\s*(SKIP|TODO)\b\s*(.*))?$", re.I)
SCRIPT_START = re.compile(r"^# (test_\S+\.sh)$")  # tests/integration/run.sh's lines around a script
SCRIPT_END = re.compile(r"^# (test_\S+\.sh): exit -?\d+ after")
VM_UP = "# inside the CAN micro-VM"
SLOWEST = 5


class Tally:
    def __init__(self):
        self.passed, self.failed, self.skipped = 0, 0, []
        self.failures = []
        self.suites = []  # (name, seconds, note)
        self.tests = []   # (seconds, suite, name)

    def add(self, suite, name, ok, skip_reason=None):
        if skip_reason is not None:
            self.skipped.append(f"{suite}: {name}: {skip_reason}")
        elif ok:
            self.passed += 1
        else:
            self.failed += 1
            self.failures.append(f"{suite}: {name}")


    def timed(self, suite, seconds, note=""):
        """Add seconds to the suite's total (the unit binaries make one suite)."""
        for i, (name, t, n) in enumerate(self.suites):
            if name == suite:
                self.suites[i] = (name, t + seconds, n or note)
                return
        self.suites.append((suite, seconds, note))

    def report_times(self):
        parts = [f"{name} {t:.1f} s" + (f" ({note})" if note else "") for name, t, note in self.suites]
        print("suite durations: " + ", ".join(parts))
        print(f"the {SLOWEST} slowest tests:")
        for t, suite, name in sorted(self.tests, reverse=True)[:SLOWEST]:
            print(f"  {t:7.1f} s  {suite}: {name}")


def run_tap(tally, suite, cmd, env=None, total="unit"):
    """Run cmd, echo its output, count TAP lines; a crash or non-zero exit with no
    failing line counts as one failure of the suite. Its time goes to suite `total`; a unit
    binary is one test, an integration script (SCRIPT_START..SCRIPT_END) another."""
    print(f"==> {suite}: {' '.join(cmd)}", flush=True)
    t0 = time.monotonic()
    vm_up, script = None, None
    proc = subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, errors="replace")
    failed_lines, seen = 0, 0
    for line in proc.stdout:
        sys.stdout.write(line)
        now = time.monotonic()
        if vm_up is None and line.startswith(VM_UP):
            vm_up = now - t0
        if m := SCRIPT_START.match(line.strip()):
            script = (m.group(1), now)
        elif (m := SCRIPT_END.match(line.strip())) and script and script[0] == m.group(1):
            tally.tests.append((now - script[1], suite, script[0]))
            script = None
        m = TAP.match(line.strip())
        if not m:
            continue
        seen += 1
        ok = m.group(1).lower() == "ok"
        skip = (m.group(4) or "skipped") if (m.group(3) or "").upper() == "SKIP" else None
        tally.add(suite, m.group(2).strip() or f"#{seen}", ok, skip)
        failed_lines += 0 if ok else 1
    rc = proc.wait()
    seconds = time.monotonic() - t0
    tally.timed(total, seconds, f"VM running after {vm_up:.1f} s" if vm_up is not None else "")
    if total == "unit":
        tally.tests.append((seconds, "unit", suite))
    if rc != 0 and failed_lines == 0:
        tally.add(suite, f"exit status {rc}", False)
    if rc == 0 and seen == 0:
        tally.add(suite, "ran no test", False)


def run_pytest(tally):
    tests = os.path.join(ROOT, "tests", "py")
    if not any(f.startswith("test_") for f in os.listdir(tests)):
        return
    xml = os.path.join(ROOT, OUT, "pytest.xml")
    cmd = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "--timeout=600",
           f"--junitxml={xml}", tests]
    if os.environ.get("SAN") == "1":  # what the sanitizers cannot see ran in the default build
        cmd[-1:-1] = ["-m", "not no_san"]
    print(f"==> pytest: {' '.join(cmd)}", flush=True)
    t0 = time.monotonic()
    rc = subprocess.call(cmd, cwd=ROOT)
    tally.timed("pytest", time.monotonic() - t0)
    try:
        cases = ET.parse(xml).getroot().iter("testcase")
    except (OSError, ET.ParseError):
        tally.add("pytest", f"no report (exit {rc})", False)
        return
    for c in cases:
        name = f"{c.get('classname')}.{c.get('name')}"
        skip = c.find("skipped")
        bad = c.find("failure") is not None or c.find("error") is not None
        tally.add("pytest", name, not bad, None if skip is None else (skip.get("message") or "skipped"))
        tally.tests.append((float(c.get("time") or 0), "pytest", name))


def main():
    env = dict(os.environ, CMOCKA_MESSAGE_OUTPUT="TAP")
    tally = Tally()
    run_tap(tally, "format", ["bash", os.path.join(ROOT, "tools", "format.sh"), "--check"], total="format")
    for binary in sys.argv[1:]:
        run_tap(tally, os.path.basename(binary), [binary], env)
    run_pytest(tally)
    integ = os.path.join(ROOT, "tests", "integration", "run.sh")
    if os.path.exists(integ) and os.environ.get("DEXMON_NO_INTEGRATION") != "1":
        run_tap(tally, "integration", ["bash", integ], total="integration")
    tally.report_times()
    for s in tally.skipped:
        print(f"skipped: {s}")
    for f in tally.failures:
        print(f"FAILED: {f}")
    summary = f"{tally.passed} passed, {tally.failed} failed"
    if tally.skipped:
        summary += f", {len(tally.skipped)} skipped"
    print(summary)
    return 1 if tally.failed else 0


if __name__ == "__main__":
    sys.exit(main())
