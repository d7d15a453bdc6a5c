"""Docs that run: every command in a ```sh block of README.md, host/README.md and
demo/README.md runs as written (bash -o pipefail), from the top of a copy of the tree, with
the build's programs first on PATH (what `make install` puts there), and exits 0. Where a block
shows a prompt (`$ COMMAND`), the lines under it are the command's output, compared with what
it prints. Every fenced block names its language, so a command cannot hide in an untyped one.

What cannot run here is excluded below, line by line, with the reason; a line excluded but no
longer in its README fails (the list is kept true). The commands run in a directory of their
own per README: symbolic links to the tree's files (and to the build's), its own HOME, its own
LCM multicast port, so whatever they write lands there. The placeholders the READMEs name
(dive.log, dive.blf, dive.lcmlog, journal.sqlite) are made there first, from the bundled tank
recording."""
import gzip
import itertools
import os
import re
import shutil
import subprocess
import time

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BUILD = os.path.join(ROOT, os.environ.get("BUILD", "build"))
OUT = os.path.join(ROOT, os.environ.get("OUT", "build/default"))
VENV_BIN = os.path.join(BUILD, "venv", "bin")
DOCS = ("README.md", "host/README.md", "demo/README.md")
TANK = os.path.join(ROOT, "tests", "data", "tank_hydraulic_22.log.gz")
DIVE_LINES = 40000  # dive.log: the tank recording's first ~6 s (the 1 m plateau, every node)
TIMEOUT_S = 240

# (README, the line as written): why it does not run here.
EXCLUDED = {
    ("README.md", "make spy"):
        "opens lcm-spy's window and runs until it is closed; lcm-spy with the plugins under Xvfb is "
        "tests/py/test_spy_plugins.py's",
    ("README.md", "dexmond --iface can0 --config host/config/deepsea_arm.yaml --lcm-url "
                  "'udpm://239.255.76.67:7667?ttl=0'"):
        "a real CAN interface (this kernel has none; tests/integration/ reads vcan0 in the VM)",
    ("host/README.md", "cat ~/.config/dexmon/operator.key >> /usr/local/etc/dexmon/keys/operators.keys"):
        "as root, into an installed package's keys file (tests/py/test_installed.py installs one)",
    ("host/README.md", "systemctl reload dexmond"): "systemd and the installed service",
    ("host/README.md", 'dexmon alarm shelve TORQUE_BOUND_EXHAUSTED 6 --for 2h --comment "known at depth" --wait 5'):
        "waits for the verdict of the installed dexmond that holds the key (the two lines above); "
        "verdicts of a live dexmond are tests/py/test_command_verdicts.py's",
    ("demo/README.md", "make demo"): "the CAN micro-VM and 126 s of real-time replay",
    ("demo/README.md", "make demo DEMO_SHORT=1"): "the CAN micro-VM",
    ("demo/README.md", "make demo DEMO_SPEED=4"): "the CAN micro-VM",
    ("demo/README.md", "DEMO_PLAIN=1 make demo"): "the CAN micro-VM and 126 s of real-time replay",
}

FENCE = re.compile(r"^\s*```(\S*)\s*$")


def blocks(doc):
    """[(line number, language, [lines])] of the fenced blocks of doc."""
    lines = open(os.path.join(ROOT, doc), encoding="utf-8").read().split("\n")
    out, i = [], 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if m:
            j = next(k for k in range(i + 1, len(lines)) if FENCE.match(lines[k]) and not FENCE.match(lines[k]).group(1))
            indent = len(lines[i]) - len(lines[i].lstrip())
            out.append((i + 1, m.group(1), [line[indent:] for line in lines[i + 1:j]]))
            i = j
        i += 1
    return out


def strip_comment(cmd):
    """The command without a trailing `  # comment` (two spaces or more before it)."""
    return re.sub(r"\s{2,}#.*$", "", cmd).rstrip()


def commands(doc):
    """[(line number, command, shown output or None)] of doc's sh blocks, in order."""
    out = []
    for start, lang, lines in blocks(doc):
        if lang != "sh":
            continue
        if any(line.startswith("$ ") for line in lines):  # a prompt: output lines follow
            for n, line in enumerate(lines):
                if line.startswith("$ "):
                    shown = list(itertools.takewhile(lambda s: not s.startswith("$ "), lines[n + 1:]))
                    out.append((start + 1 + n, strip_comment(line[2:]), shown))
        else:
            for n, line in enumerate(lines):
                if line.strip() and not line.lstrip().startswith("#"):
                    out.append((start + 1 + n, strip_comment(line), None))
    return out


def test_docs_run_every_block_names_its_language():
    untyped = [f"{doc}:{n}" for doc in DOCS for n, lang, _ in blocks(doc) if not lang]
    assert untyped == [], "fenced blocks without a language (sh, text, yaml, ...): " + ", ".join(untyped)


