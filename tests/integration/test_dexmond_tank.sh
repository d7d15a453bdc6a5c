#!/usr/bin/env bash
# dexmond live on vcan, each tank recording: canplayer -> IFACE -> dexmond --iface -> udpm ->
# lcm-logger -> decoded log (tests/integration/tools/dexmond_check.py). At every pressure
# plateau the published I_mean equals `dexmon eval` for the published state; DEXTERITY_LOW
# warning/critical change exactly when the ISA-18.2 machine driven by the published I_mean
# series and the YAML settings says; dxm_ack_agent's acknowledgements move UNACKED -> ACKED
# and RTN_UNACKED -> NORMAL.
# Real time: the replay keeps the recording's pace (dexmond's clock is the kernel's rx
# time; DEXMON_ITEST_STRETCH=K replays K times slower with the YAML's time constants
# stretched alike, K = 2 by default inside the TCG VM: tests/integration/tools/dexmond_lib.sh). The replayed logs are excerpts (demo/build.mk: plateau rests, the alarm changes)
# joined with continuous counters, ~20 s each; DEXMON_ITEST_FULL=1 replays the whole
# recordings (126 s each) instead.
# usage: test_dexmond_tank.sh [iface]   (default vcan0; run by tests/integration/run.sh)
set -euo pipefail
source "$(dirname "$0")/lib.sh"
iface=${1:-vcan0}
require_iface "$iface"
source "$DXM_ROOT/tests/integration/tools/dexmond_lib.sh"
dexmon=$DXM_OUT/bin/dexmon
agent=$DXM_TOOLS/dxm_ack_agent
for f in "$DXM_OUT/bin/dexmond" "$dexmon" "$agent"; do require_file "$f"; done
url=$(dxm_lcm_url 0)

# DEXTERITY_LOW: ack the warning [1] once it has returned (RTN_UNACKED -> NORMAL) and the
# critical [2] while active (UNACKED -> ACKED); the excerpt of the 22# recording makes each
# of these happen at least once.
rules=(1:1:RTN_UNACKED 1:2:UNACKED)
expect_22=1:UNACKED:threshold,1:RTN_UNACKED:threshold,1:NORMAL:ack,2:UNACKED:threshold,2:ACKED:ack,2:NORMAL:threshold

checks=()
for name in tank_hydraulic_22 tank_hydraulic_10 tank_synthetic; do
  oil=${name#tank_}
  if [ "${DEXMON_ITEST_FULL:-}" = 1 ]; then
    src=$T/$name.full.log
    zcat "$DXM_ROOT/tests/data/$name.log.gz" > "$src"
  else
    src=$DXM_OUT/tests/excerpts/$name.log
    require_file "$src"
  fi
  log=$T/$name.log
  dxm_log "$src" "$log"
  cfg=$T/$name.yaml
  dxm_config "$cfg" "s|^oil: .*|oil: $oil|"
  bg_start "${PIN_TX[@]}" nice -n 5 "$agent" -u "$url" -d 300 -t 900 "${rules[@]}" > "$T/$name.acks" 2> "$T/$name.agent.err"
  agent_pid=$BG_PID
  if ! wait_for 60 grep -q '^ready' "$T/$name.acks" || ! dxm_start "$name" "$cfg" "$url" --iface "$iface"; then
    tap_not_ok "$name: dexmond, lcm-logger and the ack agent start" "$(tail -n 3 "$T/$name.err" "$T/$name.logger")"
    continue
  fi
  nframes=$(grep -c '^(' "$log")
  dxm_replay "$name" "$log" "$iface"
  sleep 1.5  # a final STATUS and any off-delay still running
  dxm_stop "$name"
  tap_is "$name: dexmond stops cleanly on SIGTERM" "$DAEMON_RC" 0
  tap_check "$name: dexmond's stderr names no error" \
    bash -c "! grep -v ' alarm ' '$T/$name.err' | grep -iE 'error|fail|abort'"
  bg_stop "$agent_pid" TERM || true
  ((${#checks[@]} == 0)) || checks+=(::)
  checks+=(tank --name "$name" --log "$T/$name.lcmlog" --config "$cfg" --dexmon "$dexmon" --acks "$T/$name.acks" --frames "$nframes")
  [ "$oil" != hydraulic_22 ] || checks+=(--expect-alarms "$expect_22")
done

if ((${#checks[@]})); then
  rc=0
  "$DXM_PYTHON" "$DXM_ROOT/tests/integration/tools/dexmond_check.py" "${checks[@]}" || rc=$?
  tap_is "dexmond_check.py exits 0" "$rc" 0
fi
tap_done
