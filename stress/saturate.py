#!/usr/bin/env python3
"""make saturate: inside the CAN micro-VM, dexmon-sim drives vcan0 at 2 kHz SYNC (every node on
every SYNC: 15257 frames/s, more than the 7400-9000 frames/s a 1 Mbit/s classic CAN bus can
carry) while dexmond and `candump -d -L` listen; dexmond's SO_RXQ_OVFL count
(STATUS.kernel_drops) must stay 0, it must read every frame sent, and every sample set the
traffic makes must be formed and evaluated: its sample sets and partial sets equal what an
ideal receiver forms from candump's capture of the same bus (stress/sets_from_capture.awk,
the grouping rules written again: under QEMU/TCG the simulator needs ~70 us a frame, so at
2 kHz the frames of a period often reach the bus more than 1.5 periods after their SYNC, and
those sets are partial on the bus itself). More runs (--runs) show where this machine's ceiling is:
dexmond with LCM on memq:// (no publish cost) and at 1 kHz (1 Mbit/s, ~84 % load) and 500 Hz
(the protocol's rate); a run without dexmond shows how fast the simulator itself gets under
QEMU/TCG. Figures: OUT_DIR/NAME.json, NAME.md (NAME saturate). Exit 1 if the --check run
(2 kHz, udpm) loses a frame or a sample set, or the VM does not run."""
import argparse
import json
import os
import re
import statistics
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import stresslib as sl  # noqa: E402

def frames_per_s(sync_hz):
    """Frames a second: SYNC + 6 JOINT_STATE per SYNC, 6 JOINT_MOTOR every 10th SYNC,
    PRESSURE every 20 ms, 7 heartbeats (doc/PROTOCOL.md)."""
    return sync_hz * 7 + sync_hz * 6 // 10 + 50 + 7


def make_inputs(out_dir, sync_hz, base_scenario, base_config):
    """build/stress/sat_<hz>.scenario and .yaml: the base scenario at this SYNC rate (bit rate
    1 Mbit/s where it fits, else 2 Mbit/s) and the shipped YAML with bus.sync_period_s."""
    period_us = int(round(1e6 / sync_hz))
    bitrate = 1000000 if sync_hz <= 1000 else 2000000
    scn = os.path.join(out_dir, f"sat_{sync_hz}.scenario")
    txt = open(base_scenario).read()
    txt = re.sub(r"^sync_period_us .*$", f"sync_period_us {period_us}", txt, flags=re.M)
    txt = re.sub(r"^bitrate_bps .*$", f"bitrate_bps {bitrate}", txt, flags=re.M)
    open(scn, "w").write(f"# made by stress/saturate.py from {os.path.relpath(base_scenario, sl.ROOT)}\n" + txt)
    cfg = os.path.join(out_dir, f"sat_{sync_hz}.yaml")
    y = open(base_config).read()
    urdf = os.path.join(os.path.dirname(os.path.abspath(base_config)), "deepsea_arm.urdf")
    y = re.sub(r"^urdf: .*$", f"urdf: {urdf}", y, flags=re.M)
    y, n = re.subn(r"^(  sync_period_s:) .*$", rf"\g<1> {period_us / 1e6:g}", y, flags=re.M)
    if n != 1:
        raise ValueError(f"{base_config}: no 'bus.sync_period_s' line to change")
    open(cfg, "w").write(y)
    return scn, cfg


LCM_URLS = {"udpm": "udpm://239.255.76.67:7667?ttl=0", "memq": "memq://", "-": "-"}


def count_frames(sim, scn, duration_s, out_dir):
    """Frames the simulator sends for this scenario and duration (a --log run: deterministic)."""
    log = os.path.join(out_dir, "sat_count.log")
    subprocess.run([sim, scn, "--log", log, "--duration", str(duration_s), "--quiet"], check=True,
                   capture_output=True)
    with open(log) as f:
        n = sum(1 for _ in f)
    os.remove(log)
    return n


