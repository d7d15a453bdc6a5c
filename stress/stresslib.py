"""Shared pieces of the stress runs (soak, saturate, bench): run dexmond under the dxm_probe
LD_PRELOAD observer while sampling /proc/PID/status, read the probe's lines, the simulator's
expected-counts file, a scenario's pressure profile and the YAML's alarm parameters.
Plain Python (no venv needed); every reader raises ValueError naming the file and line."""
import os
import re
import resource
import subprocess
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def parse_kv_line(line):
    """'status a=1 b=2.5 name=X' -> ('status', {'a': 1, 'b': 2.5, 'name': 'X'})."""
    kind, _, rest = line.partition(" ")
    out = {}
    for tok in rest.split():
        k, eq, v = tok.partition("=")
        if not eq:
            continue
        try:
            out[k] = int(v)
        except ValueError:
            try:
                out[k] = float(v)
            except ValueError:
                out[k] = v
    return kind, out


def read_probe(path):
    """The probe's file -> {'status': [...], 'alarm': [...], 'exit': {...} or None}."""
    res = {"status": [], "alarm": [], "exit": None, "bt": 0}
    with open(path) as f:
        for n, line in enumerate(f, 1):
            if not line.strip() or not line[0].isalpha():
                continue  # backtrace lines
            kind, kv = parse_kv_line(line.rstrip("\n"))
            if kind in ("status", "alarm"):
                res[kind].append(kv)
            elif kind == "exit":
                res["exit"] = kv
            elif kind == "bt":
                res["bt"] += 1
            elif "(" in line:
                continue  # a backtrace_symbols_fd line that starts with a letter
            else:
                raise ValueError(f"{path}:{n}: unknown probe line '{line.strip()[:60]}'")
    return res


def alarm_transitions(alarms):
    """ALARM publishes -> state changes only (each change has a new seq; repeats keep it)."""
    seen, out = set(), []
    for a in alarms:
        if a["seq"] in seen:
            continue
        seen.add(a["seq"])
        out.append(a)
    return out


def read_expected(path):
    """dexmon-sim --expected file -> {'frames': N, 'ids': {id: n}, 'duration_s': x, 'epoch_s': x}."""
    res = {"ids": {}}
    with open(path) as f:
        for n, line in enumerate(f, 1):
            p = line.split()
            if not p or p[0].startswith("#"):
                continue
            if p[0] == "frames":
                res["frames"] = int(p[1])
            elif p[0] in ("duration_s", "epoch_s"):
                res[p[0]] = float(p[1])
            elif p[0] == "frames_id":
                kv = dict(x.split("=", 1) for x in p[1:])
                res["ids"][int(kv["id"], 16)] = int(kv["n"])
    for k in ("frames", "duration_s", "epoch_s"):
        if k not in res:
            raise ValueError(f"{path}: no '{k}' line")
    return res


def read_pressure_profile(path):
    """Scenario 'pressure t_s p_mpa' breakpoints, [(t, p)], sorted as the file gives them."""
    pts = []
    with open(path) as f:
        for n, line in enumerate(f, 1):
            p = line.split("#", 1)[0].split()
            if p and p[0] == "pressure":
                if len(p) != 3:
                    raise ValueError(f"{path}:{n}: field 'pressure': want 't_s p_mpa'")
                pts.append((float(p[1]), float(p[2])))
    if not pts:
        raise ValueError(f"{path}: no pressure breakpoints")
    return pts


def pressure_at(profile, t):
    """Piecewise linear, held before the first and after the last breakpoint (sim README)."""
    if t <= profile[0][0]:
        return profile[0][1]
    for (t0, p0), (t1, p1) in zip(profile, profile[1:]):
        if t <= t1:
            return p0 + (p1 - p0) * (t - t0) / (t1 - t0) if t1 > t0 else p1
    return profile[-1][1]


def crossings(profile, level, rising):
    """Times where the profile crosses `level` going up (rising) or down."""
    out = []
    for (t0, p0), (t1, p1) in zip(profile, profile[1:]):
        if rising and p0 < level <= p1 or not rising and p0 > level >= p1:
            out.append(t0 + (level - p0) * (t1 - t0) / (p1 - p0))
    return out


