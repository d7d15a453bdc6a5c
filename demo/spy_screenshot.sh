#!/usr/bin/env bash
# Screenshot of lcm-spy watching dexmond (doc/lcm-spy.png for the README): dexmond replays
# the 22# excerpt in real time on this host's loopback (LCM udpm, ttl=0, a private port),
# lcm-spy runs under Xvfb with the dexmon types on its class path (as `make spy`), the
# DEXMON_ALARM and DEXMON_DEXTERITY rows are opened (double clicks, xdotool), and at
# 110 MPa, 1 s after DEXTERITY_LOW critical went active, ImageMagick's `import` takes the
# screen.
# usage: demo/spy_screenshot.sh [OUT.png]   (default doc/lcm-spy.png; needs xvfb, xdotool,
#        imagemagick, a built dexmond and the excerpts: make build/default/tests/excerpts/...)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
BUILD=${BUILD:-build}
OUT=${OUT:-$BUILD/default}
png=${1:-doc/lcm-spy.png}
url="udpm://239.255.76.67:$((7600 + $$ % 100))?ttl=0"
log=$OUT/tests/excerpts/tank_hydraulic_22.log
cp_spy=/usr/share/java/lcm.jar:/usr/share/java/jchart2d.jar:$BUILD/lcm/dexmon_types.jar
for f in "$OUT/bin/dexmond" "$log" "$BUILD/lcm/dexmon_types.jar"; do
  [ -e "$f" ] || { echo "spy_screenshot: missing $f" >&2; exit 1; }
done
for c in xvfb-run xdotool import; do
  command -v "$c" > /dev/null || { echo "spy_screenshot: $c not installed" >&2; exit 1; }
done
mkdir -p "$(dirname "$png")"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

cat > "$tmp/run.sh" << EOF
set -u
java -Djava.net.preferIPv4Stack=true -cp '$cp_spy' lcm.spy.Spy --lcm-url='$url' > '$tmp/spy.out' 2>&1 &
spy=\$!
for i in \$(seq 300); do grep -q 'LCM types' '$tmp/spy.out' && break; sleep 0.1; done
'$OUT/bin/dexmond' --replay '$log' --speed 1 --exit-at-end --lcm-url '$url' 2> '$tmp/dexmond.err' &
d=\$!
# Once the first alarm is out, every dexmon channel has a row.
for i in \$(seq 600); do grep -q 'alarm WARNING \[UNACKED\] DEXTERITY_LOW' '$tmp/dexmond.err' && break; sleep 0.05; done
win=\$(xdotool search --name 'LCM Spy' | head -n 1)
xdotool windowsize "\$win" 1280 112 windowmove "\$win" 0 0
sleep 0.5
# The channel table, rows sorted by name, 16 px each under a header: DEXMON_ALARM,
# DEXMON_DEXTERITY, DEXMON_JOINT_STATE, DEXMON_STATUS. Open ALARM and DEXTERITY side by side.
xdotool mousemove --window "\$win" 200 27 click --repeat 2 --delay 120 1
sleep 1
v=\$(xdotool search --name 'DEXMON_ALARM' | head -n 1 || true)
[ -z "\$v" ] || xdotool windowsize "\$v" 560 688 windowmove "\$v" 720 112
xdotool mousemove --window "\$win" 200 43 click --repeat 2 --delay 120 1
sleep 1
v=\$(xdotool search --name 'DEXMON_DEXTERITY' | head -n 1 || true)
[ -z "\$v" ] || xdotool windowsize "\$v" 720 688 windowmove "\$v" 0 112
# Shoot at 110 MPa, 1 s after DEXTERITY_LOW critical went active.
for i in \$(seq 600); do grep -q 'CRITICAL \[UNACKED\] DEXTERITY_LOW' '$tmp/dexmond.err' && break; sleep 0.05; done
sleep 1
# Scroll the field tree down to i_mean_m (after the per-joint and per-axis arrays).
[ -z "\$v" ] || xdotool mousemove --window "\$v" 300 400 click --repeat 15 --delay 30 5
sleep 0.7
import -window root '$tmp/shot.png'
rc=\$?
kill \$d \$spy 2> /dev/null; wait \$spy 2> /dev/null
exit \$rc
EOF
xvfb-run -a -s "-screen 0 1280x800x24" bash "$tmp/run.sh"
# Keep it small for the repository: 8-bit palette PNG.
convert "$tmp/shot.png" -colors 64 -strip "PNG8:$png"
echo "spy_screenshot: $png ($(stat -c %s "$png") bytes); lcm-spy said: $(grep -m1 'LCM types' "$tmp/spy.out" || true)"