def vm_bus_runs(runs, timeout_s, log_path):
    """runs: [(name, scenario, config, duration_s, lcm_url or '-', frames)] -> (rc, {name: parsed}, stderr)."""
    argv = []
    for name, scn, cfg, dur, url, frames in runs:
        argv += [name, os.path.relpath(scn, sl.ROOT), os.path.relpath(cfg, sl.ROOT), str(dur), url, str(frames)]
    cmd = [os.path.join(sl.ROOT, "vcan_scripts/vm/run.sh"), "--timeout", str(timeout_s), "--",
           "bash", "stress/vm_bus_run.sh"] + argv
    p = subprocess.run(cmd, cwd=sl.ROOT, capture_output=True, text=True, timeout=timeout_s + 120)
    with open(log_path, "w") as f:
        f.write(p.stdout + "\n--- stderr ---\n" + p.stderr)
    res = {name: dict(probe=[], stamp=None, expected=[], sim=[], dexmond=[], run={}, errors=[], stamperr=[],
                      capture={})
           for name, *_ in runs}
    for line in p.stdout.splitlines():
        m = re.match(r"@(\S+) (\S+) ?(.*)$", line)
        if not m or m.group(1) not in res:
            continue
        r, kind, rest = res[m.group(1)], m.group(2), m.group(3)
        if kind == "probe":
            r["probe"].append(rest)
        elif kind == "stamp":
            r["stamp"] = sl.parse_kv_line("stamp " + rest)[1]
        elif kind == "capture":
            r["capture"] = {k: int(v) for k, v in sl.parse_kv_line("capture " + rest)[1].items()}
        elif kind == "run":
            kv = sl.parse_kv_line("run " + rest)[1]
            if "error" in kv:
                r["errors"].append(kv.pop("error"))
            r["run"].update(kv)
        elif kind in r:
            r[kind].append(rest)
    for r in res.values():
        r["status"] = [sl.parse_kv_line(x)[1] for x in r["probe"] if x.startswith("status ")]
        exp = {"ids": {}}
        for x in r["expected"]:
            f = x.split()
            if f and f[0] == "frames":
                exp["frames"] = int(f[1])
            elif f and f[0] == "frames_id":
                kv = dict(y.split("=", 1) for y in f[1:])
                exp["ids"][int(kv["id"], 16)] = int(kv["n"])
        r["exp"] = exp
    return p.returncode, res, p.stderr


