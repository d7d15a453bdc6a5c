#!/usr/bin/env bash
# Each bundled recording (tests/data/*.log.gz, made by dexmon-sim) replays with canplayer
# (via vcan_scripts/replay.sh, -t: no gaps, so each takes seconds, not minutes) onto IFACE,
# and candump -L receives exactly the recording's frames: the same count, the same id#data
# in the same order. canplayer runs pinned to one CPU: the kernel queues a vcan frame on the
# sending CPU's backlog, so a sender that migrates between CPUs can reorder frames.
# usage: test_replay_recordings.sh [iface]   (default vcan0; run by tests/integration/run.sh)
set -euo pipefail
source "$(dirname "$0")/lib.sh"
iface=${1:-vcan0}
require_iface "$iface"
recordings=(faults tank_hydraulic_22 tank_hydraulic_10 tank_synthetic)
# About 17 s for 486k frames in an idle 2-CPU TCG VM, several times that on a loaded host, so
# the time is reported, not checked; but a recording that would not finish inside the
# runner's per-script timeout (DEXMON_ITEST_TIMEOUT, 300 s) at the rate measured so far is
# reported as not ok with the numbers, instead of the whole script being killed.
budget_s=${DEXMON_ITEST_TIMEOUT:-300}
reserve_s=30                     # for the dexmon-sim --iface check at the end
start_s=$(date +%s.%N)
rate_fps=0                       # frames per second measured on the previous recordings
pin_tx=() pin_rx=()
if command -v taskset > /dev/null && (($(nproc) > 1)); then pin_tx=(taskset -c 0) pin_rx=(taskset -c 1); fi

# The CAN core loops a sent frame back to local sockets through netif_rx, i.e. the sending
# CPU's backlog, which drops beyond net.core.netdev_max_backlog frames when softirqs lag (as
# they do in a loaded TCG VM; the VM raises it to 200000 at boot, vcan_scripts/vm/guest.sh):
# its drops are counted below.


for name in "${recordings[@]}"; do
  gz=$DXM_ROOT/tests/data/$name.log.gz
  if [ ! -r "$gz" ]; then
    tap_not_ok "$name: recording exists" "missing $gz"
    continue
  fi
  log=$T/$name.log
  zcat "$gz" > "$log"
  want=$(wc -l < "$log")   # every line of a recording is a frame (test_recordings.py checks)
  left=$(awk -v a="$start_s" -v b="$(date +%s.%N)" -v B="$budget_s" -v r="$reserve_s" 'BEGIN { printf "%d", B - r - (b - a) }')
  if awk -v f="$want" -v r="$rate_fps" -v l="$left" 'BEGIN { exit !(r > 0 && f / r > l) }'; then
    tap_not_ok "$name: replayed" "not attempted: $want frames at the $rate_fps frames/s measured here need more than the $left s left of the $budget_s s per-script budget (a loaded host; DEXMON_ITEST_TIMEOUT raises it)"
    rm -f "$log"
    continue
  fi
  before=$(can_receivers "$iface")
  # -r: 64 MiB receive buffer so candump never drops while canplayer runs flat out;
  # -n: exit after the expected count; -T: or after 120 s without a frame (replay.sh first
  # reads the whole log for its interface names, which takes a while in a loaded VM).
  bg_start "${pin_rx[@]}" candump -L -r 67108864 -n "$want" -T 120000 "$iface" > "$T/$name.dump" 2> "$T/$name.err"
  dump_pid=$BG_PID
  if ! wait_can_receivers 30 "$iface" $((before + 1)); then  # a first exec over 9p in a loaded VM can take seconds
    tap_not_ok "$name: candump bound on $iface" "rcvlist_all has $(can_receivers "$iface") entries"
    bg_stop "$dump_pid" || true
    continue
  fi
  drops0=$(backlog_drops)
  t0=$(date +%s.%N)
  tap_check "$name: replay.sh -t exits 0" "${pin_tx[@]}" "$DXM_ROOT/vcan_scripts/replay.sh" "$log" "$iface" -t
  wait_for_exit 120 "$dump_pid" || true   # candump drains its buffer after canplayer ends
  t1=$(date +%s.%N)
  bg_stop "$dump_pid" || true
  rate_fps=$(awk -v f="$want" -v a="$t0" -v b="$t1" 'BEGIN { printf "%d", f / (b - a) }')
  got=$(wc -l < "$T/$name.dump")
  if [ "$got" = "$want" ]; then
    tap_ok "$name: candump received $want frames"
  else
    tap_not_ok "$name: candump received $want frames" "got $got; $(($(backlog_drops) - drops0)) dropped at the CPU backlogs (softnet_stat)"
  fi
  tap_check "$name: the same id#data in the same order" \
    cmp <(cut -d' ' -f3 "$log") <(cut -d' ' -f3 "$T/$name.dump")
  awk -v n="$name" -v f="$want" -v a="$t0" -v b="$t1" 'BEGIN { printf "# %s: %d frames replayed in %.1f s\n", n, f, b - a }'
  rm -f "$log" "$T/$name.dump"
done

# dexmon-sim --iface: the real-time output puts the same frames on the bus as --log writes
# (same scenario and seed), paced by the sim clock (--speed 4: 2 s of sim time in ~0.5 s).
sim=$DXM_OUT/bin/dexmon-sim
if [ -x "$sim" ]; then
  scen=$DXM_ROOT/tests/data/faults.scenario
  "$sim" "$scen" --duration 2 --log "$T/sim.log" --quiet
  want=$(wc -l < "$T/sim.log")
  before=$(can_receivers "$iface")
  bg_start "${pin_rx[@]}" candump -L -r 67108864 -n "$want" -T 60000 "$iface" > "$T/sim.dump" 2> "$T/sim.err"
  dump_pid=$BG_PID
  wait_can_receivers 30 "$iface" $((before + 1)) || tap_not_ok "dexmon-sim: candump bound on $iface"
  t0=$(date +%s.%N)
  tap_check "dexmon-sim --iface $iface --speed 4 exits 0" \
    "${pin_tx[@]}" "$sim" "$scen" --duration 2 --iface "$iface" --speed 4 --quiet
  t1=$(date +%s.%N)
  wait_for_exit 30 "$dump_pid" || true
  bg_stop "$dump_pid" || true
  tap_is "dexmon-sim --iface: candump received $want frames" "$(wc -l < "$T/sim.dump")" "$want"
  tap_check "dexmon-sim --iface: the same id#data in the same order as --log" \
    cmp <(awk '{ print $3 }' "$T/sim.log") <(awk '{ print $3 }' "$T/sim.dump")
  # paced: not faster than 2 s / 4 (the last frame is due at ~2 s of sim time)
  tap_check "dexmon-sim --iface: paced by the sim clock (>= 0.45 s for 2 s at --speed 4)" \
    awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f s\n", b - a; exit !(b - a >= 0.45) }'
else
  tap_not_ok "dexmon-sim is built" "missing $sim (make $DXM_OUT/bin/dexmon-sim)"
fi

tap_done
