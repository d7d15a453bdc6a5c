#!/usr/bin/env bash
# Replay a candump log (-L format) onto one CAN interface, whatever interface names the
# log was recorded on: canplayer -I LOG [args] IFACE=<each log interface>.
# usage: replay.sh LOG [iface] [canplayer args...]   (default vcan0; e.g. -t for no gaps,
#        -l 3 to play it three times, -v to echo frames; `-` as LOG reads stdin)
# Example: replay.sh tests/data/arm.log vcan0 -t     # "(1.0) can0 123#11" goes out on vcan0
set -euo pipefail
log=${1:?usage: replay.sh LOG [iface] [canplayer args...]}
iface=${2:-vcan0}
shift $(($# >= 2 ? 2 : 1))

tmp=
if [ "$log" = - ]; then  # canplayer needs the names before it starts: keep stdin in a file
  tmp=$(mktemp); trap 'rm -f "$tmp"' EXIT
  cat > "$tmp"; log=$tmp
fi
[ -r "$log" ] || { echo "replay: cannot read $log" >&2; exit 1; }
ip link show dev "$iface" > /dev/null 2>&1 || { echo "replay: no interface $iface (run setup_vcan.sh $iface)" >&2; exit 1; }

# Frame lines are "(sec.usec) ifname id#data"; canplayer ignores every other line.
mapfile -t names < <(awk '/^\(/ { if (!seen[$2]++) print $2 }' "$log")
((${#names[@]})) || { echo "replay: no frame lines in $log" >&2; exit 1; }
assign=()
for n in "${names[@]}"; do assign+=("$iface=$n"); done
canplayer -I "$log" "$@" "${assign[@]}"