def summarize(name, sync_hz, lcm, r):
    """One row of figures for a run."""
    exp, st, stamp = r["exp"], r["status"], r["stamp"] or {}
    sent = exp.get("frames")
    syncs = exp.get("ids", {}).get(0x080)
    wall = r["run"].get("sim_wall_s")
    drops_candump = 0
    for x in r["stamperr"]:
        m = re.search(r"total drops (\d+)", x)
        if m:
            drops_candump = max(drops_candump, int(m.group(1)))
    row = dict(name=name, sync_hz=sync_hz, lcm=lcm, nominal_frames_per_s=frames_per_s(sync_hz), frames_sent=sent,
               sync_sent=syncs, sim_wall_s=wall, drain_s=r["run"].get("drain_s"),
               achieved_frames_per_s=round(sent / wall) if sent and wall else None,
               achieved_sync_per_s=round(syncs / wall) if syncs and wall else None,
               candump_frames=(stamp.get("lines", 0) + stamp.get("skipped", 0)) if stamp else None,
               candump_drops=drops_candump,
               candump_lat_p50_us=stamp.get("p50_us"), candump_lat_p99_us=stamp.get("p99_us"),
               errors=r["errors"])
    row["candump_ok"] = row["candump_frames"] == sent and drops_candump == 0
    if lcm != "-" and st:
        fin = st[-1]
        # latency: the STATUS seconds in which frames arrived (the last second's window)
        busy = [b for a, b in zip(st, st[1:]) if b["frames_total"] > a["frames_total"] and b["lat_p50_us"] > 0]
        row.update(frames_total=fin["frames_total"], kernel_drops=fin["kernel_drops"],
                   sample_sets=fin["sample_sets"], partial=fin["partial"], evaluations=fin["evaluations"],
                   lost=fin["lost"], ok=fin["ok"],
                   eval_p50_us=statistics.median(s["eval_p50_us"] for s in st if s["eval_p50_us"] > 0),
                   lat_p50_us=statistics.median(s["lat_p50_us"] for s in busy) if busy else None,
                   lat_p99_us=statistics.median(s["lat_p99_us"] for s in busy) if busy else None,
                   lat_p99_worst_us=max(s["lat_p99_us"] for s in busy) if busy else None,
                   lat_seconds=len(busy), allocs_after_first_status=fin["allocs"] - st[0]["allocs"])
        # every set the traffic makes is formed and evaluated: dexmond's sets and partial sets
        # equal those an ideal receiver forms from candump's capture of the same bus
        # (or differ by no more than the frames dexmond saw late: queued by the guest's kernel after
        # its clock guard had passed their rx time, dexmond's stderr says how many)
        cap = r["capture"]
        late = next((int(m.group(1)) for x in reversed(r["dexmond"])
                     for m in [re.search(r"(\d+) late frames", x)] if m), None)
        row.update(capture_sets=cap.get("sets"), capture_partial=cap.get("partial"), late_frames=late)
        same = cap.get("sets") == fin["sample_sets"] and cap.get("partial") == fin["partial"]
        explained = (late is not None and cap.get("sets") is not None
                     and abs(cap["sets"] - fin["sample_sets"]) <= late and abs(cap["partial"] - fin["partial"]) <= late)
        row["ok_all"] = (fin["kernel_drops"] == 0 and fin["frames_total"] == sent and fin["ok"] == sent
                         and fin["evaluations"] >= fin["sample_sets"] and row["candump_ok"]
                         and (same or explained) and not row["errors"])
    elif lcm != "-":
        row["ok_all"] = False
        row["errors"].append("no STATUS from dexmond")
    return row


def us(v):
    return "-" if v is None else (f"{v / 1000:.1f} ms" if v >= 10000 else f"{v:.0f} us")


