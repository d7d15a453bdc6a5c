"""The installed dexmon, away from its source tree: `make install DESTDIR=D PREFIX=/usr` (the
package's tree, pkg/install.list), then every subcommand run from D in an empty directory, as an
unprivileged user, with a minimal environment (Debian's /usr/bin/python3, no PYTHONPATH) and the
checkout out of its reach: run as root, the test runs them as nobody while the checkout is mode
0700 (so also in a chroot, where unshare cannot make / private); run as another user, it runs them
as that user in a user and mount namespace (unshare) where tmpfs hides the checkout and the
venv. An installed path that points back into the tree fails here. Each command's output is
checked against the source tree's own build or the files it says it writes: the installed
default configuration (D/etc/dexmon/dexmon.yaml) gives the tree's numbers, the installed
recordings replay and calibrate, the record's report counts every evaluation dexmond made and
compares with the installed Table 2, the journal's alarm report is made. The installed files are
exactly those `pkg/install.sh list` names."""
import json
import os
import re
import shutil
import stat
import subprocess
import tempfile

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OUT = os.path.join(ROOT, os.environ.get("OUT", "build/default"))
TREE_DEXMON = os.path.join(OUT, "bin", "dexmon")
VENV = os.path.realpath(os.path.join(ROOT, "build", "venv"))
PNG = b"\x89PNG\r\n\x1a\n"


def changelog_version():
    return subprocess.run(["dpkg-parsechangelog", "-l", os.path.join(ROOT, "debian", "changelog"), "-S", "Version"],
                          capture_output=True, text=True, check=True).stdout.strip()


@pytest.fixture(scope="module")
def inst():
    """(install root D, working directory) under a fresh /tmp directory others may enter."""
    top = tempfile.mkdtemp(prefix="dexmon-installed-", dir="/tmp")
    os.chmod(top, 0o755)
    dest, work = os.path.join(top, "root"), os.path.join(top, "work")
    env = {k: v for k, v in os.environ.items() if not k.startswith("MAKE") and k != "MFLAGS"}
    p = subprocess.run(["make", "-s", "-C", ROOT, "install", f"DESTDIR={dest}", "PREFIX=/usr",
                        f"OUT={os.path.relpath(OUT, ROOT)}"], capture_output=True, text=True, timeout=1200, env=env)
    assert p.returncode == 0, p.stdout + p.stderr
    os.mkdir(work)
    if os.geteuid() == 0:
        shutil.chown(work, "nobody", "nogroup")
    sanitizers(top)
    mode = stat.S_IMODE(os.stat(ROOT).st_mode)
    if os.geteuid() == 0:
        os.chmod(ROOT, 0o700)  # root's own: nobody cannot enter it
    try:
        yield dest, work
    finally:
        if os.geteuid() == 0:
            os.chmod(ROOT, mode)
        shutil.rmtree(top)


SAN_ENV = []  # a SAN=1 build's sanitizer options, their suppressions copied out of the tree


def sanitizers(top):
    SAN_ENV.clear()
    for name in ("ASAN_OPTIONS", "LSAN_OPTIONS", "UBSAN_OPTIONS"):
        opts = []
        for o in filter(None, os.environ.get(name, "").split(":")):
            if o.startswith("suppressions="):
                copy = os.path.join(top, name + ".supp")
                shutil.copy(o.split("=", 1)[1], copy)
                os.chmod(copy, 0o644)
                o = "suppressions=" + copy
            opts.append(o)
        if opts:
            SAN_ENV.append(f"{name}={':'.join(opts)}")


def outside(inst, *cmd, timeout=600):
    """cmd in the working directory as an unprivileged user, the checkout out of its reach."""
    dest, work = inst
    env = ["env", "-i", "PATH=/usr/bin:/bin", f"HOME={work}", "LANG=C.UTF-8", "TERM=dumb"] + SAN_ENV
    if os.geteuid() == 0:
        run = ["setpriv", "--reuid=nobody", "--regid=nogroup", "--clear-groups", "--"] + env + \
            ["sh", "-c", 'cd "$0" && exec "$@"', work]
    else:
        hide = [ROOT] + ([VENV] if not VENV.startswith(ROOT + "/") else [])
        mounts = " && ".join(f"mount -t tmpfs -o size=1m tmpfs '{d}'" for d in hide)
        run = ["unshare", "--user", "--map-root-user", "--mount", "--propagation", "private",
               "sh", "-c", f'{mounts} && cd "{work}" && exec "$@"', "sh"] + env
    return subprocess.run(run + list(cmd), capture_output=True, text=True, timeout=timeout)


def ok(p):
    assert p.returncode == 0, f"exit {p.returncode}\nstdout:\n{p.stdout[-3000:]}\nstderr:\n{p.stderr[-3000:]}"
    return p


def is_png(path):
    with open(path, "rb") as f:
        return f.read(8) == PNG


