#!/usr/bin/env bash
# The bundled dive in each of the simulator's three bus protocols (tests/data/proto_*.log.gz:
# dexmon's own frames, CiA 402/404, the vendor DBC's 29-bit ids) goes onto IFACE with canplayer
# (via vcan_scripts/replay.sh, -t: no gaps) and candump -L receives exactly its frames: the
# same count, the same id#data in the same order. Each replays its first 2.4 s, one turn of
# every counter on the bus (SYNC 240 x 2 ms, the alive counters 15 x 2 ms and 15 x 20 ms):
# every periodic id of its protocol with every value of its counter, and few enough frames
# that the replay stays far inside the runner's per-script timeout on a loaded machine too.
# (The other recordings are in dexmon's protocol, their every line a strict candump line:
# tests/py/test_recordings.py; the dexmond tests replay excerpts of them over vcan and count
# every frame.) canplayer runs pinned to one CPU: the kernel queues a vcan frame on the
# sending CPU's backlog, so a sender that migrates between CPUs can reorder frames.
# usage: test_replay_recordings.sh [iface]   (default vcan0; run by tests/integration/run.sh)
set -euo pipefail
source "$(dirname "$0")/lib.sh"
iface=${1:-vcan0}
require_iface "$iface"
window_us=2400000
pin_tx=() pin_rx=()
if command -v taskset > /dev/null && (($(nproc) > 1)); then pin_tx=(taskset -c 0) pin_rx=(taskset -c 1); fi

# The CAN core loops a sent frame back to local sockets through netif_rx, i.e. the sending
# CPU's backlog, which drops beyond net.core.netdev_max_backlog frames when softirqs lag (as
# they do in a loaded TCG VM; the VM raises it to 200000 at boot, vcan_scripts/vm/guest.sh):
# its drops are counted below.
for name in proto_dexmon proto_canopen proto_vendor; do
  gz=$DXM_ROOT/tests/data/$name.log.gz
  if [ ! -r "$gz" ]; then
    tap_not_ok "$name: recording exists" "missing $gz"
    continue
  fi
  log=$T/$name.log
  # every line of a recording is a frame (test_recordings.py checks); awk stops reading at the
  # window's end, so zcat's broken pipe is expected
  { zcat "$gz" || true; } | awk -v w="$window_us" -F'[(.)]' '{ us = $2 * 1000000 + $3; if (NR == 1) t0 = us }
    us - t0 >= w { exit } { print }' > "$log"
  want=$(wc -l < "$log")
  if ((want == 0)); then
    tap_not_ok "$name: its first 2.4 s hold frames" "none read from $gz"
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
