"""lcm-spy sees every dexmon type: with the class path `make spy` uses, lcm.util.ClassDiscoverer
lists each dexmon.* class of lcm_types/dexmon/*.lcm, lcm-spy's own type database maps each
type's fingerprint (computed independently by the generated Python) back to its class, and
lcm-spy itself starts under Xvfb, reports the types and shows them (screenshot in build/)."""
import os
import re
import shlex
import struct
import subprocess
from importlib import import_module

import pytest

pytestmark = pytest.mark.no_san  # Java and the generated types: no program of $OUT

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BUILD = os.environ.get("BUILD", "build")
LCM_DIR = os.path.join(ROOT, "lcm_types", "dexmon")
JAVA_ENV = {k: v for k, v in os.environ.items() if k not in ("CLASSPATH",)}


def lcm_types():
    """'dexmon.<struct>' for every .lcm file (one struct a file), read from the sources."""
    names = []
    for f in sorted(os.listdir(LCM_DIR)):
        if f.endswith(".lcm"):
            text = open(os.path.join(LCM_DIR, f)).read()
            pkg = re.search(r"^\s*package\s+(\w+)\s*;", text, re.M).group(1)
            names += [f"{pkg}.{s}" for s in re.findall(r"^\s*struct\s+(\w+)", text, re.M)]
    return names


