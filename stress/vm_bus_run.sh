#!/usr/bin/env bash
# Inside the CAN micro-VM (vcan_scripts/vm/run.sh runs it): dexmon-sim drives vcan0 in real time
# while dexmond (under the dxm_probe observer) and `candump -d -L | dxm_line_stamp` listen.
# Used by stress/saturate.py (make saturate) and stress/bench_stress.py (make bench).
#
# usage: stress/vm_bus_run.sh NAME SCENARIO CONFIG DURATION_S LCM_URL FRAMES [NAME ... ]
#   One run per group of six, one after the other. LCM_URL is dexmond's --lcm-url, "-" for no
#   dexmond (only candump: the simulator's own ceiling); DURATION_S overrides the scenario's
#   (--duration); FRAMES is how many frames the simulator will send (from a --log run of the
#   same scenario: it is deterministic). After the simulator ends, dexmond gets up to
#   DXM_DRAIN_S (60) s to catch up with what the kernel queued for it (until its STATUS counts
#   FRAMES, or stops counting for 5 s), candump 3 s more (candump -n FRAMES exits when it has
#   them all), then both get SIGTERM.
#   Everything a run produced goes to stdout as "@NAME KIND LINE" (KIND: probe = the probe's
#   lines, stamp = dxm_line_stamp's summary, stamperr = lines candump printed that are not
#   frames (DROPCOUNT), expected = the simulator's --expected file, sim = its stderr, dexmond
#   = dexmond's stderr, run = "sim_wall_s=X drain_s=X" or "error=..."), because the host root
#   is read-only in the guest. The simulator is pinned to the last CPU (vcan reorders the
#   frames of a sender that migrates between CPUs), dexmond to CPU 0, candump where the guest
#   puts it.
set -euo pipefail
source "$(dirname "$0")/../tests/integration/lib.sh"
iface=vcan0
require_iface "$iface"
sim=$DXM_OUT/bin/dexmon-sim
dexmond=$DXM_OUT/bin/dexmond
probe=$DXM_OUT/lib/libdxm_probe.so
stamp=$DXM_OUT/bin/dxm_line_stamp
for f in "$sim" "$dexmond" "$probe" "$stamp"; do require_file "$f"; done
last_cpu=$(($(nproc) - 1))
# The simulator SCHED_FIFO where allowed (as canplayer in the live tests): inside the TCG guest
# a SCHED_OTHER sender is preempted mid-period and its frames reach the bus late.
rt=()
! chrt -f 20 true 2> /dev/null || rt=(chrt -f 20)
url=${DXM_LCM_URL:-udpm://239.255.76.67:7667?ttl=0}

# last_frames FILE: frames_total of the probe's last STATUS line (0 if none yet)
last_frames() {
  local v
  v=$(grep '^status ' "$1" 2> /dev/null | tail -n 1 | sed -n 's/.* frames_total=\([0-9]*\).*/\1/p')
  echo "${v:-0}"
}

one_run() {
  local name=$1 scenario=$2 config=$3 duration=$4 url=$5 frames=$6 d=$T/$1 dpid=
  mkdir -p "$d"
  local before
  before=$(can_receivers "$iface")
  if [ "$url" != - ]; then
    DXM_PROBE_OUT=$d/probe LD_PRELOAD=$probe taskset -c 0 "$dexmond" --iface "$iface" --config "$config" \
      --lcm-url "$url" 2> "$d/dexmond" &
    dpid=$!
    BG_PIDS+=("$dpid")
    # dexmond filters by id (rcvlist_fil), so wait for its own word that it listens
    wait_for_line 60 "$d/dexmond" 'listening' || echo "@$name run error=dexmond_not_listening"
  fi
  mkfifo "$d/fifo"
  "$stamp" --skip-s 1 --copy "$d/cap" < "$d/fifo" > "$d/stamp" 2>> "$d/stamp.err" &
  local spid=$!
  BG_PIDS+=("$spid")
  # -r: candump's socket buffer as dexmond's (8 MiB), as one would capture a saturated bus;
  # the stamp's --copy of it gives the sets an ideal receiver forms (sets_from_capture.awk)
  candump -d -r 8388608 -n "$frames" -L "$iface" > "$d/fifo" &
  local cpid=$!
  BG_PIDS+=("$cpid")
  wait_can_receivers 30 "$iface" $((before + 1)) || echo "@$name run error=candump_not_bound"
  sleep 1
  local t0 t1 t2
  t0=$(date +%s%N)
  "${rt[@]}" taskset -c "$last_cpu" "$sim" "$scenario" --iface "$iface" --duration "$duration" \
    --expected "$d/expected" 2> "$d/sim" || echo "@$name run error=sim_exit_$?"
  t1=$(date +%s%N)
  # catch-up: until dexmond's STATUS counts every frame (or stops counting for 5 s), at most
  # DXM_DRAIN_S; then candump gets 3 s more to read its queue (it exits at FRAMES frames).
  local end=$((t1 + ${DXM_DRAIN_S:-60} * 1000000000)) last=-1 same=0 now
  while [ -n "$dpid" ] && (($(date +%s%N) < end)); do
    now=$(last_frames "$d/probe")
    ((now >= frames)) && break
    if ((now == last)); then same=$((same + 1)); else same=0; last=$now; fi
    ((same < 10)) || break
    sleep 0.5
  done
  wait_for 3 eval "! kill -0 $cpid" || true
  t2=$(date +%s%N)
  sleep 1.2  # one more STATUS with the last second's latency window
  [ -z "$dpid" ] || bg_stop "$dpid" TERM || echo "@$name run error=dexmond_exit_$?"
  kill -0 "$cpid" 2> /dev/null && echo "@$name run error=candump_short_of_frames"
  bg_stop "$cpid" TERM || true
  wait "$spid" 2> /dev/null || true
  local k
  if [ -n "$dpid" ]; then
    local pa ns p
    read -r pa ns p < <(awk '/^ *sync_period_s:/ { p = $2 * 1e6 } /^ *partial_after_periods:/ { a = $2 }
      /^ *joint_stale_periods:/ { s = $2 } END { printf "%d %d %d\n", a * p + 0.5, s * p + 0.5, p + 0.5 }' "$config")
    echo "@$name capture $(awk -v PA_US="$pa" -v NS_US="$ns" -v P_US="$p" -f "$DXM_ROOT/stress/sets_from_capture.awk" "$d/cap")"
  fi
  rm -f "$d/cap"
  for k in probe stamp expected sim dexmond; do
    [ -f "$d/$k" ] && sed "s/^/@$name $k /" "$d/$k"
  done
  [ -s "$d/stamp.err" ] && sed "s/^/@$name stamperr /" "$d/stamp.err"
  echo "@$name run sim_wall_s=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f", (b - a) / 1e9 }')" \
    "drain_s=$(awk -v a="$t1" -v b="$t2" 'BEGIN { printf "%.3f", (b - a) / 1e9 }')"
}

while (($# >= 6)); do
  one_run "$1" "$2" "$3" "$4" "$5" "$6"
  shift 6
done
