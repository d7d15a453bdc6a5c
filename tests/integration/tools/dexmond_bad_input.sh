#!/usr/bin/env bash
# dexmond on bad input, never a crash: replay logs with truncated, garbage and oversized
# lines (tests/data/bad_logs/mixed.log, a gzip cut in the middle, random bytes between good
# lines, a 1 MiB line) are read as far as they go with every bad line counted (STATUS
# malformed_lines and frames_total against this script's own count with the grammar of
# host/include/dexmon/can/candump_line.hpp as an extended regular expression) and exit 0,
# the cut gzip 1 (it could not be read to its end: tests/py/test_replay_exit_status.py;
# a log that is nothing but garbage: tests/py/test_replay_not_candump.py); a missing log and
# YAMLs with bad values (tests/data/config_bad/, a few of them: tests/unit/test_config.cpp
# has all) exit 2 with one message naming the file, the line marked "# BAD" and the field;
# SIGHUP with a bad YAML keeps the old configuration and the daemon running; a good one with
# another channel prefix moves the messages there from the reload on.
# Exit statuses are checked to be 0 or 2, never >= 128 (a signal).
# Nothing here needs a CAN bus, so it runs on the host, natively, from pytest
# (tests/py/test_dexmond_bad_input.py), not in the VM: it would cost two minutes there.
# usage: tests/integration/tools/dexmond_bad_input.sh   (TAP lines; exit 1 if any failed)
set -euo pipefail
source "$(dirname "$0")/../lib.sh"
source "$DXM_ROOT/tests/integration/tools/dexmond_lib.sh"
dexmond=$DXM_OUT/bin/dexmond
require_file "$dexmond"
url=$(dxm_lcm_url 3)
bad=$DXM_ROOT/tests/data/config_bad
cfg=$T/good.yaml
dxm_config "$cfg"

# Bad logs, made here: a recording's gzip cut short, the end of a gzip file read as text
# (binary, NULs, rare newlines) between good lines, a 1 MiB line between good ones.
cp "$DXM_ROOT/tests/data/bad_logs/mixed.log" "$T/mixed.log"
head -c 60000 "$DXM_ROOT/tests/data/tank_synthetic.log.gz" > "$T/truncated.log.gz"
(zcat "$DXM_ROOT/tests/data/tank_synthetic.log.gz" || true) | head -n 4000 > "$T/good4k.log"
{
  head -n 2000 "$T/good4k.log"
  tail -c 65536 "$DXM_ROOT/tests/data/tank_synthetic.log.gz"  # binary, NULs
  echo
  tail -n 2000 "$T/good4k.log"
} > "$T/garbage.log"
{
  head -n 2000 "$T/good4k.log"
  printf '(1765000000.600000) can0 181#'; head -c 1048576 /dev/zero | tr '\0' 'A'; echo
  tail -n 2000 "$T/good4k.log"
} > "$T/oversized.log"
# The grammar: blanks around a line (b) and between its fields (w), the stamp, the interface,
# an id (3 digits <= 7FF, 4..7, 8 below 40000000) with a body (data of 0..8 bytes, raw DLC
# after 8, remote with its length, FD of 0..64 bytes) or a CAN XL frame, a direction.
b=$' \t\r'
w=$' \t'
h='[0-9A-Fa-f]'
id="[0-7]$h{2}|$h{4,7}|[0-3]$h{7}"
body="($h{2}){0,7}|($h{2}){8}(_[9A-Fa-f])?|[Rr]([0-7]|8(_[9A-Fa-f])?)?|#$h($h{2}){0,64}"
xl="$h{2}[0-7]$h{2}#$h{2}:$h{2}:$h{8}#($h{2})*"
frame_re="^[$b]*\\([0-9]{1,12}\\.[0-9]{1,9}\\)[$w]+[^$b]{1,64}[$w]+(($id)#($body)|$xl)([$w]+[RTrt])?[$b]*\$"
ignored_re="^[$b]*\$|^[$b]*DROPCOUNT:"