def test_installed_tree_out_of_reach(inst):
    p = outside(inst, "sh", "-c", f"id -u; ls -A '{ROOT}' | wc -l; test -e '{os.path.join(ROOT, 'Makefile')}'")
    assert p.returncode == 1, p.stdout + p.stderr  # test -e fails: the checkout is hidden
    uid, entries = p.stdout.split()
    assert entries == "0"
    assert (uid != "0") if os.geteuid() == 0 else (uid == "0")  # nobody; or the user's own, mapped


def test_installed_files_are_the_list(inst):
    dest, _ = inst
    listed = subprocess.run(["pkg/install.sh", "list", "pkg/install.list"], cwd=ROOT, capture_output=True, text=True,
                            check=True, env=dict(os.environ, PREFIX="/usr")).stdout.split()
    found = sorted("/" + os.path.relpath(os.path.join(d, f), dest) for d, _, fs in os.walk(dest) for f in fs)
    assert sorted(listed) == found
    assert len(found) == len(set(listed))
    mode = stat.S_IMODE(os.stat(os.path.join(dest, "usr/bin/dexmond")).st_mode)
    assert mode == 0o755


def test_installed_version(inst):
    dest, _ = inst
    v = changelog_version()
    for prog in ("dexmon", "dexmond"):
        p = ok(outside(inst, os.path.join(dest, "usr/bin", prog), "--version"))
        assert p.stdout.splitlines() == [f"{prog} {v}", f"default configuration: {dest}/etc/dexmon/dexmon.yaml"]


def test_installed_eval(inst):
    dest, _ = inst
    args = ["eval", "--q", "0,30,-30,0,45,0", "--pressure-mpa", "110"]
    ok(outside(inst, os.path.join(dest, "usr/bin/dexmon"), *args))
    got = json.loads(ok(outside(inst, os.path.join(dest, "usr/bin/dexmon"), *args, "--json")).stdout)
    tree = json.loads(ok(subprocess.run([TREE_DEXMON, *args, "--json"], capture_output=True, text=True,
                                        timeout=60)).stdout)
    assert got["input"].pop("config") == f"{dest}/etc/dexmon/dexmon.yaml"
    assert got["input"].pop("urdf") == f"{dest}/etc/dexmon/deepsea_arm.urdf"
    tree["input"].pop("config"), tree["input"].pop("urdf")
    assert got == tree


def test_installed_config(inst):
    dest, _ = inst
    dexmon = os.path.join(dest, "usr/bin/dexmon")
    p = ok(outside(inst, dexmon, "config", "--check", f"{dest}/etc/dexmon/dexmon.yaml"))
    assert p.stdout == f"{dest}/etc/dexmon/dexmon.yaml: ok (URDF {dest}/etc/dexmon/deepsea_arm.urdf)\n"
    got = json.loads(ok(outside(inst, dexmon, "config", "--describe", "--json")).stdout)
    tree = json.loads(ok(subprocess.run([TREE_DEXMON, "config", "--describe", "--json"], capture_output=True,
                                        text=True, timeout=60)).stdout)
    assert len(got) > 50 and got == tree


def test_installed_keygen(inst):
    dest, work = inst
    p = ok(outside(inst, os.path.join(dest, "usr/bin/dexmon"), "keygen", "op1", "--out", "op1.key"))
    key = os.path.join(work, "op1.key")
    assert stat.S_IMODE(os.stat(key).st_mode) == 0o600, p.stdout
    name, hexkey = open(key).read().split()
    assert name == "op1" and re.fullmatch(r"[0-9a-f]{64}", hexkey)


def test_installed_study(inst):
    dest, work = inst
    p = ok(outside(inst, os.path.join(dest, "usr/bin/dexmon"), "study", "--out", "s"))
    s = os.path.join(work, "s")
    for f in ("study.csv", "viscosity_sweep.csv", "ellipsoids.json", "table2.csv", "ranking.csv", "summary.json"):
        assert os.path.getsize(os.path.join(s, f)) > 0, f
    for f in ("fig8_imean_vs_pressure.png", "fig8_imean_vs_depth.png", "fig6_imean_vs_viscosity.png",
              "fig5_ellipsoids.png"):
        assert is_png(os.path.join(s, f)), f
    paper = f"{dest}/usr/bin/../share/dexmon/table2_dexterity_vs_depth.csv"
    assert f"Table 2 (Bai et al. 2022) against dexmon, posture q_typ, at rest ({paper}):" in p.stdout
    rows = open(os.path.join(s, "table2.csv")).read().splitlines()
    assert len(rows) > 3 and rows[0].startswith("depth_m,")