@pytest.fixture(scope="module")
def spy_command():
    """The java command line `make spy` runs (dry run), split into words."""
    env = {k: v for k, v in os.environ.items() if k not in ("MAKEFLAGS", "MFLAGS", "MAKELEVEL")}
    out = subprocess.run(["make", "-n", "-s", f"BUILD={BUILD}", "spy"], cwd=ROOT, env=env,
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    lines = [l for l in out.stdout.splitlines() if "lcm.spy.Spy" in l]
    assert len(lines) == 1, f"make -n spy printed no single lcm.spy.Spy command:\n{out.stdout}"
    return shlex.split(lines[0])


@pytest.fixture(scope="module")
def spy_classpath(spy_command):
    return spy_command[spy_command.index("-cp") + 1]


def test_lcm_spy_types_make_spy_classpath(spy_command, spy_classpath):
    """make spy starts lcm.spy.Spy from java (not /usr/bin/lcm-spy, whose -Xincgc Java 17
    rejects) with lcm.jar, jchart2d and the built dexmon jar, all present."""
    assert spy_command[0] == "java"
    assert "-Xincgc" not in spy_command
    jars = spy_classpath.split(":")
    assert "/usr/share/java/lcm.jar" in jars
    assert any(os.path.basename(j).startswith("jchart2d") for j in jars)
    dexmon_jar = os.path.join(ROOT, BUILD, "lcm", "dexmon_types.jar")
    assert os.path.abspath(os.path.join(ROOT, jars[-1])) == dexmon_jar
    for j in jars:
        assert os.path.isfile(os.path.join(ROOT, j)), f"{j} on make spy's class path is missing"


def test_lcm_spy_types_class_discoverer_finds_every_type(spy_classpath):
    """lcm.util.ClassDiscoverer (what lcm-spy scans with) lists each dexmon.* class, and
    with make spy's class path every class it visits loads (no NoClassDefFoundError)."""
    out = subprocess.run(["java", "-Djava.awt.headless=true", "-cp", spy_classpath,
                          "lcm.util.ClassDiscoverer"], cwd=ROOT, env=JAVA_ENV,
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    found = set(re.findall(r"dexmon_types\.jar\s+class\s+(dexmon\.\w+)$", out.stdout, re.M))
    assert found == set(lcm_types())
    assert "NoClassDefFoundError" not in out.stdout + out.stderr


SPY_TYPES_JAVA = """
import lcm.spy.LCMTypeDatabase;

public class SpyTypes {
    public static void main(String[] args) throws Exception {
        LCMTypeDatabase db = new LCMTypeDatabase();  // lcm-spy's own type loading
        for (String name : args) {
            long fp = Class.forName(name).getField("LCM_FINGERPRINT").getLong(null);
            Class<?> back = db.getClassByFingerprint(fp);
            System.out.printf("%s %016x %s%n", name, fp, back == null ? "-" : back.getName());
        }
    }
}
"""


def test_lcm_spy_types_spy_database_maps_fingerprints(spy_classpath, tmp_path):
    """lcm-spy decodes a message by looking its 8-byte fingerprint up in LCMTypeDatabase:
    each type's fingerprint from the generated Python must map back to its Java class."""
    (tmp_path / "SpyTypes.java").write_text(SPY_TYPES_JAVA)
    subprocess.run(["javac", "-nowarn", "-encoding", "UTF-8", "-cp", spy_classpath, "-d", str(tmp_path),
                    str(tmp_path / "SpyTypes.java")], cwd=ROOT, env=JAVA_ENV, check=True, timeout=120)
    names = lcm_types()
    out = subprocess.run(["java", "-Djava.awt.headless=true", "-cp", f"{spy_classpath}:{tmp_path}",
                          "SpyTypes", *names], cwd=ROOT, env=JAVA_ENV,
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    m = re.search(r"Found (\d+) LCM types", out.stdout)
    assert m and int(m.group(1)) == len(names), out.stdout
    rows = {r.split()[0]: r.split()[1:] for r in out.stdout.splitlines() if r.startswith("dexmon.")}
    assert sorted(rows) == sorted(names)
    for name in names:
        cls = getattr(import_module(name), name.split(".")[1])
        want = "%016x" % struct.unpack(">Q", cls._get_packed_fingerprint())[0]
        assert rows[name] == [want, name], f"{name}: java {rows[name]}, python fingerprint {want}"


def test_lcm_spy_types_spy_under_xvfb(spy_command, tmp_path):
    """lcm-spy itself (make spy's command, on a private LCM port) starts under Xvfb while
    dexterity_t messages flow, reports every dexmon type, and draws a non-blank window;
    the screenshot lands in build/lcm_spy.png."""
    out_dir = os.path.join(ROOT, os.environ.get("OUT", f"{BUILD}/default"))
    pub = os.path.join(out_dir, "tests", "tools", "lcm_pub_dexterity")
    assert os.access(pub, os.X_OK), f"{pub} not built (make test builds it)"
    url = f"udpm://239.255.76.67:{7700 + os.getpid() % 200}?ttl=0"
    cmd = [w if not w.startswith("--lcm-url=") else f"--lcm-url={url}" for w in spy_command]
    shot = os.path.join(ROOT, BUILD, "lcm_spy.png")
    script = f"""
set -u
{shlex.join(cmd)} > {tmp_path}/spy.out 2>&1 &
spy=$!
{shlex.quote(pub)} -u {shlex.quote(url)} -c DEXMON_DEXTERITY -n 150 -p 50 &
pub=$!
for i in $(seq 200); do grep -q 'LCM types' {tmp_path}/spy.out && break; sleep 0.1; done
sleep 4
import -window root {shlex.quote(shot)}.tmp.png && mv {shlex.quote(shot)}.tmp.png {shlex.quote(shot)}
rc=$?
kill $pub $spy 2>/dev/null; wait $spy 2>/dev/null
exit $rc
"""
    if os.path.exists(shot):
        os.remove(shot)
    run = subprocess.run(["xvfb-run", "-a", "-s", "-screen 0 1280x800x24", "bash", "-c", script],
                         cwd=ROOT, env=JAVA_ENV, capture_output=True, text=True, timeout=180)
    spy_out = (tmp_path / "spy.out").read_text()
    assert run.returncode == 0, run.stderr + spy_out
    m = re.search(r"Found (\d+) LCM types", spy_out)
    assert m and int(m.group(1)) == len(lcm_types()), spy_out
    import matplotlib.image as mpimg
    img = mpimg.imread(shot)
    assert img.shape[0] == 800 and img.shape[1] == 1280
    assert img.std() > 0.01, "screenshot is blank"