def test_docs_run_exclusions_are_in_the_readmes():
    written = {(doc, cmd) for doc in DOCS for _, cmd, _ in commands(doc)}
    assert sorted(set(EXCLUDED) - written) == []


def test_docs_run_make_spy_is_what_the_readme_says(tmp_path):
    """`make spy` opens a window (excluded above); the java line its comment gives is the one
    make runs (`make -n`)."""
    block = next(lines for _, lang, lines in blocks("README.md") if lang == "sh" and lines[0].startswith("make spy "))
    said = " ".join(line.split("#", 1)[1].strip().rstrip("\\").strip() for line in block)
    assert said.startswith("= ")
    work = workdir(tmp_path, tmp_path / "none")
    p = subprocess.run(["make", "-n", "spy"], cwd=work, env=env_for(work, 0), capture_output=True, text=True,
                       timeout=TIMEOUT_S)
    assert p.returncode == 0, p.stderr
    assert p.stdout.splitlines()[-1] == " ".join(said[2:].split())


@pytest.fixture(scope="module")
def placeholders(tmp_path_factory):
    """dive.log (candump), dive.blf (python-can's writer of it), dive.lcmlog and journal.sqlite
    (dexmond's record and journal of its replay)."""
    d = tmp_path_factory.mktemp("placeholders")
    with gzip.open(TANK, "rt") as src, open(d / "dive.log", "w") as dst:
        dst.writelines(itertools.islice(src, DIVE_LINES))
    subprocess.run([os.path.join(VENV_BIN, "python"), "-m", "can.logconvert", "dive.log", "dive.blf"], cwd=d,
                   check=True, capture_output=True, timeout=TIMEOUT_S)
    subprocess.run([os.path.join(OUT, "bin", "dexmond"), "--replay", "dive.log", "--fast", "--exit-at-end",
                    "--lcm-url", "memq://", "--record", "dive.lcmlog", "--journal", "journal.sqlite"], cwd=d, check=True, capture_output=True,
                   timeout=TIMEOUT_S)
    return d


def workdir(tmp, placeholders):
    """tmp made a copy of the tree: a link to each of its entries, build/ a directory of links
    to the build's (so build/alarms is written here), the placeholders, a HOME."""
    for name in os.listdir(ROOT):
        if name not in ("build", ".git"):
            os.symlink(os.path.join(ROOT, name), tmp / name)
    (tmp / "build").mkdir()
    for name in os.listdir(BUILD):
        os.symlink(os.path.join(BUILD, name), tmp / "build" / name)
    for name in os.listdir(placeholders) if placeholders.exists() else []:
        shutil.copy(placeholders / name, tmp / name)
    (tmp / "home").mkdir()
    return tmp


def env_for(tmp, port):
    # a user's shell: none of the suite's variables (make's, the build's, dexmon's own)
    drop = ("MAKEFLAGS", "MFLAGS", "MAKELEVEL", "OUT", "BUILD", "SAN")
    env = {k: v for k, v in os.environ.items() if not k.startswith("DEXMON_") and k not in drop}
    env.update(HOME=str(tmp / "home"), PATH=os.pathsep.join([os.path.join(OUT, "bin"), VENV_BIN, env["PATH"]]),
               LCM_DEFAULT_URL=f"udpm://239.255.76.67:{port}?ttl=0")
    return env


@pytest.mark.no_san  # the commands are as written: build/default/bin/dexmon, `make`, not the SAN tree
@pytest.mark.parametrize("doc", DOCS)
def test_docs_run_readme(doc, tmp_path, placeholders):
    port = 7960 + (os.getpid() * 3 + DOCS.index(doc)) % 30
    work, env = workdir(tmp_path, placeholders), env_for(tmp_path, port)
    ran, failed = [], []
    for n, cmd, shown in commands(doc):
        if (doc, cmd) in EXCLUDED:
            print(f"{doc}:{n}: excluded: {cmd}  ({EXCLUDED[(doc, cmd)]})")
            continue
        t0 = time.monotonic()
        p = subprocess.run(["bash", "-o", "pipefail", "-c", cmd], cwd=work, env=env, capture_output=True,
                           text=True, timeout=TIMEOUT_S, stdin=subprocess.DEVNULL)
        ran.append(cmd)
        print(f"{doc}:{n}: exit {p.returncode} after {time.monotonic() - t0:.1f} s: {cmd}")
        if p.returncode != 0:
            failed.append(f"{doc}:{n}: `{cmd}` exits {p.returncode}: {p.stderr.strip()[-800:]}")
        elif shown and p.stdout.splitlines() != shown:
            failed.append(f"{doc}:{n}: `{cmd}` prints\n{p.stdout}the README shows\n" + "\n".join(shown))
    assert failed == [], "\n".join(failed)
    assert ran or doc == "demo/README.md"