def yaml_alarms(path):
    """The `alarms:` block of the dexmon YAML -> {NAME: {key: number|bool|str}} (flat keys)."""
    out, cur, inside = {}, None, False
    with open(path) as f:
        for line in f:
            s = line.split("#", 1)[0].rstrip()
            if not s.strip():
                continue
            indent = len(s) - len(s.lstrip())
            if indent == 0:
                inside = s.strip() == "alarms:"
                continue
            if not inside:
                continue
            k, _, v = s.strip().partition(":")
            v = v.strip()
            if indent == 2 and v == "":
                cur = out.setdefault(k, {})
            elif cur is not None and v:
                if v in ("true", "false"):
                    cur[k] = v == "true"
                else:
                    try:
                        cur[k] = float(v)
                    except ValueError:
                        cur[k] = v
    if not out:
        raise ValueError(f"{path}: no alarms: block")
    return out


def proc_status_kb(pid):
    """VmRSS and VmHWM of a process, kB (None when it is gone)."""
    try:
        with open(f"/proc/{pid}/status") as f:
            txt = f.read()
    except OSError:
        return None
    v = dict(re.findall(r"^(VmRSS|VmHWM):\s+(\d+) kB", txt, re.M))
    return (int(v["VmRSS"]), int(v["VmHWM"])) if "VmRSS" in v else None


def run_sampled(cmd, env=None, period_s=0.25, stderr_path=None, timeout_s=600, pin_cpu=None):
    """Run cmd, sample VmRSS/VmHWM every period_s; returns dict(rc, wall_s, user_s, sys_s,
    samples=[(t_s, rss_kb, hwm_kb)], stderr)."""
    if pin_cpu is not None and hasattr(os, "sched_setaffinity"):
        cmd = ["taskset", "-c", str(pin_cpu)] + list(cmd)
    errf = open(stderr_path, "w") if stderr_path else subprocess.DEVNULL
    t0 = time.monotonic()
    p = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=errf, cwd=ROOT)
    samples = []
    rusage = None
    while True:
        pid, status, ru = os.wait4(p.pid, os.WNOHANG)
        if pid:
            rusage, rc = ru, os.waitstatus_to_exitcode(status)
            p.returncode = rc
            break
        s = proc_status_kb(p.pid)
        if s:
            samples.append((time.monotonic() - t0, s[0], s[1]))
        if time.monotonic() - t0 > timeout_s:
            p.kill()
            p.wait()
            raise RuntimeError(f"{cmd[0]}: still running after {timeout_s} s, killed")
        time.sleep(period_s)
    wall = time.monotonic() - t0
    if stderr_path:
        errf.close()
    err = open(stderr_path).read() if stderr_path else ""
    return dict(rc=rc, wall_s=wall, user_s=rusage.ru_utime, sys_s=rusage.ru_stime,
                maxrss_kb=rusage.ru_maxrss, samples=samples, stderr=err)


def timed(cmd, env=None, stdin=None):
    """Run a command; (wall_s, cpu_s of the child, stdout, stderr)."""
    r0 = os.times()
    t0 = time.monotonic()
    p = subprocess.run(cmd, env=env, stdin=stdin, capture_output=True, text=True, cwd=ROOT)
    wall = time.monotonic() - t0
    r1 = os.times()
    if p.returncode != 0:
        raise RuntimeError(f"{cmd[0]}: exit {p.returncode}: {p.stderr.strip()[-400:]}")
    return wall, (r1.children_user - r0.children_user) + (r1.children_system - r0.children_system), p.stdout, p.stderr


EXIT_COUNTS = re.compile(r"(\d+) frames, (\d+) sample sets \((\d+) partial\), (\d+) evaluations")


def exit_counts(stderr):
    """(frames, sample sets, partial, evaluations) from dexmond's exit line, or None."""
    m = EXIT_COUNTS.search(stderr)
    return tuple(map(int, m.groups())) if m else None


def tmpfs_path(name, fallback_dir):
    """A per-process path on tmpfs (/dev/shm) if there is one, else in fallback_dir: an LCM log
    written there times dexmond, not the disk."""
    tmp = "/dev/shm" if os.path.isdir("/dev/shm") else fallback_dir
    return os.path.join(tmp, f"{name}_{os.getpid()}.lcmlog")


def loadavg():
    with open("/proc/loadavg") as f:
        return float(f.read().split()[0])


def children_cpu_s():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def update_readme_section(path, name, text):
    """Replace what stands between '<!-- NAME:begin -->' and '<!-- NAME:end -->' in path;
    if the markers are missing, append a section with them at the end of the file."""
    b, e = f"<!-- {name}:begin -->\n", f"<!-- {name}:end -->"
    s = open(path).read()
    i, j = s.find(b), s.find(e)
    if i < 0 or j < i:
        s = s.rstrip("\n") + "\n\n" + b + e + "\n"
        i, j = s.find(b), s.find(e)
    s = s[:i + len(b)] + text.rstrip("\n") + "\n" + s[j:]
    with open(path, "w") as f:
        f.write(s)
