#!/usr/bin/env bash
# vcan end to end: frames sent with cansend and replayed with canplayer (via replay.sh) reach
# the project's SocketCAN reader byte for byte, with monotone kernel timestamps close to wall
# time, and candump -L sees the same frames with the same timestamps.
# usage: test_vcan_basic.sh [iface]   (default vcan0; run by tests/integration/run.sh)
set -euo pipefail
source "$(dirname "$0")/lib.sh"
iface=${1:-vcan0}
require_iface "$iface"
require_file "$DXM_TOOLS/can_rx_check"

# start_receivers N TAG: can_rx_check and candump -L, both bound before this returns.
start_receivers() {
  local n=$1 tag=$2 before
  before=$(can_receivers "$iface")
  bg_start "$DXM_TOOLS/can_rx_check" -i "$iface" -n "$n" -t 20000 > "$T/$tag.rx" 2> "$T/$tag.rx.err"
  RX_PID=$BG_PID
  bg_start candump -L -n "$n" -T 20000 "$iface" > "$T/$tag.dump" 2> "$T/$tag.dump.err"
  DUMP_PID=$BG_PID
  if wait_can_receivers 10 "$iface" $((before + 2)); then
    tap_ok "$tag: can_rx_check and candump bound on $iface"
  else
    tap_not_ok "$tag: can_rx_check and candump bound on $iface" "rcvlist_all has $(can_receivers "$iface") entries"
  fi
}

# check_frames TAG T0 T1 OFFSETS EXPECTED...: the reader's and candump's frames vs EXPECTED.
# OFFSETS: "-", or each frame's log time after the first ("0 0.01 ..."): canplayer sends
# frame i no earlier than its start (after T0) + offset i; it may be late, never early.
check_frames() {
  local tag=$1 t0=$2 t1=$3 offsets=$4
  shift 4
  local want=("$@") i rc=0
  wait_for_exit 20 "$RX_PID" || true
  wait "$RX_PID" 2> /dev/null || rc=$?
  tap_is "$tag: can_rx_check got ${#want[@]} frames and exited 0" \
    "$rc $(grep -vc '^#' "$T/$tag.rx" || true)" "0 ${#want[@]}"
  wait_for_exit 20 "$DUMP_PID" || true
  mapfile -t got < <(awk '!/^#/ { print $2 }' "$T/$tag.rx")
  mapfile -t ts < <(awk '!/^#/ { print $1 }' "$T/$tag.rx")
  for i in "${!want[@]}"; do
    tap_is "$tag: frame $i is ${want[i]}" "${got[i]:-missing}" "${want[i]}"
  done
  # Kernel rx timestamps: strictly increasing, inside [t0, t1] wall time, at the log's pace.
  tap_check "$tag: kernel timestamps strictly increase" \
    awk 'NR > 1 && $1 <= p { print "frame " NR-1 ": " $1 " after " p; bad = 1 }
         { p = $1 } END { exit bad }' <(printf '%s\n' "${ts[@]}")
  if [ "$offsets" != - ]; then
    tap_check "$tag: no frame before replay start + its log offset ($offsets s)" \
      awk -v o="$offsets" -v t0="$t0" 'BEGIN { n = split(o, off, " ") }
           $1 < t0 + off[NR] { printf "frame %d at %s < %.6f\n", NR-1, $1, t0 + off[NR]; bad = 1 }
           END { exit bad || NR != n }' <(printf '%s\n' "${ts[@]}")
  fi
  tap_check "$tag: kernel timestamps within wall time [$t0, $t1]" \
    awk -v a="$t0" -v b="$t1" '$1 < a - 0.002 || $1 > b + 0.002 { print "out of range: " $1; bad = 1 }
                               END { exit bad }' <(printf '%s\n' "${ts[@]}")
  # candump -L: "(sec.usec) iface id#data", the same skb timestamp truncated to microseconds.
  tap_check "$tag: candump -L saw the same frames and timestamps" \
    diff <(awk -v d="$iface" '!/^#/ { split($1, t, "."); printf "(%s.%s) %s %s\n", t[1], substr(t[2], 1, 6), d, $2 }' "$T/$tag.rx") \
         "$T/$tag.dump"
}

# 1. cansend: standard, full, empty, extended, RTR frames.
sent=(123#DEADBEEF 7FF#0011223344556677 000# 1ABCDEF0#01 321#R 5A5#A5)
start_receivers ${#sent[@]} cansend
t0=$EPOCHREALTIME
for f in "${sent[@]}"; do cansend "$iface" "$f"; done
t1=$EPOCHREALTIME
check_frames cansend "$t0" "$t1" - "${sent[@]}"

# 2. canplayer through replay.sh: a log recorded on can0 and can1, 10 ms apart, mapped to IFACE.
cat > "$T/play.log" << 'EOF'
(1000.000000) can0 100#01
(1000.010000) can0 101#0203
(1000.020000) can1 18FF0001#0405060708
(1000.030000) can0 102#R
(1000.040000) can0 7FF#FFFFFFFFFFFFFFFF
EOF
played=(100#01 101#0203 18FF0001#0405060708 102#R 7FF#FFFFFFFFFFFFFFFF)
start_receivers ${#played[@]} canplayer
t0=$EPOCHREALTIME
tap_check "canplayer: replay.sh exits 0" "$DXM_ROOT/vcan_scripts/replay.sh" "$T/play.log" "$iface"
t1=$EPOCHREALTIME
check_frames canplayer "$t0" "$t1" "0 0.01 0.02 0.03 0.04" "${played[@]}"

tap_done
