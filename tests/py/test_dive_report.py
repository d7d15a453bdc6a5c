"""dexmon report (host/app/report.cpp, tools/dive_report.py): the page of the bundled tank
recording, made with Debian's /usr/bin/python3 (no `lcm` module) and rendered by headless
Chromium, shows every figure (found by their data-figure attributes, with a plot inside) and
no test hook; the dive's UTC date and time and duration are the simulator's; a log without
some channels leaves exactly those parts out; $DEXMON_SHARE is where the script, types and
table are found, and without the .lcm layouts lcm-gen's decoder gives the same page; progress
goes to stderr when it is a terminal; a record cut at random byte offsets, or with a
broken event header, is reported up to there with a warning naming the offset LCM's own reader
(lcm.EventLog.tell) gives for that event (exit 0), or exits 2 naming it with --strict; the gaps
of a record are its simulated SYNC losses and are drawn STALE; the paper's Table 2 appears
only for a tank run or on request; errors are one line; peak memory does not grow with the
record's length; a log written by lcm-logger makes the same report."""
import base64
import html as htmlmod
import io
import json
import os
import pty
import random
import re
import shutil
import subprocess

import lcm
import numpy as np
import pytest
from PIL import Image

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OUT = os.environ.get("OUT", "build/default")
DEXMOND = os.path.join(ROOT, OUT, "bin", "dexmond")
DEXMON = os.path.join(ROOT, OUT, "bin", "dexmon")
SIM = os.path.join(ROOT, OUT, "bin", "dexmon-sim")
DATA = os.path.join(ROOT, "tests", "data")
LOG = os.path.join(DATA, "tank_hydraulic_22.log.gz")
EPOCH_S = 1765000000  # dexmon-sim's log time of its t = 0 (firmware/sim/README.md)
FIGURES = {"imean_time", "imean_depth", "viscosity", "torque", "alarms", "bus"}
STALE_RGB = (0x9a, 0x9a, 0x9a)  # report_figures.STALE
SYS_PYTHON = "/usr/bin/python3"

CHROMIUM = ["chromium", "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
            "--disable-background-networking", "--disable-component-update", "--disable-sync", "--hide-scrollbars"]
# Appended to a copy of the page: the boxes of its figures, for --dump-dom.
PROBE = """<script>
const figs = [...document.querySelectorAll('[data-figure]')].map(f => {
  const img = f.querySelector('img'), r = img.getBoundingClientRect();
  return {fig: f.dataset.figure, id: f.id, x: r.left + scrollX, y: r.top + scrollY, w: r.width, h: r.height};
});
const pre = document.createElement('pre');
pre.id = 'probe';
pre.textContent = JSON.stringify({figs: figs, height: document.documentElement.scrollHeight});
document.body.appendChild(pre);
</script>"""


def record(src, path, head=None):
    """dexmond's record of a candump log (the first `head` lines only, if given)."""
    cmd = f"{DEXMOND} --replay {'-' if head else src} --fast --exit-at-end --lcm-url memq:// --record {path}"
    if head:
        cmd = f"zcat {src} | head -n {head} | {cmd}"
    p = subprocess.run(["bash", "-c", cmd], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    return path


@pytest.fixture(scope="module")
def tank_log(tmp_path_factory):
    return record(LOG, tmp_path_factory.mktemp("tank") / "tank.lcmlog")


@pytest.fixture(scope="module")
def short_log(tmp_path_factory):
    return record(LOG, tmp_path_factory.mktemp("short") / "short.lcmlog", head=20000)


@pytest.fixture(scope="module")
def faults_log(tmp_path_factory):
    return record(os.path.join(DATA, "faults.log.gz"), tmp_path_factory.mktemp("faults") / "faults.lcmlog")


def system_env():
    """The environment without the build's PYTHONPATH: the report finds its types itself."""
    return {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "DEXMON_PYTHON", "DEXMON_SHARE")}


def report(log, out, *extra, python=None, env=None):
    cmd = [DEXMON, "report", str(log), "-o", str(out), *extra] + (["--python", python] if python else [])
    return subprocess.run(cmd, capture_output=True, text=True, timeout=600, env=dict(system_env(), **(env or {})))


def events(log):
    """(offset, channel) of every event, from LCM's reader."""
    ev, out = lcm.EventLog(str(log), "r"), []
    while True:
        off = ev.tell()
        e = ev.read_next_event()
        if e is None:
            return out
        out.append((off, e.channel))


