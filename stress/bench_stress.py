#!/usr/bin/env python3
"""The rows `make bench` adds after bench/dexmon_bench (stress/README.md), and the one table:

1. dexterity evaluation vs Pinocchio's crba + jacobian + rnea: read from the table dexmon_bench
   wrote a moment ago in the same `make bench` (BENCH_DIR/bench.md);
2. replay throughput on the same recording excerpt (the first EXCERPT_S s of
   tests/data/tank_hydraulic_22.log.gz): `dexmond --replay --fast --exit-at-end` publishing on
   LCM udpm (loopback, ttl=0) vs stress/python_pipeline.py (python-can + cantools + pinocchio +
   numpy, checked first: its I_mean equals `dexmon eval` on the same inputs at the rest plateau)
   vs `python -m cantools decode` alone; frames/s from CPU time (user + sys: what the machine's
   load does not change) and from wall time;
3. frame-to-publish latency inside the CAN micro-VM (dexmond's STATUS latency_p50/p99_us:
   kernel rx timestamp -> lcm_publish returned) next to candump's (kernel rx timestamp -> its
   `candump -L` line read from a pipe), at the protocol's 500 Hz and at a light 100 Hz.

Writes BENCH_DIR/summary.md and summary.json, prints the table, and puts it between the
stress markers of bench/README.md. Exit 1 if the Python pipeline disagrees with dexmon eval
or a run fails; the goals are reported, not enforced."""
import argparse
import gzip
import json
import os
import re
import statistics
import subprocess
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import saturate  # noqa: E402
import stresslib as sl  # noqa: E402


def bench_rows(path):
    """dexmon_bench's table -> {'dexmon': (ns, ratio, instr), 'pin': (ns, 1, instr),
    'estimator': (ns, ratio, instr)}."""
    out = {}
    for line in open(path):
        cells = [c.strip().replace("**", "") for c in line.strip().strip("|").split("|")]
        if len(cells) < 7:
            continue
        key = "dexmon" if cells[0].startswith("dexmon full evaluation") else \
            "pin" if cells[0].startswith("Pinocchio crba + jacobian + rnea") else \
            "estimator" if cells[0].startswith("viscous-drag estimator per sample set") else None
        if key:
            instr = float(cells[5]) if re.match(r"^[\d.]+$", cells[5]) else None
            out[key] = (float(cells[1]), float(cells[3]), instr)
    if set(out) != {"dexmon", "pin", "estimator"}:
        raise ValueError(f"{path}: no 'dexmon full evaluation' / 'Pinocchio crba + jacobian + rnea' / "
                         "'viscous-drag estimator per sample set' rows")
    return out


def excerpt(src_gz, dst, seconds):
    """The first `seconds` of a candump log (plain text), ending before the first SYNC at or
    after that time (so every SYNC kept has its set); returns (frames, SYNC frames)."""
    n = syncs = 0
    t_end = None
    with gzip.open(src_gz, "rt") as f, open(dst, "w") as g:
        for line in f:
            t = float(line[1:line.index(")")])
            if t_end is None:
                t_end = t + seconds
            if t >= t_end and " 080#" in line:
                break
            g.write(line)
            n += 1
            syncs += " 080#" in line
    return n, syncs


def check_pipeline(dexmon, config, samples, t0_s, window):
    """The Python pipeline's I_mean at 5 sets of the rest window vs `dexmon eval` on the same
    (q, q̇, q̈, p); returns (max relative difference, median I_mean over the window)."""
    d = np.load(samples)
    t = d["t_s"] - t0_s
    idx = np.where((t >= window[0]) & (t <= window[1]))[0]
    if len(idx) < 5:
        raise ValueError(f"{samples}: fewer than 5 sets in {window} s")
    worst = 0.0
    f = lambda v: ",".join(repr(float(x)) for x in v)  # noqa: E731
    for k in idx[np.linspace(0, len(idx) - 1, 5).astype(int)]:
        out = subprocess.run([dexmon, "eval", "--json", "--config", config, "--q", f(np.degrees(d["q_rad"][k])),
                              "--qd", f(d["qd_rad_s"][k]), "--qdd", f(d["qdd_rad_s2"][k]),
                              "--pressure-mpa", repr(float(d["pressure_pa"][k]) / 1e6)],
                             check=True, capture_output=True, text=True).stdout
        want = json.loads(out)["i_mean_m"]
        worst = max(worst, abs(d["i_mean_m"][k] - want) / want)
    return worst, float(np.median(d["i_mean_m"][idx]))


