#!/usr/bin/env bash
# dexmond's operator path and journal, live: canplayer replays the 22# tank excerpt onto IFACE,
# dexmond reads it with an operator key and a journal, and an operator with `dexmon alarm`
# (HMAC-signed, over udpm) shelves DEXTERITY_LOW #1 before the replay (before its raise at
# 17.1 s of the excerpt), acknowledges the critical DEXTERITY_LOW #2 once it is UNACKED (raised
# at 22.3 s, back at 25.3 s) and unshelves #1. Closed loop, so that no step depends on how fast
# a busy machine is: the replay stops at 23.5 s, the operator acts once dexmond has taken in
# every frame (its record's STATUS says so) and the journal shows #2 UNACKED, then the rest is
# replayed. While the bus pauses the DEXTERITY_LOW alarms hold their states (no value), so the
# ack lands while #2 is active by construction; BUS_SILENT may come and go meanwhile. Checked on
# what was published (lcm-logger) and journaled (tests/integration/tools/dexmond_alarms_check.py).
# Then a journal that cannot be written, as root here: on a full tmpfs and in a read-only one
# dexmond replays the excerpt publishing the same DEXTERITY as without a journal, raises
# JOURNAL_FAILED and says so in STATUS.
# usage: test_dexmond_alarms.sh [iface]   (default vcan0; run by tests/integration/run.sh)
set -euo pipefail
source "$(dirname "$0")/lib.sh"
iface=${1:-vcan0}
require_iface "$iface"
source "$DXM_ROOT/tests/integration/tools/dexmond_lib.sh"
dexmon=$DXM_OUT/bin/dexmon
excerpt=$DXM_OUT/tests/excerpts/tank_hydraulic_22.log
for f in "$DXM_OUT/bin/dexmond" "$dexmon" "$excerpt"; do require_file "$f"; done
check=$DXM_ROOT/tests/integration/tools/dexmond_alarms_check.py
url=$(dxm_lcm_url 4)
log=$T/alarms_src.log
dxm_log "$excerpt" "$log"
# The two parts of the live replay: the excerpt's frames before and after 23.5 s of its
# recording (tests/data/README.md: sim time 0 at 1765000000 s), each stretched.
awk -v a="$T/part_a.src" -v b="$T/part_b.src" -F'[(.)]' '/^\(/ { print > ($2 - 1765000000 + $3 / 1e6 < 23.5 ? a : b) }' \
  "$excerpt"
dxm_log "$T/part_a.src" "$T/part_a.log"
dxm_log "$T/part_b.src" "$T/part_b.log"

# --- the live path -------------------------------------------------------------------------
"$dexmon" keygen alice --out "$T/alice.key" --keys-file "$T/operators.keys" > /dev/null
cfg=$T/alarms.yaml
dxm_config "$cfg" "s|^  legacy_ack: true|  legacy_ack: false|" "s|^  path: \"\"|  path: $T/journal.sqlite|" \
  "s|^  keys_file: \"\"|  keys_file: $T/operators.keys|"
# op_check NAME REGEX ARGS...: `dexmon alarm ARGS` as alice, waiting for dexmond's signed
# verdict, which must be applied (exit 0) and match REGEX (dexmon prints "dexmond: applied" and
# a line "  NAME #INSTANCE now STATE" per alarm changed).
op_check() {
  local name=$1 re=$2 out
  shift 2
  if out=$("$dexmon" alarm "$@" --key "$T/alice.key" --config "$cfg" --lcm-url "$url" --wait 120 2>&1) &&
    grep -qE "$re" <<< "$out"; then
    tap_ok "$name"
    echo "#   $(tail -n 1 <<< "$out")"
  else
    tap_not_ok "$name" "$out"
  fi
}
if ! dxm_start alarms "$cfg" "$url" --iface "$iface"; then
  tap_not_ok "alarms: dexmond and lcm-logger start" "$(tail -n 3 "$T/alarms.err" "$T/alarms.logger")"
  tap_done
  exit 1