def figure_boxes(html, tmp_path):
    probe = tmp_path / "probe.html"
    probe.write_text(html.read_text().replace("</body>", PROBE + "</body>"))
    p = subprocess.run(CHROMIUM + [f"--user-data-dir={tmp_path / 'profile'}", "--window-size=1150,1000",
                                   "--dump-dom", f"file://{probe}"], capture_output=True, text=True, timeout=120)
    m = re.search(r'<pre id="probe">(.*?)</pre>', p.stdout, re.S)
    assert p.returncode == 0 and m, p.stderr
    return json.loads(htmlmod.unescape(m.group(1)))


def screenshot(html, tmp_path, height):
    png = tmp_path / "shot.png"
    p = subprocess.run(CHROMIUM + [f"--user-data-dir={tmp_path / 'profile'}", f"--window-size=1150,{height}",
                                   f"--screenshot={png}", f"file://{html}"], capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 0 and png.exists(), p.stderr
    return np.asarray(Image.open(png).convert("RGB")).astype(int)


def figure_png(text, fid):
    m = re.search(rf'data-figure="{fid}"><img[^>]* src="data:image/png;base64,([^"]+)"', text)
    assert m, fid
    return np.asarray(Image.open(io.BytesIO(base64.b64decode(m.group(1)))).convert("RGB")).astype(int)


def stale_columns(img):
    """Pixel columns of a figure covered by the STALE veil over 100 px or more."""
    return int(((img == STALE_RGB).all(axis=2).sum(axis=0) >= 100).sum())


def one_line_error(p, code, *words):
    assert p.returncode == code, (p.returncode, p.stderr)
    assert p.stderr.count("\n") == 1 and p.stderr.startswith("dexmon report: "), p.stderr
    assert "Traceback" not in p.stderr
    for w in words:
        assert w in p.stderr, (w, p.stderr)


# Chromium and the page's pixels; the C++ of `dexmon report` on the same log runs under SAN=1 in
# the tests below.
@pytest.mark.no_san
def test_dive_report_tank_in_chromium_with_system_python(tank_log, tmp_path):
    no_lcm = subprocess.run([SYS_PYTHON, "-c", "import lcm"], capture_output=True, env=system_env())
    assert no_lcm.returncode != 0, "Debian's python3 is meant to run the report without the lcm module"
    p = report(tank_log, tmp_path / "rep", python=SYS_PYTHON)
    assert p.returncode == 0 and p.stderr == "", p.stderr
    html = tmp_path / "rep" / "report.html"
    assert p.stdout.strip() == str(html)
    text = html.read_text()
    assert "src=\"http" not in text and "<script" not in text  # self-contained
    # No test hook in what a person sees: no frame around a figure, no inline style.
    assert not re.search(r"(figure|img)[^{}]*\{[^}]*(border|outline)", text) and " style=" not in text
    # The simulator's clock: t = 0 at EPOCH_S; the first set 2 ms in, the last at 126 s.
    assert "Recorded 2025-12-06 05:46:40 to 05:48:45 UTC (2 min 06 s)" in text
    assert "<td>operational</td>" in text and "<td>error active (normal)</td>" in text
    probe = figure_boxes(html, tmp_path)
    assert {f["fig"] for f in probe["figs"]} == FIGURES and all(f["id"] == "fig-" + f["fig"] for f in probe["figs"])
    img = screenshot(html, tmp_path, probe["height"])
    for f in probe["figs"]:
        x, y, w, h = (int(round(f[k])) for k in ("x", "y", "w", "h"))
        fig = figure_png(text, f["fig"])
        assert (h, w) == fig.shape[:2] and w > 300 and h > 150, f
        assert float((fig.min(axis=2) < 250).mean()) > 0.03, f  # a plot in it, not an empty image
        shown = img[y:y + h, x:x + w]
        assert shown.shape == fig.shape and float(np.abs(shown - fig).mean()) < 3, f  # on the page, where it says
    # The plateau table: the four plateaus of the recording, the paper's values beside them.
    for paper in ("0.48", "0.4", "0.27", "0.11"):
        assert f"<td>{paper}</td>" in text
    assert stale_columns(figure_png(text, "imean_time")) == 0  # no gap in it


def filtered(src, dst, drop):
    out = lcm.EventLog(str(dst), "w", overwrite=True)
    for e in lcm.EventLog(str(src), "r"):
        if not any(e.channel.endswith(s) for s in drop):
            out.write_event(e.timestamp, e.channel, e.data)
    out.close()


@pytest.mark.parametrize("drop,gone,kept", [
    (("ALARM", "ACTUATOR"), {"alarms"}, {"imean_time", "imean_depth", "viscosity", "torque", "bus"}),
    (("STATUS", "JOINT_STATE"), {"bus"}, {"imean_time", "imean_depth", "viscosity", "torque", "alarms"}),
    (("DEXTERITY",), {"imean_time", "imean_depth", "viscosity", "torque"}, {"alarms", "bus"}),
])
def test_dive_report_missing_channels(tank_log, tmp_path, drop, gone, kept):
    log = tmp_path / "part.lcmlog"
    filtered(tank_log, log, drop)
    p = report(log, tmp_path / "rep")
    assert p.returncode == 0, p.stderr
    text = (tmp_path / "rep" / "report.html").read_text()
    for fid in gone:
        assert f'data-figure="{fid}"' not in text
    for fid in kept:
        assert f'data-figure="{fid}"' in text
    for s in drop:
        assert "…" + s in text, s


def test_dive_report_share_dir_and_lcm_gen_decoder(short_log, tmp_path):
    """DEXMON_SHARE names where the script, the types and the table are; without the .lcm
    layouts there every message goes through lcm-gen's decoder: the same page."""
    share = tmp_path / "share"
    shutil.copytree(os.path.join(ROOT, "tools"), share, ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy(os.path.join(ROOT, "host", "config", "table2_dexterity_vs_depth.csv"), share)
    shutil.copytree(os.path.join(ROOT, "build", "lcm", "python"), share / "python",
                    ignore=shutil.ignore_patterns("*.lcm", "__pycache__"))
    fast = report(short_log, tmp_path / "fast")
    slow = report(short_log, tmp_path / "slow", env={"DEXMON_SHARE": str(share)})
    assert fast.returncode == 0 and slow.returncode == 0, (fast.stderr, slow.stderr)
    assert (tmp_path / "fast" / "report.html").read_bytes() == (tmp_path / "slow" / "report.html").read_bytes()
    (share / "dive_report.py").unlink()
    one_line_error(report(short_log, tmp_path / "none", env={"DEXMON_SHARE": str(share)}), 1,
                   "dive_report.py not found")


def test_dive_report_progress_on_a_terminal(short_log, tmp_path):
    """stderr a terminal (a pty): a progress line rewritten in place, cleared at the end;
    not a terminal: nothing (the tank test)."""
    master, slave = pty.openpty()
    p = subprocess.Popen([DEXMON, "report", str(short_log), "-o", str(tmp_path / "rep")], stdout=subprocess.PIPE,
                         stderr=slave, env=system_env())
    os.close(slave)
    tty = b""
    while True:
        try:
            chunk = os.read(master, 4096)
        except OSError:  # EIO: the last writer closed it
            break
        if not chunk:
            break
        tty += chunk
    os.close(master)
    assert p.wait(timeout=600) == 0 and p.stdout.read().strip().endswith(b"report.html")
    p.stdout.close()
    size_mb = os.path.getsize(short_log) / 1e6
    lines = tty.split(b"\r")
    assert re.search(rb"dexmon report: .*short\.lcmlog: \d+ of %d MB read \(\d+ %%\)" % round(size_mb), tty), tty
    assert b"drawing the figures" in tty and lines[-1] == b"\x1b[K", lines[-3:]


def dexterity_count(text):
    m = re.search(r"(\d+) DEXMON_DEXTERITY", text)
    return int(m.group(1)) if m else 0


def test_dive_report_cut_at_random_bytes(short_log, tmp_path):
    """A recorder killed mid-write: the record cut at seeded random byte offsets."""
    ev = events(short_log)
    data = open(short_log, "rb").read()
    starts = [o for o, _ in ev]
    rng = random.Random(24)
    for cut in sorted(rng.sample(range(1, len(data)), 6)):
        k = max(i for i, o in enumerate(starts) if o <= cut)
        if starts[k] == cut:
            continue  # an event boundary: a whole log
        log = tmp_path / f"cut{cut}.lcmlog"
        log.write_bytes(data[:cut])
        p = report(log, tmp_path / f"rep{cut}")
        assert p.returncode == 0, (cut, p.stderr)
        assert p.stderr.count("\n") == 1 and p.stderr.startswith("dexmon report: warning: "), p.stderr
        assert f"event #{k + 1} at byte {starts[k]}: truncated" in p.stderr, (cut, p.stderr)
        text = (tmp_path / f"rep{cut}" / "report.html").read_text()
        assert dexterity_count(text) == sum(c.endswith("DEXTERITY") for _, c in ev[:k]), cut
        assert f"event #{k + 1} at byte {starts[k]}" in text
        p = report(log, tmp_path / f"strict{cut}", "--strict")
        one_line_error(p, 2, f"event #{k + 1} at byte {starts[k]}: truncated", "--strict")
        assert not (tmp_path / f"strict{cut}" / "report.html").exists()


@pytest.mark.parametrize("event,patch,at,what", [
    (7, b"\x00\x00\x00\x00", 0, "no LCM sync word"),    # its sync word overwritten
    (300, b"\x00\x00\x00\x00", 20, "bad channel length"),  # channel length 0
    (301, b"\x00\x00\x10\x00", 20, "bad channel length"),  # channel length 4096
])
def test_dive_report_broken_framing(short_log, tmp_path, event, patch, at, what):
    ev = events(short_log)
    off = ev[event][0]
    data = bytearray(open(short_log, "rb").read())
    data[off + at:off + at + len(patch)] = patch
    log = tmp_path / "bad.lcmlog"
    log.write_bytes(bytes(data))
    p = report(log, tmp_path / "rep")
    assert p.returncode == 0 and f"warning: {log}: event #{event + 1} at byte {off}: {what}" in p.stderr, p.stderr
    assert dexterity_count((tmp_path / "rep" / "report.html").read_text()) == \
        sum(c.endswith("DEXTERITY") for _, c in ev[:event])
    one_line_error(report(log, tmp_path / "strict", "--strict"), 2, f"event #{event + 1} at byte {off}: {what}")


def expected_sync_gaps():
    """(start, end) in us of each SYNC loss of tests/data/faults.expected."""
    out = []
    for line in open(os.path.join(DATA, "faults.expected")):
        if line.startswith("sync_missing"):
            f = dict(kv.split("=") for kv in line.split()[1:] if "=" in kv)
            t = float(f["t_s"])
            out.append(((EPOCH_S + t) * 1e6, (EPOCH_S + t + float(f["duration_s"])) * 1e6))
    return out


def gap_rows(text):
    """(from, to) of the gap table's rows, as us of the record's day."""
    i = text.index("Gaps in the record")
    rows = re.findall(r'<tr class="stale"><td>(\d\d):(\d\d):([\d.]+)</td><td>(\d\d):(\d\d):([\d.]+)</td>', text[i:])
    day = (EPOCH_S // 86400) * 86400

    def us(h, m, s):
        return (day + int(h) * 3600 + int(m) * 60 + float(s)) * 1e6

    return [(us(*r[:3]), us(*r[3:])) for r in rows]


def test_dive_report_gaps_are_the_sync_losses_and_stale(faults_log, tmp_path):
    p = report(faults_log, tmp_path / "rep")
    assert p.returncode == 0, p.stderr
    text = (tmp_path / "rep" / "report.html").read_text()
    got, want = gap_rows(text), expected_sync_gaps()
    assert len(got) == len(want) == 2, (got, want)
    for (a, b), (wa, wb) in zip(got, want):
        # From the last set before the first missing SYNC to the first set after the last one.
        assert wa - 2000 - 1 <= a <= wa + 1 and wb - 1 <= b <= wb + 2000 + 1, ((a, b), (wa, wb))
    assert stale_columns(figure_png(text, "imean_time")) >= 10  # the STALE veil over the 2-s loss
    # 45 MPa only: no tank run, so no Table 2 unless asked for.
    assert "paper Table 2" not in text and "no tank run" in text
    p = report(faults_log, tmp_path / "asked", "--paper-table")
    assert p.returncode == 0, p.stderr
    assert "paper Table 2 (m)" in (tmp_path / "asked" / "report.html").read_text()


def peak_rss_kb(cmd, tmp_path):
    """Peak RSS of cmd and the children it waited for (python, its dexmon evals), by GNU time:
    a child forked from pytest itself would count pytest's own pages (Linux keeps the highest
    RSS across exec)."""
    out = tmp_path / "rss.txt"
    p = subprocess.run(["/usr/bin/time", "-f", "%M", "-o", str(out), *cmd], capture_output=True, text=True,
                       env=system_env(), timeout=600)
    assert p.returncode == 0, p.stderr
    return int(out.read_text().split()[-1])


def test_dive_report_memory_does_not_grow_with_the_record(tmp_path):
    """The tank program for 40 s and for 160 s (4x; held at 115 MPa after 126 s): peak RSS of
    the whole report (dexmon, python, its dexmon evals)."""
    rss = []
    for dur in (40, 160):
        can = tmp_path / f"tank{dur}.log"
        p = subprocess.run([SIM, os.path.join(DATA, "tank_hydraulic_22.scenario"), "--log", str(can), "--duration",
                            str(dur), "--quiet"], capture_output=True, text=True, timeout=600)
        assert p.returncode == 0, p.stderr
        log = record(can, tmp_path / f"tank{dur}.lcmlog")
        rss.append(peak_rss_kb([DEXMON, "report", str(log), "-o", str(tmp_path / f"rep{dur}"), "--python",
                                SYS_PYTHON], tmp_path))
    assert max(rss) < 300 * 1024, rss
    assert rss[1] - rss[0] < 30 * 1024, rss  # 30 MB: the margin the measurements leave


@pytest.mark.parametrize("case,code,words", [
    ("out_under_file", 1, ["cannot create", "Not a directory"]),
    ("log_is_dir", 2, ["Is a directory"]),
    ("missing", 2, ["No such file or directory"]),
    ("empty", 2, ["no events"]),
    ("candump_gz", 2, ["gzip-compressed candump log", "dexmond --replay"]),
    ("candump", 2, ["a candump log (text)"]),
    ("yaml", 2, ["text, not an LCM event log"]),
])
def test_dive_report_errors_are_one_line(short_log, tmp_path, case, code, words):
    (tmp_path / "file").write_text("x")
    (tmp_path / "empty.lcmlog").write_bytes(b"")
    head = subprocess.run(f"zcat {LOG} | head -n 50", shell=True, capture_output=True).stdout
    (tmp_path / "dump.log").write_bytes(head)
    log, out = {"out_under_file": (short_log, tmp_path / "file" / "rep"), "log_is_dir": (tmp_path, None),
                "missing": (tmp_path / "none.lcmlog", None), "empty": (tmp_path / "empty.lcmlog", None),
                "candump_gz": (LOG, None), "candump": (tmp_path / "dump.log", None),
                "yaml": (os.path.join(ROOT, "host", "config", "deepsea_arm.yaml"), None)}[case]
    one_line_error(report(log, out or tmp_path / "rep"), code, *words)


def test_dive_report_bad_arguments(tmp_path):
    for args in ([], ["--out"], ["a", "b"], ["a", "--paper-table", "x.csv"]):
        p = subprocess.run([DEXMON, "report", *args], capture_output=True, text=True)
        one_line_error(p, 2)


def test_dive_report_lcm_logger(tmp_path):
    """lcm-logger on a private udpm port records a short replay (head of the tank log at real
    pace): its log makes a report with the parts of the channels it holds."""
    url = "udpm://239.255.76.67:7694?ttl=0"
    log = tmp_path / "logger.lcmlog"
    logger = subprocess.Popen(["lcm-logger", f"--lcm-url={url}", str(log)], stdout=subprocess.DEVNULL,
                              stderr=subprocess.PIPE)
    try:
        # Ready once it has recorded a probe: publish one until the log holds it.
        lc = lcm.LCM(url)
        for _ in range(600):
            lc.publish("PROBE", b"x")
            try:
                if any(e.channel == "PROBE" for e in lcm.EventLog(str(log), "r")):
                    break
            except (IOError, ValueError):
                pass
            assert logger.poll() is None, logger.stderr.read()
            subprocess.run(["sleep", "0.05"])
        p = subprocess.run(["bash", "-c", f"zcat {LOG} | head -n 20000 | {DEXMOND} --replay - --exit-at-end "
                            f"--lcm-url '{url}'"], capture_output=True, text=True, timeout=300)
        assert p.returncode == 0, p.stderr
    finally:
        logger.terminate()
        logger.wait(timeout=10)
    r = report(log, tmp_path / "rep")
    assert r.returncode == 0, r.stderr
    text = (tmp_path / "rep" / "report.html").read_text()
    for fid in ("imean_time", "imean_depth", "viscosity", "torque", "bus"):
        assert f'data-figure="{fid}"' in text
