#!/usr/bin/env python3
"""make soak: replay the simulated 1-hour tank run (stress/soak.scenario -> dexmon-sim log) as
fast as possible through `dexmond --replay LOG --fast --exit-at-end` under the dxm_probe
observer, and check that it keeps running without drift:

- heap allocations per frame after warm-up = 0 (probe counters at the STATUS of the end of the
  warm-up and at the last STATUS; every thread of the process is counted);
- RSS flat: VmRSS at every STATUS (in the probe) and every 0.25 s (from outside);
- counters: final STATUS frames_total == frames in the log (the simulator's count), each
  verdict OK, evaluations == sample sets == SYNC frames, one DEXTERITY per set, every cycle
  of the scenario the same number of evaluations;
- alarms: every state change predicted from the scenario alone (its pressure profile, the
  YAML thresholds, deadbands and delays, and `dexmon eval` at the rest posture), and none else.

Figures (wall and CPU time, frames/s, x real time, allocations/frame, RSS) are printed and
written to OUT_DIR/soak.json and soak.md. Exit 1 if a check fails (the speed goal is reported,
not enforced: it depends on the machine). usage: see --help."""
import argparse
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import stresslib as sl  # noqa: E402

Q_TYP_DEG = "0,30,-30,0,45,0"


def eval_json(dexmon, config, p_mpa):
    out = subprocess.run([dexmon, "eval", "--json", "--config", config, "--q", Q_TYP_DEG,
                          "--pressure-mpa", repr(p_mpa)], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


def quantities(d):
    """The alarm inputs at rest: {(code, instance): value}."""
    q = {(1, 1): d["i_mean_m"], (1, 2): d["i_mean_m"], (8, -1): d["input"]["pressure_mpa"]}
    for j, (a, b) in enumerate(zip(d["tau_mod_nm"], d["tau_mod_dry_nm"]), 1):
        q[(2, j)] = a / b if b else 0.0
    return q


def pressure_where(dexmon, config, key, level, lo=0.0, hi=115.0, iters=22):
    """Pressure at which quantity `key` (decreasing in p) equals level; None if not in [lo, hi]."""
    f = lambda p: quantities(eval_json(dexmon, config, p))[key] - level  # noqa: E731
    flo, fhi = f(lo), f(hi)
    if flo < 0 or fhi > 0:
        return None
    for _ in range(iters):
        mid = 0.5 * (lo + hi)
        if f(mid) > 0:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def predict_alarms(args, profile):
    """[(t_s, code, instance, state)] the scenario implies for the rest-posture alarms."""
    al = sl.yaml_alarms(args.config)
    dex, tq, dep = al["DEXTERITY_LOW"], al["TORQUE_BOUND_EXHAUSTED"], al["DEPTH_RATING"]
    # (key, p_set, p_clear, on_delay, off_delay): each alarm is "pressure above p_set" here.
    specs = [(( 8, -1), dep["threshold_mpa"], dep["threshold_mpa"] - dep["deadband_mpa"],
              dep["on_delay_s"], dep["off_delay_s"])]
    lows = [((1, 1), dex["warning_m"], dex["deadband_m"], dex),
            ((1, 2), dex["critical_m"], dex["deadband_m"], dex)]
    lows += [((2, j), tq["threshold_fraction"], tq["deadband_fraction"], tq) for j in range(1, 7)]
    pmax = max(p for _, p in profile)
    thresholds = {}
    for key, thr, db, a in lows:
        ps = pressure_where(args.dexmon, args.config, key, thr, hi=pmax)
        if ps is None:
            continue  # never reached at rest in this scenario
        pc = pressure_where(args.dexmon, args.config, key, thr + db, hi=pmax)
        specs.append((key, ps, pc, a["on_delay_s"], a["off_delay_s"]))
        thresholds[f"{key[0]}/{key[1]}"] = dict(p_set_mpa=ps, p_clear_mpa=pc)
    pred = []
    for key, ps, pc, on, off in specs:
        for t in sl.crossings(profile, ps, rising=True):
            pred.append((t + on, key[0], key[1], 1))  # UNACKED (no acks in the soak)
        for t in sl.crossings(profile, pc, rising=False):
            pred.append((t + off, key[0], key[1], 3))  # RTN_UNACKED
    return sorted(pred), thresholds


def match_alarms(pred, seen, epoch_s, tol_s):
    """Pair every observed transition with a predicted one (same code/instance/state, time
    within tol_s); returns (unmatched_predicted, unmatched_observed, max |dt|)."""
    left = list(pred)
    extra, worst = [], 0.0
    for a in seen:
        t = a["utime"] / 1e6 - epoch_s
        best = None
        for i, (tp, c, inst, st) in enumerate(left):
            if (c, inst, st) == (a["code"], a["instance"], a["state"]) and abs(tp - t) <= tol_s:
                if best is None or abs(tp - t) < abs(left[best][0] - t):
                    best = i
        if best is None:
            extra.append((round(t, 3), a["name"], a["instance"], a["state"]))
        else:
            worst = max(worst, abs(left[best][0] - t))
            del left[best]
    return left, extra, worst


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dexmond", required=True)
    ap.add_argument("--dexmon", required=True)
    ap.add_argument("--probe", required=True)
    ap.add_argument("--log", required=True)
    ap.add_argument("--expected", required=True)
    ap.add_argument("--scenario", required=True)
    ap.add_argument("--config", default=os.path.join(sl.ROOT, "host/config/deepsea_arm.yaml"))
    ap.add_argument("--lcm-url", default=os.environ.get("LCM_DEFAULT_URL", "udpm://239.255.76.67:7667?ttl=0"))
    ap.add_argument("--warmup-s", type=float, default=600.0, help="sim time before the allocation window")
    ap.add_argument("--alarm-tol-s", type=float, default=2.5,
                    help="noise on I_mean near a threshold delays an on-delay by up to ~2 s")
    ap.add_argument("--cycle-s", type=float, default=600.0)
    ap.add_argument("--out-dir", default=os.path.join(sl.ROOT, "build/stress"))
    ap.add_argument("--readme", default=os.path.join(sl.ROOT, "bench/README.md"),
                    help="put the figures between its stress-soak markers ('' = no)")
    args = ap.parse_args()
    os.makedirs(args.out_dir, exist_ok=True)

    exp = sl.read_expected(args.expected)
    profile = sl.read_pressure_profile(args.scenario)
    probe_out = os.path.join(args.out_dir, "soak.probe")
    env = dict(os.environ, DXM_PROBE_OUT=probe_out, LD_PRELOAD=os.path.abspath(args.probe))
    load0 = sl.loadavg()
    run = sl.run_sampled([args.dexmond, "--replay", args.log, "--fast", "--exit-at-end",
                          "--config", args.config, "--lcm-url", args.lcm_url], env=env,
                         stderr_path=os.path.join(args.out_dir, "soak.dexmond.log"), timeout_s=900)
    pr = sl.read_probe(probe_out)
    checks = []

    def check(name, ok, detail=""):
        checks.append((name, bool(ok), detail))

    check("dexmond exit 0", run["rc"] == 0, f"rc {run['rc']}")
    st = pr["status"]
    check("STATUS published", len(st) > 2, f"{len(st)} STATUS")
    if len(st) < 3:
        return report(args, checks, {}, 1)
    fin = st[-1]
    epoch = exp["epoch_s"]
    n_sync = exp["ids"].get(0x080, 0)
    check("frames_total == frames in the log", fin["frames_total"] == exp["frames"],
          f"{fin['frames_total']} vs {exp['frames']}")
    check("every frame OK (no fault injected)", fin["ok"] == exp["frames"] and fin["ok_some_lost"] == 0
          and fin["lost"] == 0 and fin["repeated"] == 0 and fin["wrong_crc"] == 0 and fin["invalid"] == 0
          and fin["unknown_id"] == 0 and fin["malformed"] == 0,
          f"ok {fin['ok']} some_lost {fin['ok_some_lost']} lost {fin['lost']} rep {fin['repeated']} "
          f"crc {fin['wrong_crc']} inv {fin['invalid']} unknown {fin['unknown_id']} malformed {fin['malformed']}")
    check("evaluations == sample sets == SYNC frames", fin["evaluations"] == fin["sample_sets"] == n_sync
          and fin["partial"] == 0, f"{fin['evaluations']} / {fin['sample_sets']} / {n_sync}, partial {fin['partial']}")
    check("one DEXTERITY and one JOINT_STATE per sample set", fin["dex_pub"] == fin["js_pub"] == fin["evaluations"],
          f"{fin['dex_pub']} / {fin['js_pub']}")
    check("kernel drops 0", fin["kernel_drops"] == 0)

    # Per-cycle drift: evaluations in each cycle of the scenario.
    by_t = {round(s["utime"] / 1e6 - epoch): s for s in st}
    ncyc = int(round(exp["duration_s"] / args.cycle_s))
    per_cycle = []
    for k in range(ncyc):
        a = by_t.get(round(k * args.cycle_s))
        b = by_t.get(round((k + 1) * args.cycle_s)) or (fin if k == ncyc - 1 else None)
        if a is None and k == 0:
            a = dict(evaluations=0, frames_total=0)
        if a and b:
            per_cycle.append((b["evaluations"] - a["evaluations"], b["frames_total"] - a["frames_total"]))
    want_evals = int(round(args.cycle_s / 0.002))
    ok_cycles = len(per_cycle) == ncyc and all(abs(e - want_evals) <= 1 for e, _ in per_cycle) and \
        max(f for _, f in per_cycle) - min(f for _, f in per_cycle) <= 20
    check("every cycle: the same evaluations and frames", ok_cycles,
          "; ".join(f"{e} evals {f} frames" for e, f in per_cycle))

    # Heap: allocations between the STATUS at the end of the warm-up and the last STATUS.
    w = min(st, key=lambda s: abs(s["utime"] / 1e6 - epoch - args.warmup_s))
    d_alloc = fin["allocs"] - w["allocs"]
    d_frames = fin["frames_total"] - w["frames_total"]
    per_frame = d_alloc / d_frames if d_frames else float("nan")
    check("heap allocations after warm-up = 0", d_alloc == 0 and d_frames > 0,
          f"{d_alloc} allocations over {d_frames} frames (from t = {w['utime'] / 1e6 - epoch:.0f} s)")
    first = st[0]
    # RSS: probe samples after warm-up (sim time) and outside samples (wall time).
    post = [s for s in st if s["utime"] >= w["utime"]]
    rss_post = [s["rss_kb"] for s in post]
    check("RSS flat after warm-up", max(rss_post) - min(rss_post) <= 64,
          f"VmRSS {min(rss_post)}-{max(rss_post)} kB over {len(post)} STATUS")

    # Alarms.
    seen = sl.alarm_transitions(pr["alarm"])
    pred, thr = predict_alarms(args, profile)
    missing, extra, worst = match_alarms(pred, seen, epoch, args.alarm_tol_s)
    check("alarm transitions == predicted from the scenario", not missing and not extra,
          f"{len(seen)} seen, {len(pred)} predicted, max |dt| {worst:.3f} s; missing {missing[:4]} extra {extra[:4]}")

    wall, cpu = run["wall_s"], run["user_s"] + run["sys_s"]
    sim_s = exp["duration_s"]
    offline = offline_replays(args, fin, sim_s, check)
    samples = run["samples"]
    fig = dict(
        sim_s=sim_s, frames=fin["frames_total"], evaluations=fin["evaluations"],
        wall_s=round(wall, 3), cpu_s=round(cpu, 3), user_s=round(run["user_s"], 3), sys_s=round(run["sys_s"], 3),
        frames_per_s_wall=round(fin["frames_total"] / wall), frames_per_s_cpu=round(fin["frames_total"] / cpu),
        x_real_time_wall=round(sim_s / wall, 1), x_real_time_cpu=round(sim_s / cpu, 1),
        allocs_total=pr["exit"]["allocs"] if pr["exit"] else None,
        allocs_at_first_status=first["allocs"], allocs_after_warmup=d_alloc,
        frames_after_warmup=d_frames, allocs_per_frame_after_warmup=per_frame,
        rss_kb_first_status=first["rss_kb"], rss_kb_warmup=w["rss_kb"], rss_kb_end=fin["rss_kb"],
        hwm_kb_end=fin["hwm_kb"], rss_kb_min_post=min(rss_post), rss_kb_max_post=max(rss_post),
        outside_samples=len(samples),
        outside_rss_kb_first=samples[0][1] if samples else None,
        outside_rss_kb_last=samples[-1][1] if samples else None,
        outside_hwm_kb_last=samples[-1][2] if samples else None,
        ru_maxrss_kb=run["maxrss_kb"], alarm_transitions=len(seen), alarms_predicted=len(pred),
        alarm_max_dt_s=round(worst, 3), alarm_thresholds=thr, loadavg_start=load0, loadavg_end=sl.loadavg(),
        per_cycle=per_cycle, lcm_url=args.lcm_url, log=os.path.relpath(args.log, sl.ROOT), offline=offline)
    return report(args, checks, fig, 0)


def offline_replays(args, fin, sim_s, check, runs=3):
    """The same replay without the probe, to outputs that need no network stack: LCM's
    log-file provider (the offline evaluation of a dive; written to tmpfs when there is one, so
    the disk is not timed) and memq (nothing written). Median of `runs` wall times; each run
    must end with the probe run's counts."""
    out_log = sl.tmpfs_path("dexmon_soak", args.out_dir)
    rows = []
    for label, url in (("LCM log file (file://, tmpfs)", f"file://{out_log}?mode=w"), ("memq (no output)", "memq://")):
        walls, cpus, size, bad = [], [], None, []
        for _ in range(runs):
            try:  # timed to the process's end (run_sampled's wall time is in steps of its period)
                wall, cpu, _, err = sl.timed([args.dexmond, "--replay", args.log, "--fast", "--exit-at-end",
                                              "--config", args.config, "--lcm-url", url])
            except RuntimeError as e:
                wall, cpu, err = float("nan"), float("nan"), str(e)
            got = sl.exit_counts(err)
            if got != (fin["frames_total"], fin["sample_sets"], fin["partial"], fin["evaluations"]):
                bad.append(f"{got} (frames, sets, partial, evaluations)" if got else err[-200:])
            walls.append(wall)
            cpus.append(cpu)
            if url.startswith("file://"):
                size = os.path.getsize(out_log)
                os.unlink(out_log)
        check(f"offline replay to {label}, {runs} runs: exit 0, the probe run's frames, sets and evaluations",
              not bad, "; ".join(bad) or f"{got[0]} frames, {got[1]} sample sets ({got[2]} partial), {got[3]} evaluations")
        wall, cpu = sorted(walls)[len(walls) // 2], sorted(cpus)[len(cpus) // 2]
        rows.append(dict(output=label, wall_s=round(wall, 3), cpu_s=round(cpu, 3), walls=[round(w, 2) for w in walls],
                         x_real_time_wall=round(sim_s / wall, 1), bytes=size))
    return rows


def report(args, checks, fig, _):
    failed = [c for c in checks if not c[1]]
    lines = ["# make soak: 1-hour simulated tank run replayed through dexmond (`--replay --fast --exit-at-end`)", ""]
    if fig:
        lines += [
            f"load average {fig['loadavg_start']:.2f} at start, {fig['loadavg_end']:.2f} at end; LCM {fig['lcm_url']}", "",
            "| figure | value |", "|---|---:|",
            f"| simulated time | {fig['sim_s']:.0f} s |",
            f"| frames / sample sets evaluated | {fig['frames']} / {fig['evaluations']} |",
            f"| wall time | {fig['wall_s']:.2f} s |",
            f"| CPU time (user + sys) | {fig['cpu_s']:.2f} s ({fig['user_s']:.2f} + {fig['sys_s']:.2f}) |",
            f"| frames/s (wall / CPU) | {fig['frames_per_s_wall']} / {fig['frames_per_s_cpu']} |",
            f"| x real time (wall / CPU) | {fig['x_real_time_wall']} / {fig['x_real_time_cpu']} (goal >= 1000) |",
            f"| heap allocations: before the first STATUS / after warm-up (t > {args.warmup_s:.0f} s) | "
            f"{fig['allocs_at_first_status']} / {fig['allocs_after_warmup']} over {fig['frames_after_warmup']} frames |",
            f"| allocations per frame after warm-up | {fig['allocs_per_frame_after_warmup']:.3g} |",
            f"| VmRSS first STATUS / end of warm-up / end | {fig['rss_kb_first_status']} / {fig['rss_kb_warmup']} / "
            f"{fig['rss_kb_end']} kB |",
            f"| VmRSS range after warm-up / VmHWM at end | {fig['rss_kb_min_post']}-{fig['rss_kb_max_post']} / "
            f"{fig['hwm_kb_end']} kB |",
            f"| outside samples (every 0.25 s): VmRSS first / last, VmHWM | {fig['outside_rss_kb_first']} / "
            f"{fig['outside_rss_kb_last']}, {fig['outside_hwm_kb_last']} kB ({fig['outside_samples']} samples) |",
            f"| alarm transitions seen / predicted (max time error) | {fig['alarm_transitions']} / "
            f"{fig['alarms_predicted']} ({fig['alarm_max_dt_s']} s) |",
            ""]
        lines += ["Offline replay, the same log without the probe (median of 3; goal >= 1000x real time, i.e. "
                  f"under {fig['sim_s'] / 1000:.1f} s):", "",
                  "| output | wall s (runs) | CPU s | x real time (wall) | goal |", "|---|---:|---:|---:|---|",
                  f"| {fig['lcm_url']} (the run above, under the probe) | {fig['wall_s']:.2f} | {fig['cpu_s']:.2f} | "
                  f"{fig['x_real_time_wall']} | {'yes' if fig['x_real_time_wall'] >= 1000 else 'no'} |"]
        for o in fig["offline"]:
            extra = f", {o['bytes'] / 1e9:.2f} GB written" if o["bytes"] else ""
            lines.append(f"| {o['output']}{extra} | {o['wall_s']:.2f} ({', '.join(f'{w:.2f}' for w in o['walls'])}) | "
                         f"{o['cpu_s']:.2f} | {o['x_real_time_wall']} | {'yes' if o['x_real_time_wall'] >= 1000 else 'no'} |")
        lines.append("")
    for name, ok, detail in checks:
        lines.append(f"- {'ok' if ok else 'NOT OK'}: {name}" + (f" ({detail})" if detail else ""))
    text = "\n".join(lines) + "\n"
    print(text)
    with open(os.path.join(args.out_dir, "soak.md"), "w") as f:
        f.write(text)
    if args.readme and fig:
        sl.update_readme_section(args.readme, "stress-soak", text.replace("# make soak", "`make soak`", 1))
    with open(os.path.join(args.out_dir, "soak.json"), "w") as f:
        json.dump(dict(figures=fig, checks=[dict(name=n, ok=o, detail=d) for n, o, d in checks]), f, indent=1)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