def table(rows):
    h = ("| run | SYNC | LCM | frames/s asked | sim reached: frames/s, SYNC/s | dexmond frames / sent | kernel drops | "
         "sample sets (partial) / SYNC sent | sets (partial) from candump's capture | eval p50 | frame-to-publish p50 / p99 | catch-up after the sim | "
         "candump frames (drops) | candump rx-to-line p50 / p99 |")
    out = [h, "|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        dx = "frames_total" in r
        out.append("| " + " | ".join([
            r["name"], f"{r['sync_hz']} Hz", r["lcm"] if r["lcm"] != "-" else "(no dexmond)",
            str(r["nominal_frames_per_s"]),
            f"{r['achieved_frames_per_s']}, {r['achieved_sync_per_s']}" if r["achieved_frames_per_s"] else "-",
            f"{r['frames_total']} / {r['frames_sent']}" if dx else "-",
            str(r["kernel_drops"]) if dx else "-",
            f"{r['sample_sets']} ({r['partial']}) / {r['sync_sent']}" if dx else "-",
            f"{r['capture_sets']} ({r['capture_partial']})" if dx else "-",
            us(r["eval_p50_us"]) if dx else "-",
            f"{us(r['lat_p50_us'])} / {us(r['lat_p99_us'])}" if dx else "-",
            f"{r['drain_s']:.1f} s" if r["drain_s"] is not None else "-",
            f"{r['candump_frames']} / {r['frames_sent']} ({r['candump_drops']})",
            f"{us(r['candump_lat_p50_us'])} / {us(r['candump_lat_p99_us'])}"]) + " |")
    return "\n".join(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sim", default=os.path.join(sl.ROOT, "build/default/bin/dexmon-sim"))
    ap.add_argument("--scenario", default=os.path.join(sl.ROOT, "stress/saturate.scenario"))
    ap.add_argument("--config", default=os.path.join(sl.ROOT, "host/config/deepsea_arm.yaml"))
    ap.add_argument("--runs", default="2000:-,2000:udpm,2000:memq,1000:memq,500:udpm",
                    help="SYNC_HZ:LCM, LCM udpm | memq | - (no dexmond)")
    ap.add_argument("--check", default="2000:udpm", help="the run whose result is the exit status")
    ap.add_argument("--duration-s", type=float, default=4.0)
    ap.add_argument("--timeout-s", type=int, default=540)
    ap.add_argument("--out-dir", default=os.path.join(sl.ROOT, "build/stress"))
    ap.add_argument("--name", default="saturate", help="output files OUT_DIR/NAME.{md,json,vm.log}")
    ap.add_argument("--readme", default=os.path.join(sl.ROOT, "bench/README.md"),
                    help="put the figures between its stress-saturate markers ('' = no)")
    args = ap.parse_args()
    os.makedirs(args.out_dir, exist_ok=True)
    runs, meta = [], []
    for spec in args.runs.split(","):
        hz, lcm = spec.split(":")
        hz = int(hz)
        scn, cfg = make_inputs(args.out_dir, hz, args.scenario, args.config)
        frames = count_frames(args.sim, scn, args.duration_s, args.out_dir)
        name = f"{'sim_alone' if lcm == '-' else 'dexmond'}_{hz}" + ("" if lcm == "-" else f"_{lcm}")
        runs.append((name, scn, cfg, args.duration_s, LCM_URLS[lcm], frames))
        meta.append((name, hz, lcm))
    load0 = sl.loadavg()
    rc, res, err = vm_bus_runs(runs, args.timeout_s, os.path.join(args.out_dir, f"{args.name}.vm.log"))
    rows = [summarize(name, hz, lcm, res[name]) for name, hz, lcm in meta]
    lines = [f"# make saturate: dexmon-sim -> vcan0 in the CAN micro-VM (QEMU/TCG), {args.duration_s:g} s a run",
             "", f"host load average {load0:.2f} at start; VM exit {rc}", "", table(rows), ""]
    for r in rows:
        if "ok_all" in r:
            lines.append(f"- {'ok' if r['ok_all'] else 'NOT OK'}: {r['name']}: kernel drops {r.get('kernel_drops')}, "
                         f"frames {r.get('frames_total')} of {r['frames_sent']}, sample sets {r.get('sample_sets')} "
                         f"({r.get('partial')} partial) for {r['sync_sent']} SYNC, the capture's {r.get('capture_sets')} "
                         f"({r.get('capture_partial')} partial), {r.get('evaluations')} evaluations, "
                         f"{r.get('late_frames')} late frames"
                         + (f"; {', '.join(r['errors'])}" if r["errors"] else ""))
    best = [r for r in rows if r.get("ok_all")]
    lines.append(f"- highest SYNC rate at which dexmond kept every frame and set: {max(r['sync_hz'] for r in best)} Hz"
                 if best else "- no run of dexmond kept every frame and set")
    alone = [r for r in rows if r["lcm"] == "-"]
    for r in alone:
        lines.append(f"- the simulator alone reached {r['achieved_frames_per_s']} frames/s "
                     f"({r['achieved_sync_per_s']} SYNC/s) of {r['nominal_frames_per_s']} asked")
    if rc != 0:
        lines.append(f"- NOT OK: the VM run exited {rc}: {err.strip()[-300:]}")
    text = "\n".join(lines) + "\n"
    print(text)
    open(os.path.join(args.out_dir, f"{args.name}.md"), "w").write(text)
    if args.readme:
        sl.update_readme_section(args.readme, "stress-saturate", text.replace("# make saturate", "`make saturate`", 1))
    json.dump(dict(rows=rows, vm_rc=rc, loadavg_start=load0, duration_s=args.duration_s),
              open(os.path.join(args.out_dir, f"{args.name}.json"), "w"), indent=1)
    hz, lcm = args.check.split(":")
    target = [r for r in rows if r["sync_hz"] == int(hz) and r["lcm"] == lcm]
    return 0 if rc == 0 and target and all(r.get("ok_all") for r in target) else 1


if __name__ == "__main__":
    sys.exit(main())