def test_installed_calibrate(inst, tmp_path):
    dest, work = inst
    log = os.path.join(dest, "usr/share/dexmon/recordings/oil_nominal.log.gz")
    p = ok(outside(inst, os.path.join(dest, "usr/bin/dexmon"), "calibrate", log, "--out", "c"))
    assert "wrote c/calibration.yaml" in p.stdout
    assert is_png(os.path.join(work, "c", "calibration.png"))
    ok(subprocess.run([TREE_DEXMON, "calibrate", os.path.join(ROOT, "tests/data/oil_nominal.log.gz"), "--out",
                       str(tmp_path), "--no-plot"], capture_output=True, text=True, timeout=600))
    body = [line for line in open(os.path.join(work, "c", "calibration.yaml")) if not line.startswith("#")]
    assert len(body) >= 3 and body == [line for line in open(tmp_path / "calibration.yaml") if line[0] != "#"]


def test_installed_replay_report_alarms(inst):
    dest, work = inst
    log = os.path.join(dest, "usr/share/dexmon/recordings/tank_hydraulic_22.log.gz")
    p = ok(outside(inst, os.path.join(dest, "usr/bin/dexmond"), "--replay", log, "--fast", "--exit-at-end",
                   "--record", "r.lcmlog", "--lcm-url", "memq://", "--journal", "j.sqlite"))
    assert f"config {dest}/etc/dexmon/dexmon.yaml" in p.stderr
    evaluations = re.search(r"stopped at the end of the replay: \d+ frames, \d+ sample sets \(\d+ partial\), (\d+) "
                            r"evaluations", p.stderr).group(1)
    assert os.path.getsize(os.path.join(work, "r.lcmlog")) > 1000000
    r = ok(outside(inst, os.path.join(dest, "usr/bin/dexmon"), "report", "r.lcmlog", "-o", "rep"))
    assert r.stdout.splitlines()[-1] == "rep/report.html"
    text = re.sub(r"\s+", " ", re.sub(r"<[^>]+>", " ", open(os.path.join(work, "rep", "report.html")).read()))
    assert f"DEXTERITY sets {evaluations} valid {evaluations}" in text  # every evaluation dexmond published
    plateaus = text[text.index("I_mean per pressure plateau"):]
    paper = [float(line.split(",")[2]) for line in open(f"{dest}/usr/share/dexmon/table2_dexterity_vs_depth.csv")
             if ",yes," in line]  # the installed Table 2, with oil
    found = [float(m.group(1)) for m in re.finditer(r" hydraulic_22 [\d.]+ s [\d.]+ m [\d.]+ \S+ (\S+) ", plateaus)]
    assert len(paper) == 4 and found == paper
    a = ok(outside(inst, os.path.join(dest, "usr/bin/dexmon"), "alarms", "report", "--journal", "j.sqlite",
                   "--out", "a"))
    assert "wrote a/alarm_rate.png" in a.stdout
    assert is_png(os.path.join(work, "a", "alarm_rate.png"))
    rep = json.load(open(os.path.join(work, "a", "report.json")))
    assert rep["activations"] > 0


@pytest.mark.parametrize("page,section", [("dexmond", "8"), ("dexmon", "1"), ("dexmon.yaml", "5")])
def test_installed_man(inst, page, section):
    dest, _ = inst
    man = ["env", f"MANPATH={dest}/usr/share/man", "MANWIDTH=100", "man"]
    p = ok(outside(inst, *man, "--warnings", "-P", "cat", page))
    assert p.stderr == ""  # groff warns of nothing
    title = page.upper() + f"({section})"
    assert p.stdout.split()[0] == title and p.stdout.rstrip().endswith(title)
    assert "NAME" in p.stdout and "@" not in p.stdout.replace("@example", "")
    if page != "dexmon.yaml":
        assert f"dexmon {changelog_version()}" in p.stdout.splitlines()[-1]
        assert "/etc/dexmon/dexmon.yaml" in p.stdout


def test_installed_completion(inst):
    dest, _ = inst
    comp = f"{dest}/usr/share/bash-completion/completions"
    assert open(f"{comp}/dexmon").read() == open(f"{comp}/dexmond").read()
    script = f"""source {comp}/dexmon
t() {{ COMP_WORDS=("$@"); COMP_CWORD=$((${{#COMP_WORDS[@]}} - 1)); _dexmon; echo "${{COMPREPLY[*]}}"; }}
t dexmon ""; t dexmon ca; t dexmon eval --pressure; t dexmon alarms h; t dexmond --rep
t dexmond --replay {dest}/usr/share/dexmon/recordings/tank
"""
    p = ok(outside(inst, "env", f"PATH={dest}/usr/bin:/usr/bin:/bin", "bash", "-c", script))
    subcommands = [line.split()[0] for line in ok(outside(inst, f"{dest}/usr/bin/dexmon", "--help")).stdout
                   .splitlines() if line.startswith("  ")]
    assert len(subcommands) >= 7
    assert p.stdout.splitlines() == [" ".join(subcommands), "calibrate", "--pressure-mpa", "history", "--replay",
                                     f"{dest}/usr/share/dexmon/recordings/tank_hydraulic_22.log.gz"]