checks=()
for f in mixed.log truncated.log.gz garbage.log oversized.log; do
  path=$T/$f
  rc=0
  # dexmond's own record of what it published: lossless, however busy the machine.
  "$dexmond" --replay "$path" --fast --exit-at-end --config "$cfg" --lcm-url "$url" --record "$T/$f.rec.lcmlog" \
    2> "$T/$f.err" || rc=$?
  want=0
  [ "$f" = truncated.log.gz ] && want=1
  tap_is "$f: dexmond reads it as far as it goes and exits $want" "$rc" "$want"
  text() { case $f in *.gz) zcat -q "$path" 2> /dev/null || true ;; *) cat "$path" ;; esac; }
  good=$(text | LC_ALL=C grep -acE "$frame_re" || true)
  badn=$(text | LC_ALL=C grep -acvE "$frame_re|$ignored_re" || true)  # a cut last line counts too
  echo "# $f: $good frame lines, $badn other lines; dexmond: $(grep -o 'end of log.*' "$T/$f.err" || echo '-')"
  ((${#checks[@]} == 0)) || checks+=(::)
  checks+=(status --name "$f" --log "$T/$f.rec.lcmlog" --source "replay:$path" --malformed "$badn" --frames "$good")
done
rc=0
"$dexmond" --replay "$T/no_such.log" --config "$cfg" --lcm-url "$url" 2> "$T/missing.err" || rc=$?
tap_is "missing log: exit 2" "$rc" 2
tap_check "missing log: the message names the file" grep -q "$T/no_such.log" "$T/missing.err"

# Bad YAMLs: file:line of the "# BAD" line and the key written on it.
for name in not_a_number unknown_field wrong_length unknown_oil ratio_negative critical_above_warning; do
  y=$bad/$name.yaml
  [ -r "$y" ] || { tap_not_ok "$name.yaml exists" "missing $y"; continue; }
  line=$(grep -n '# BAD' "$y" | head -n 1 | cut -d: -f1)
  key=$(grep '# BAD' "$y" | head -n 1 | sed -E 's/^ *([A-Za-z0-9_]+):.*/\1/')
  rc=0
  "$dexmond" --replay "$T/mixed.log" --config "$y" --lcm-url "$url" 2> "$T/$name.err" || rc=$?
  tap_is "$name.yaml: exit 2" "$rc" 2
  tap_check "$name.yaml: one message naming $name.yaml:$line and field '$key'" \
    bash -c "[ \$(wc -l < '$T/$name.err') = 1 ] && grep -qE '$name\\.yaml:$line: ([A-Za-z0-9_]+\\.)*$key' '$T/$name.err'"
done
# The URDF the YAML points to is broken: the message names the URDF.
rc=0
"$dexmond" --replay "$T/mixed.log" --config "$bad/urdf_not_xml.yaml" --lcm-url "$url" 2> "$T/urdf.err" || rc=$?
tap_is "urdf_not_xml.yaml: exit 2" "$rc" 2
tap_check "urdf_not_xml.yaml: the message names the URDF file" grep -q 'not_xml\.urdf' "$T/urdf.err"

# hup_refused WHAT LINE PATTERN: a SIGHUP with the live YAML as it is now is refused, the log
# line (waited for by LINE) naming PATTERN and keeping the previous configuration; dexmond runs on.
hup_refused() {
  kill -HUP "$hup"
  wait_for_line 30 "$T/hup.err" "$2" || true
  tap_check "SIGHUP with $1: refused, the previous configuration kept" \
    grep -qE "SIGHUP: $3.*keeping the previous configuration" "$T/hup.err"
  local alive=0
  kill -0 "$hup" 2> /dev/null && alive=1
  tap_is "SIGHUP with $1: dexmond still running" "$alive" 1
}

live=$T/live.yaml
cp "$cfg" "$live"
bg_start "$dexmond" --replay "$DXM_ROOT/tests/data/tank_synthetic.log.gz" --config "$live" --lcm-url "$url" \
  --record "$T/hup.rec.lcmlog" 2> "$T/hup.err"
hup=$BG_PID
wait_for_line 60 "$T/hup.err" 'started' || true
# A bad YAML: the message names the field.
sed "s|^urdf: .*|urdf: $DXM_ROOT/host/config/deepsea_arm.urdf|" "$bad/not_a_number.yaml" > "$live"
hup_refused "a bad YAML" 'SIGHUP' '.*rho_w_kg_m3'
# A valid YAML that reads the bus another way (bus.protocol dbc): refused whole, as the
# adapter is made at start.
dxm_config "$live" 's|^  protocol: dexmon.*|  protocol: dbc|' \
  "s|^  # dbc: .*|  dbc: $DXM_ROOT/examples/dbc/vendor_arm.dbc|" \
  "s|^  # signal_map: .*|  signal_map: $DXM_ROOT/examples/dbc/vendor_arm_map.yaml|"
"$DXM_OUT/bin/dexmon" config --check "$live" > /dev/null 2>&1 && valid=1 || valid=0
tap_is "bus.protocol dbc YAML: dexmon config --check accepts it" "$valid" 1
hup_refused "another bus.protocol" 'apply at start' 'bus.protocol, bus.canopen, bus.dbc and bus.signal_map apply at start'
# SIGHUP with a good YAML naming other channels: the LCM thread takes the new prefix in
# queue order, so what is published after the reload goes there, and nothing before it.
dxm_config "$live" 's|^  channel_prefix: .*|  channel_prefix: DEXMON2_|'
kill -HUP "$hup"
wait_for_line 30 "$T/hup.err" 'reloaded' || true
sleep 1.5
rc=0
bg_stop "$hup" TERM || rc=$?
tap_is "SIGHUP with a bad YAML, then a good one: SIGTERM stops it with 0" "$rc" 0

rc=0
"$DXM_PYTHON" "$DXM_ROOT/tests/integration/tools/dexmond_check.py" "${checks[@]}" || rc=$?
tap_is "bad input: dexmond_check.py exits 0" "$rc" 0
cat > "$T/prefix.py" << 'EOF'
import sys
sys.path.insert(0, sys.argv[2])
from dexmond_check import read_log
old, new = read_log(sys.argv[1], "DEXMON_"), read_log(sys.argv[1], "DEXMON2_")
last_old = max(t for t, _ in old["DEXTERITY"])
first_new = min(t for t, _ in new["DEXTERITY"])
print(f"# reload: {len(new['DEXTERITY'])} DEXTERITY and {len(new['STATUS'])} STATUS on DEXMON2_*; "
      f"the last on DEXMON_ {(first_new - last_old) / 1e3:.1f} ms before the first on DEXMON2_")
sys.exit(0 if len(new["DEXTERITY"]) >= 100 and len(new["STATUS"]) >= 1 and last_old < first_new else 1)
EOF
tap_check "SIGHUP with a new channel prefix: DEXTERITY and STATUS on DEXMON2_* after the reload, none on DEXMON_* after it" \
  "$DXM_PYTHON" "$T/prefix.py" "$T/hup.rec.lcmlog" "$DXM_ROOT/tests/integration/tools"
tap_done