fi
op_check "alarms: dexmon alarm shelve DEXTERITY_LOW 1 --for 10m applied before the replay" \
  'DEXTERITY_LOW #1 now SHELVED' shelve DEXTERITY_LOW 1 --for 10m --comment "integration test"
tap_check "alarms: canplayer replays the excerpt's first 23.5 s" "${PIN_TX[@]}" "$DXM_ROOT/vcan_scripts/replay.sh" \
  "$T/part_a.log" "$iface"
dxm_caught_up alarms 240 || true
unacked2() { "$dexmon" alarms list --journal "$T/journal.sqlite" 2> /dev/null | grep -qE '^DEXTERITY_LOW #2 +UNACKED'; }
if wait_for 60 unacked2; then
  op_check "alarms: dexmon alarm ack DEXTERITY_LOW 2 applied while #2 is active" 'DEXTERITY_LOW #2 now ACKED' \
    ack DEXTERITY_LOW 2
else
  tap_not_ok "alarms: DEXTERITY_LOW #2 UNACKED in the journal after the first part" \
    "$("$dexmon" alarms list --journal "$T/journal.sqlite" 2>&1)"
fi
op_check "alarms: dexmon alarm unshelve DEXTERITY_LOW 1 applied" 'DEXTERITY_LOW #1 now (NORMAL|UNACKED)' unshelve DEXTERITY_LOW 1
tap_check "alarms: canplayer replays the rest of the excerpt" "${PIN_TX[@]}" "$DXM_ROOT/vcan_scripts/replay.sh" \
  "$T/part_b.log" "$iface"
sleep 1.5
dxm_stop alarms
tap_is "alarms: dexmond stops cleanly on SIGTERM" "$DAEMON_RC" 0
rc=0
"$DXM_PYTHON" "$check" live --log "$T/alarms.lcmlog" --journal "$T/journal.sqlite" --operator alice || rc=$?
tap_is "alarms: dexmond_alarms_check.py live exits 0" "$rc" 0
echo "# alarms: $("$dexmon" alarms report --journal "$T/journal.sqlite" | grep -E '^(annunciated|chattering)' | tr '\n' ';')"

# --- a journal that cannot be written --------------------------------------------------------
if [ "$(id -u)" != 0 ]; then
  tap_not_ok "degraded journal: needs root for its tmpfs mounts"
  tap_done
  exit 1
fi
replay() {  # NAME CONFIG: the excerpt as fast as possible into $T/NAME.lcmlog; dexmond's exit
  "$DXM_OUT/bin/dexmond" --replay "$log" --fast --exit-at-end --config "$2" \
    --lcm-url "file://$T/$1.lcmlog?mode=w" 2> "$T/$1.err"
}
dxm_config "$T/base.yaml"
tap_check "degraded: dexmond replays the excerpt without a journal" replay base "$T/base.yaml"
mkdir -p "$T/full" "$T/ro"
mount -t tmpfs -o size=256k tmpfs "$T/full"
dd if=/dev/zero of="$T/full/filler" bs=4k 2> /dev/null || true  # until ENOSPC
mount -t tmpfs -o ro,size=64k tmpfs "$T/ro"
for place in full ro; do
  dxm_config "$T/$place.yaml" "s|^  path: \"\"|  path: $T/$place/journal.sqlite|"
  tap_check "degraded $place: dexmond replays the excerpt and exits 0" replay "$place" "$T/$place.yaml"
  tap_check "degraded $place: dexmond's stderr says the journal cannot be written" \
    grep -q "journal: $T/$place/journal.sqlite: .*JOURNAL_FAILED is raised, monitoring goes on" "$T/$place.err"
  rc=0
  "$DXM_PYTHON" "$check" degraded --log "$T/$place.lcmlog" --base "$T/base.lcmlog" --name "$place" || rc=$?
  tap_is "degraded $place: dexmond_alarms_check.py exits 0" "$rc" 0
done
umount "$T/full" "$T/ro"
tap_done
