# Helpers of the dexmond integration tests (test_dexmond_*.sh) and the demo, on top of
# tests/integration/lib.sh: a private LCM URL, a YAML copy, starting dexmond + lcm-logger,
# and waiting until a busy process has worked off its backlog. Source after lib.sh.

source "$DXM_ROOT/tests/integration/tools/cpu_layout.sh"

# A udpm URL on a port of its own (nothing else in the run publishes there), with a socket
# buffer that holds seconds of dexmond's traffic.
dxm_lcm_url() {  # [port offset]
  echo "udpm://239.255.76.67:$((7720 + ${1:-0} + $$ % 40))?ttl=0&recv_buf_size=8388608"
}

# DEXMON_ITEST_STRETCH=K (default 1): replay K times slower than real time, for a machine
# too busy for the VM to keep up (dexmond, canplayer and lcm-logger each need a large share
# of an emulated CPU at 500 sample sets/s). The YAML's time constants are stretched by the
# same K (SYNC period, pressure and node timeouts, every alarm's on/off delay, the viscosity
# estimator's memory), so dexmond sees the recording exactly as in real time but for
# q-double-dot, which comes out K times smaller (the checks compare with dexmon eval on the
# published q-double-dot; the estimator's acceleration limit is divided by K).
# Inside the TCG micro-VM the default is 2: at 1000 LCM messages/s an emulated CPU is used up
# by dexmond's publishing and lcm-logger's receiving alone (lcm-logger then drops silently
# from a ~400-message user-space ring); on a host with vcan it is 1.
STRETCH=${DEXMON_ITEST_STRETCH:-$([ "${DEXMON_VM:-}" = 1 ] && echo 2 || echo 1)}

# dxm_config OUT [sed expressions...]: the shipped YAML with an absolute urdf path and the
# unauthenticated ALARM_ACK applied (commands.legacy_ack: these tests acknowledge with
# dxm_ack_agent), edited, its time constants stretched by STRETCH. live.lag_bound_s is 60 s:
# the emulated CPU of the VM runs seconds behind the bus, and these tests count every set's
# evaluation, so dexmond must not shed sets here (test_monitor_lag tests the shedding).
dxm_config() {
  local out=$1
  shift
  local e=(-e "s|^urdf: .*|urdf: $DXM_ROOT/host/config/deepsea_arm.urdf|" -e "s|^  legacy_ack: false|  legacy_ack: true|"
    -e "s|^  lag_bound_s: [0-9.]*|  lag_bound_s: 60|")
  for x in "$@"; do e+=(-e "$x"); done
  sed "${e[@]}" "$DXM_ROOT/host/config/deepsea_arm.yaml" |
    awk -v k="$STRETCH" '
      k != 1 && match($0, /^ *(sync_period_s|pressure_stale_s|node_lost_s|on_delay_s|off_delay_s|time_constant_s|max_accel_rad_s2): *[0-9.eE+-]+/) {
        split(substr($0, RSTART, RLENGTH), kv, ":")
        v = kv[2] + 0
        f = kv[1] ~ /max_accel_rad_s2/ ? 1 / k : k
        $0 = kv[1] ": " sprintf("%.6g", v * f) substr($0, RSTART + RLENGTH)
      }
      { print }' > "$out"
}

# dxm_log IN OUT: the log to replay, timestamps stretched by STRETCH (IN itself when 1).
dxm_log() {
  if [ "$STRETCH" = 1 ]; then
    ln -sf "$1" "$2"
  else
    awk -v k="$STRETCH" -F'[(.)]' '/^\(/ { us = $2 * 1000000 + $3; if (!n++) t0 = us
      t = t0 + int((us - t0) * k + 0.5); printf "(%d.%06d)%s\n", int(t / 1000000), t % 1000000, substr($0, index($0, ")") + 1) }' \
      "$1" > "$2"
  fi
}

# udp_errors: "RcvbufErrors InErrors" of the kernel's UDP counters (/proc/net/snmp). A full
# socket buffer shows in both; InErrors also counts every datagram dexmond's socket filter
# drops (all but ALARM_ACK: host/src/publish/udpm_filter.hpp), so only RcvbufErrors means loss.
udp_errors() {
  awk '/^Udp:/ && !h { for (i = 2; i <= NF; i++) col[$i] = i; h = 1; next }
       /^Udp:/ { print $col["RcvbufErrors"], $col["InErrors"] }' /proc/net/snmp
}

# tx_packets IFACE: frames sent on IFACE so far (vcan counts what canplayer put on the bus).
tx_packets() { cat "/sys/class/net/$1/statistics/tx_packets"; }

