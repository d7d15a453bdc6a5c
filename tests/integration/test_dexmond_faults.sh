#!/usr/bin/env bash
# dexmond live on vcan, the fault recording (every fault kind of tests/data/faults.scenario):
# every injected CRC error, lost frame and repeat is counted exactly (DEXMON_STATUS per-id
# verdicts vs faults.expected); silent nodes are flagged stale within their timeouts (from
# candump's kernel timestamps of their last frame) and DEXTERITY is invalid meanwhile, the
# 4 s silence loses the node after node_lost_s; encoder and pressure-sensor faults and the
# 2 s without SYNC keep DEXTERITY invalid; dexmond survives all of it; and the bus carries
# exactly the replayed frames: candump sees the same sequence and vcan0's TX counter grows
# by the replayed count only (dexmond is listen-only).
# Real time; the log is the excerpt of faults.log.gz holding every fault event whole
# (demo/build.mk), 33 s instead of 60 s.
# usage: test_dexmond_faults.sh [iface]   (default vcan0; run by tests/integration/run.sh)
set -euo pipefail
source "$(dirname "$0")/lib.sh"
iface=${1:-vcan0}
require_iface "$iface"
source "$DXM_ROOT/tests/integration/tools/dexmond_lib.sh"
require_file "$DXM_OUT/bin/dexmond"
log=$DXM_OUT/tests/excerpts/faults.log
require_file "$log"
url=$(dxm_lcm_url 1)
cfg=$T/faults.yaml
dxm_config "$cfg"
nframes=$(grep -c '^(' "$log")

tx_packets() { cat "/sys/class/net/$iface/statistics/tx_packets"; }
receivers() { awk -v d="$iface" '$1 == d' /proc/net/can/rcvlist_all | wc -l; }

before=$(receivers)
bg_start candump -L -r 16777216 "$iface" > "$T/faults.dump" 2> "$T/candump.err"
dump_pid=$BG_PID
wait_for 30 test "$(receivers)" -gt "$before" || tap_not_ok "candump bound on $iface"
if ! dxm_start faults "$cfg" "$url" --iface "$iface"; then
  tap_not_ok "faults: dexmond and lcm-logger start" "$(tail -n 3 "$T/faults.err" "$T/faults.logger")"
  tap_done
  exit 1
fi
tx0=$(tx_packets)
t0=$(date +%s.%N)
tap_check "faults: canplayer replays the $nframes frames" "$DXM_ROOT/vcan_scripts/replay.sh" "$log" "$iface"
echo "# faults: replay took $(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }') s"
sleep 1.5
alive=0
kill -0 "$DAEMON_PID" 2> /dev/null && alive=1
tap_is "faults: dexmond is still running after every fault" "$alive" 1
wait_idle 60 "$DAEMON_PID" "$dump_pid" || true
sleep 2  # dexmond keeps listening: anything it sent would show now
tx1=$(tx_packets)
dxm_stop faults
tap_is "faults: dexmond stops cleanly on SIGTERM" "$DAEMON_RC" 0
bg_stop "$dump_pid" TERM || true

tap_is "faults: vcan0 TX packets grew by the replayed frames only" "$((tx1 - tx0))" "$nframes"
tap_is "faults: candump saw $nframes frames" "$(wc -l < "$T/faults.dump")" "$nframes"
tap_check "faults: candump saw the replayed id#data in order (no frame from dexmond)" \
  cmp <(cut -d' ' -f3 "$log") <(cut -d' ' -f3 "$T/faults.dump")
# For the timeouts: SYNC and the frames of the silent nodes (faults.expected), each with the
# kernel rx time candump saw.
ids=080$(awk '$1 == "silent" { split($2, a, "="); n = a[2] + 0
  printf "|%s|%X", n == 16 ? "190" : sprintf("%X", 384 + n), 1792 + n }' "$DXM_ROOT/tests/data/faults.expected")
paste -d' ' <(cut -d' ' -f1,3 "$log") <(cut -d' ' -f1 "$T/faults.dump") |
  grep -E " ($ids)#" > "$T/faults.rx" || true

rc=0
"$DXM_PYTHON" "$DXM_ROOT/tests/integration/tools/dexmond_check.py" faults --name faults \
  --log "$T/faults.lcmlog" --config "$cfg" --excerpt "${log%.log}.json" --rx "$T/faults.rx" \
  --expected "$DXM_ROOT/tests/data/faults.expected" || rc=$?
tap_is "faults: dexmond_check.py exits 0" "$rc" 0
tap_done