def fmt_rate(x):
    return f"{x / 1e6:.2f} M" if x >= 1e6 else f"{x / 1e3:.1f} k" if x >= 1e3 else f"{x:.0f}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dexmond", required=True)
    ap.add_argument("--dexmon", required=True)
    ap.add_argument("--sim", required=True)
    ap.add_argument("--python", default=sys.executable)
    ap.add_argument("--bench-dir", default=os.path.join(sl.ROOT, "build/bench"))
    ap.add_argument("--stress-dir", default=os.path.join(sl.ROOT, "build/stress"),
                    help="where the VM runs' scenarios and configurations are written")
    ap.add_argument("--recording", default=os.path.join(sl.ROOT, "tests/data/tank_hydraulic_22.log.gz"))
    ap.add_argument("--excerpt-s", type=float, default=30.0)
    ap.add_argument("--repeat", type=int, default=5, help="dexmond replays (the median is kept)")
    ap.add_argument("--config", default=os.path.join(sl.ROOT, "host/config/deepsea_arm.yaml"))
    ap.add_argument("--lcm-url", default=os.environ.get("LCM_DEFAULT_URL", "udpm://239.255.76.67:7667?ttl=0"))
    ap.add_argument("--vm-runs", default="500:udpm,100:udpm", help="SYNC_HZ:LCM runs for the latency rows")
    ap.add_argument("--vm-duration-s", type=float, default=4.0)
    ap.add_argument("--no-vm", action="store_true")
    ap.add_argument("--readme", default=os.path.join(sl.ROOT, "bench/README.md"))
    a = ap.parse_args()
    for d in (a.bench_dir, a.stress_dir):
        os.makedirs(d, exist_ok=True)
    load0 = sl.loadavg()
    problems = []
    ev = bench_rows(os.path.join(a.bench_dir, "bench.md"))

    # --- replay throughput ------------------------------------------------------------------
    log = os.path.join(a.bench_dir, "excerpt.log")
    frames, syncs = excerpt(a.recording, log, a.excerpt_s)
    out_log = sl.tmpfs_path("dexmon_bench", a.bench_dir)
    medians = {}
    # the checked LCM URL (udpm: the live daemon's), then LCM's log-file provider on tmpfs (the
    # offline evaluation of a recording: no network stack)
    for url in (a.lcm_url, f"file://{out_log}?mode=w"):
        runs = []
        for _ in range(a.repeat):
            wall, cpu, _, err = sl.timed([a.dexmond, "--replay", log, "--fast", "--exit-at-end", "--config", a.config,
                                       "--lcm-url", url])
            got = sl.exit_counts(err) if "stopped at the end of the replay" in err else None
            if not got or got[0] != frames or got[3] != syncs:
                problems.append(f"dexmond replay: {got or err[-200:]} (want {frames} frames, {syncs} sets)")
            runs.append((cpu, wall))
            if os.path.exists(out_log):
                os.unlink(out_log)
        medians[url] = (statistics.median(c for c, _ in runs), statistics.median(w for _, w in runs))
    dx_cpu, dx_wall = medians[a.lcm_url]
    fl_cpu, fl_wall = medians[f"file://{out_log}?mode=w"]
    samples = os.path.join(a.bench_dir, "python_pipeline.npz")
    _, _, out, _ = sl.timed([a.python, os.path.join(sl.ROOT, "stress/python_pipeline.py"), log, "--config", a.config,
                          "--samples", samples])
    py = sl.parse_kv_line("pp " + out.strip().splitlines()[-1])[1]
    if py["frames"] != frames or py["sets"] != syncs:
        problems.append(f"python pipeline: {py['frames']} frames, {py['sets']} sets (want {frames}, {syncs})")
    # the first plateau's rest: 0.01 MPa at q_typ from 0 to 10.5 s (tests/data/README.md)
    t0 = float(open(log).readline()[1:18])
    rel, i_med = check_pipeline(a.dexmon, a.config, samples, t0, (2.0, 10.0))
    if rel > 1e-9:
        problems.append(f"python pipeline I_mean differs from dexmon eval by {rel:.2e} relative")
    with open(log) as f:
        wall_cd, cpu_cd, _, _ = sl.timed([a.python, "-m", "cantools", "decode", "--single-line",
                                       os.path.join(sl.ROOT, "firmware/protocol/dexmon.dbc")], stdin=f)
    sim_s = a.excerpt_s

    # --- latency in the VM ------------------------------------------------------------------
    lat = []
    if not a.no_vm:
        vruns, meta = [], []
        for spec in a.vm_runs.split(","):
            hz, lcm = spec.split(":")
            scn, cfg = saturate.make_inputs(a.stress_dir, int(hz), os.path.join(sl.ROOT, "stress/saturate.scenario"),
                                            a.config)
            n = saturate.count_frames(a.sim, scn, a.vm_duration_s, a.stress_dir)
            name = f"latency_{hz}_{lcm}"
            vruns.append((name, scn, cfg, a.vm_duration_s, saturate.LCM_URLS[lcm], n))
            meta.append((name, int(hz), lcm))
        rc, res, err = saturate.vm_bus_runs(vruns, 400, os.path.join(a.bench_dir, "latency.vm.log"))
        if rc != 0:
            problems.append(f"VM run exit {rc}: {err.strip()[-200:]}")
        for name, hz, lcm in meta:
            lat.append(saturate.summarize(name, hz, lcm, res[name]))

    # --- the table --------------------------------------------------------------------------
    dx_fps_cpu, dx_fps_wall = frames / dx_cpu, frames / dx_wall
    rows = [
        ("dexterity evaluation, ns/call (median; same inputs)", f"{ev['dexmon'][0]:.0f}",
         "Pinocchio crba + jacobian + rnea", f"{ev['pin'][0]:.0f}", f"{ev['dexmon'][0] / ev['pin'][0]:.2f}x time",
         "<= 1x: " + ("yes" if ev["dexmon"][0] <= ev["pin"][0] else "no")),
    ]
    if ev["dexmon"][2] and ev["pin"][2]:
        rows.append(("dexterity evaluation, instructions/call (callgrind)", f"{ev['dexmon'][2]:.0f}",
                     "Pinocchio crba + jacobian + rnea", f"{ev['pin'][2]:.0f}",
                     f"{ev['dexmon'][2] / ev['pin'][2]:.2f}x instructions", ""))
    est_ns, est_instr = ev["estimator"][0], ev["estimator"][2]
    est_label = "viscous-drag estimator per sample set, ns (median" + \
        (f"; {est_instr:.0f} instructions)" if est_instr else ")")
    est_ok = est_ns <= 0.1 * ev["dexmon"][0]
    rows.append((est_label, f"{est_ns:.0f}", "dexterity evaluation", f"{ev['dexmon'][0]:.0f}",
                 f"{100 * est_ns / ev['dexmon'][0]:.1f} %", "<= 10 %: " + ("yes" if est_ok else "no")))
    rows += [
        (f"replay throughput, frames/s of CPU time ({frames} frames, {syncs} sets)", fmt_rate(dx_fps_cpu),
         "Python pipeline (python-can + cantools + pinocchio + numpy)", fmt_rate(py["frames_per_s_cpu"]),
         f"{dx_fps_cpu / py['frames_per_s_cpu']:.0f}x faster", ""),
        ("replay throughput, frames/s of wall time", fmt_rate(dx_fps_wall), "Python pipeline",
         fmt_rate(py["frames_per_s_wall"]), f"{dx_fps_wall / py['frames_per_s_wall']:.0f}x faster", ""),
        ("replay throughput, frames/s of CPU time", fmt_rate(dx_fps_cpu), "`python -m cantools decode` alone",
         fmt_rate(frames / cpu_cd), f"{dx_fps_cpu / (frames / cpu_cd):.0f}x faster", ""),
        ("replay throughput, frames/s of wall time", fmt_rate(dx_fps_wall), "`python -m cantools decode` alone",
         fmt_rate(frames / wall_cd), f"{dx_fps_wall / (frames / wall_cd):.0f}x faster", ""),
        (f"offline replay, x real time ({sim_s:g} s recording, start-up included; CPU / wall), LCM udpm",
         f"{sim_s / dx_cpu:.0f} / {sim_s / dx_wall:.0f}",
         "Python pipeline", f"{sim_s / py['cpu_s']:.1f} / {sim_s / py['wall_s']:.1f}", "",
         ">= 1000x: " + ("yes" if sim_s / dx_wall >= 1000 else "no") + " (1-hour figures: `make soak`)"),
        (f"offline replay, x real time ({sim_s:g} s recording, start-up included; CPU / wall), LCM log file",
         f"{sim_s / fl_cpu:.0f} / {sim_s / fl_wall:.0f}",
         "Python pipeline", f"{sim_s / py['cpu_s']:.1f} / {sim_s / py['wall_s']:.1f}", "",
         ">= 1000x: " + ("yes" if sim_s / fl_wall >= 1000 else "no")),
    ]
    for r in lat:
        if "lat_p50_us" not in r or r["lat_p50_us"] is None:
            rows.append((f"latency in the VM, {r['sync_hz']} Hz SYNC", "no figures", "", "", "",
                         ", ".join(r["errors"]) or "no STATUS"))
            continue
        kept = "kept up" if r.get("ok_all") else (f"behind: {r['frames_total']}/{r['frames_sent']} frames, "
                                                  f"{r['partial']} partial sets, {r['kernel_drops']} kernel drops")
        for q in ("p50", "p99"):
            mine, theirs = r[f"lat_{q}_us"], r[f"candump_lat_{q}_us"]
            rows.append((f"frame-to-publish latency {q}, VM, {r['sync_hz']} Hz SYNC "
                         f"(sim reached {r['achieved_frames_per_s']} of {r['nominal_frames_per_s']} frames/s)",
                         saturate.us(mine), "candump -L rx-to-line", saturate.us(theirs),
                         f"{mine / theirs:.2f}x" if theirs else "-", kept if q == "p50" else ""))
    head = ["| figure | dexmon | reference | reference value | ratio | goal |", "|---|---:|---|---:|---:|---|"]
    table = "\n".join(head + ["| " + " | ".join(r) + " |" for r in rows])
    notes = [f"`make bench` summary ({time.strftime('%Y-%m-%d %H:%M')}), load average {load0:.2f} at start "
             f"(2 cores shared with builds: wall-time figures are inflated; CPU-time ones are the steady ones).",
             "", table, "",
             f"Python pipeline checked: its I_mean equals `dexmon eval` on the same inputs at 5 sets of the 0.01 MPa "
             f"rest (2-10 s) to {rel:.1e} relative; median I_mean there {i_med:.4f} m (doc/MODEL.md §7: 0.482 m). "
             f"dexmond: median of {a.repeat} replays (process CPU and wall time, start-up included), LCM "
             f"`{a.lcm_url}`; Python pipeline timed from its first frame read (imports excluded); cantools as a "
             f"process. Latency: dexmond's STATUS `latency_p50_us`/`latency_p99_us` (kernel rx timestamp -> "
             f"lcm_publish returned; median over the seconds frames arrived) vs `candump -d -L` piped into "
             f"`dxm_line_stamp` (kernel rx timestamp -> line read), same run, QEMU/TCG guest."]
    if problems:
        notes += ["", "Problems: " + "; ".join(problems)]
    text = "\n".join(notes) + "\n"
    print(text)
    open(os.path.join(a.bench_dir, "summary.md"), "w").write(text)
    json.dump(dict(eval=ev, frames=frames, syncs=syncs, dexmond_cpu_s=dx_cpu, dexmond_wall_s=dx_wall,
                   dexmond_runs=runs, python=py, python_check_rel=rel, python_i_mean_median=i_med,
                   cantools_cpu_s=cpu_cd, cantools_wall_s=wall_cd, latency=lat, loadavg_start=load0,
                   problems=problems), open(os.path.join(a.bench_dir, "summary.json"), "w"), indent=1)
    if a.readme:
        sl.update_readme_section(a.readme, "stress-bench", text)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