# dxm_start NAME CONFIG URL [dexmond args...]: lcm-logger into $T/NAME.lcmlog and dexmond on
# $iface, which records every message it publishes into $T/NAME.rec.lcmlog (its --record: the
# lossless record the checks count on; lcm-logger is the peer on the network, which may miss
# some when it lags); waits until dexmond's first STATUS is in lcm-logger's log. Sets
# LOGGER_PID, DAEMON_PID, and the bus counters dxm_stop starts from. 1 if they do not come up.
dxm_start() {
  local name=$1 cfg=$2 url=$3
  shift 3
  UDP0=$(udp_errors)
  TX0=$(tx_packets "$iface") BACKLOG0=$(backlog_drops) LOGGER_URL=$url
  bg_start "${PIN_LOG[@]}" lcm-logger -q -f --flush-interval=200 --lcm-url="$url" "$T/$name.lcmlog" > "$T/$name.logger" 2>&1
  LOGGER_PID=$BG_PID
  bg_start "${PIN_RX[@]}" "$DXM_OUT/bin/dexmond" --config "$cfg" --lcm-url "$url" --record "$T/$name.rec.lcmlog" "$@" 2> "$T/$name.err"
  DAEMON_PID=$BG_PID
  wait_for 90 grep -qa DEXMON_STATUS "$T/$name.lcmlog" || return 1
  lcm_logger_dispatch_first "$LOGGER_PID"
}

# dxm_replay NAME LOG IFACE: canplayer (pinned) as a TAP check, with its duration and the
# frames the CPU backlogs dropped meanwhile as comments.
dxm_replay() {
  local name=$1 log=$2 iface=$3 n t0 d0
  n=$(grep -c '^(' "$log")
  d0=$(backlog_drops)
  t0=$(date +%s.%N)
  tap_check "$name: canplayer replays the $n frames" "${PIN_TX[@]}" "$DXM_ROOT/vcan_scripts/replay.sh" "$log" "$iface"
  echo "# $name: replay took $(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }') s" \
       "(recording $(awk -F'[(.)]' 'NR == 1 { a = $2 + $3 / 1e6 } END { printf "%.1f", $2 + $3 / 1e6 - a }' "$log") s)," \
       "$(($(backlog_drops) - d0)) frames dropped at the CPU backlogs"
}

# logger_stop PID URL LOG: stop lcm-logger once it has written all it got: a probe published
# on URL after what it must keep is in LOG (it handles messages in arrival order and flushes
# at a message 200 ms after its last flush, so probes go out 0.3 s apart).
logger_stop() {
  local pid=$1 url=$2 log=$3
  _logged_probe() {
    "$DXM_TOOLS/lcm_pub_dexterity" -u "$url" -c "DXM_PROBE_$$" -n 1 > /dev/null 2>&1
    nap 0.3
    grep -qa "DXM_PROBE_$$" "$log"
  }
  wait_for 60 _logged_probe || echo "# no probe in lcm-logger's log $log after 60 s"
  bg_stop "$pid" INT || true
}

# dxm_caught_up NAME TIMEOUT_S: until dexmond has taken in every frame the bus carried since
# dxm_start (its own STATUS in its record says so: frames_total + kernel drops = vcan's TX count
# less what the CPU backlogs dropped); the STATUS as a TAP comment; 1 on timeout.
dxm_caught_up() {
  local name=$1 max=$2 want got
  want=$(($(tx_packets "$iface") - TX0 - ($(backlog_drops) - BACKLOG0)))
  if got=$("$DXM_TOOLS/dxm_status_wait" "$T/$name.rec.lcmlog" DEXMON_STATUS "$want" "$max"); then
    echo "# $name: dexmond's record: $got (of the $want frames on the bus)"
  else
    echo "# $name: dexmond had not taken in the $want frames after $max s"
    return 1
  fi
}

# dxm_stop NAME: stop dexmond once it has taken in every frame the bus carried since
# dxm_start (its own STATUS in its record says so: frames_total + kernel drops = vcan's TX
# count less what the CPU backlogs dropped), then lcm-logger once it has written all it got:
# a probe published after dexmond's exit is in its file (it handles messages in arrival order
# and flushes at a message 200 ms after its last flush, so probes go out 0.3 s apart). No
# guess from CPU use: a busy VM makes an idle process look busy. dexmond's exit status in
# DAEMON_RC; the last line of its stderr and the waits go to TAP comments.
dxm_stop() {
  local name=$1 t0=$SECONDS
  dxm_caught_up "$name" 240 || true
  DAEMON_RC=0
  bg_stop "$DAEMON_PID" TERM 60 || DAEMON_RC=$?
  logger_stop "$LOGGER_PID" "$LOGGER_URL" "$T/$name.lcmlog"
  echo "# $(tail -n 1 "$T/$name.err")"
  echo "# $name: stopped after $((SECONDS - t0)) s; UDP RcvbufErrors/InErrors before $UDP0, after $(udp_errors);" \
       "lcm-logger said: $(tr '\n' ' ' < "$T/$name.logger" | tail -c 300)"
}
