#!/usr/bin/env bash
# The measured oil live on vcan (doc/MODEL.md §9): canplayer replays an oil recording onto IFACE,
# dexmond --iface estimates the viscous drag from JOINT_MOTOR, and its own record (--record) is
# checked by tests/integration/tools/oil_check.py against what the recording's .expected says
# the plant did, as tests/py/test_viscous_estimate.py checks the same recordings in
# --replay --fast. By default the first 28 s of the cold-oil recording (the surface plateau's
# motion: the ratio within 5 % of 1.4, OIL_VISCOSITY_DEVIATION raised, SEAL_FRICTION_HIGH
# not); DEXMON_ITEST_FULL=1 replays the four whole recordings (nominal, cold, seal friction
# on joint 2, contamination with the measured viscosity in use), 110 s each.
# At the recording's pace, also in the VM (DEXMON_ITEST_STRETCH=1 unless given): the estimator
# subtracts the rigid-body torque, M q-double-dot among it, and dexmond differentiates q-dot, so a
# stretched replay (q-double-dot K times smaller) biases it: at K = 2 joint 2's doubled seal
# friction read 8.6 N m instead of 10 and joint 6's tiny one 1.5 times its own. Only dexmond's
# record is checked, which misses nothing when the VM lags.
# usage: test_dexmond_oil.sh [iface]   (default vcan0; run by tests/integration/run.sh)
set -euo pipefail
export DEXMON_ITEST_STRETCH=${DEXMON_ITEST_STRETCH:-1}
source "$(dirname "$0")/lib.sh"
iface=${1:-vcan0}
require_iface "$iface"
source "$DXM_ROOT/tests/integration/tools/dexmond_lib.sh"
for f in "$DXM_OUT/bin/dexmond" "$DXM_OUT/bin/dexmon" "$DXM_TOOLS/dxm_status_wait"; do require_file "$f"; done
url=$(dxm_lcm_url 0)
excerpt_s=28

if [ "${DEXMON_ITEST_FULL:-}" = 1 ]; then
  runs=(oil_nominal oil_cold oil_seal_j2 oil_contamination)
else
  runs=(oil_cold)
fi
for name in "${runs[@]}"; do
  src=$T/$name.src.log
  if [ "${DEXMON_ITEST_FULL:-}" = 1 ]; then
    zcat "$DXM_ROOT/tests/data/$name.log.gz" > "$src"
  else # the frames of the first excerpt_s seconds
    zcat "$DXM_ROOT/tests/data/$name.log.gz" |
      awk -v s="$excerpt_s" -F'[(.)]' 'NR == 1 { t0 = $2 } $2 - t0 < s' > "$src"
  fi
  log=$T/$name.log
  dxm_log "$src" "$log"
  cfg=$T/$name.yaml
  edits=()
  [ "$name" != oil_contamination ] || edits+=("s|^  viscosity_source: table |  viscosity_source: measured |")
  dxm_config "$cfg" "${edits[@]}"
  if ! dxm_start "$name" "$cfg" "$url" --iface "$iface"; then
    tap_not_ok "$name: dexmond and lcm-logger start" "$(tail -n 3 "$T/$name.err" "$T/$name.logger")"
    continue
  fi
  dxm_replay "$name" "$log" "$iface"
  dxm_stop "$name"
  tap_is "$name: dexmond stops cleanly on SIGTERM" "$DAEMON_RC" 0
  rc=0 t0=$SECONDS
  "$DXM_PYTHON" "$DXM_ROOT/tests/integration/tools/oil_check.py" --name "$name" --record "$T/$name.rec.lcmlog" \
    --config "$cfg" --stretch "$STRETCH" --end-s "$(awk -F'[(.)]' 'NR == 1 { a = $2 } END { print $2 - a + 1 }' "$src")" ||
    rc=$?
  echo "# $name: oil_check.py took $((SECONDS - t0)) s"
  tap_is "$name: oil_check.py exits 0" "$rc" 0
done
tap_done
