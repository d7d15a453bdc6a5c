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
# same K (SYNC period, pressure and node timeouts, every alarm's on/off delay), so dexmond
# sees the recording exactly as in real time but for q-double-dot, which comes out K times
# smaller (the checks compare with dexmon eval on the published q-double-dot).
# Inside the TCG micro-VM the default is 2: at 1000 LCM messages/s an emulated CPU is used up
# by dexmond's publishing and lcm-logger's receiving alone (lcm-logger then drops silently
# from a ~400-message user-space ring); on a host with vcan it is 1.
STRETCH=${DEXMON_ITEST_STRETCH:-$([ "${DEXMON_VM:-}" = 1 ] && echo 2 || echo 1)}

# dxm_config OUT [sed expressions...]: the shipped YAML with an absolute urdf path, edited,
# its time constants stretched by STRETCH.
dxm_config() {
  local out=$1
  shift
  local e=(-e "s|^urdf: .*|urdf: $DXM_ROOT/host/config/deepsea_arm.urdf|")
  for x in "$@"; do e+=(-e "$x"); done
  sed "${e[@]}" "$DXM_ROOT/host/config/deepsea_arm.yaml" |
    awk -v k="$STRETCH" '
      k != 1 && match($0, /^ *(sync_period_s|pressure_stale_s|node_lost_s|on_delay_s|off_delay_s): *[0-9.eE+-]+/) {
        split(substr($0, RSTART, RLENGTH), kv, ":")
        v = kv[2] + 0
        $0 = kv[1] ": " sprintf("%.6g", v * k) substr($0, RSTART + RLENGTH)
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

# cpu_ticks PID: user + system clock ticks the process has used so far (empty if gone).
cpu_ticks() { awk '{ print $14 + $15 }' "/proc/$1/stat" 2> /dev/null; }

# wait_idle SECONDS PID...: until every PID uses under 35 % of a CPU over half a second
# (dexmond and lcm-logger have worked off what the kernel queued for them: working through a
# backlog takes a whole CPU; an idle dexmond's 10 ms alarm ticks and 100 ms snapshots take
# 5-20 % of the slow VM's); 1 on timeout.
wait_idle() {
  local max=$1 hz end p a b busy
  shift
  hz=$(getconf CLK_TCK)
  end=$(($(date +%s) + max))
  while (($(date +%s) < end)); do
    busy=0
    declare -A t0=()
    for p in "$@"; do t0[$p]=$(cpu_ticks "$p"); done
    sleep 0.5
    for p in "$@"; do
      a=${t0[$p]:-}
      b=$(cpu_ticks "$p")
      [ -n "$a" ] && [ -n "$b" ] || continue
      (((b - a) * 200 > 35 * hz)) && busy=1
    done
    unset t0
    ((busy)) || return 0
  done
  return 1
}

# udp_errors: "RcvbufErrors InErrors" of the kernel's UDP counters (/proc/net/snmp). A full
# socket buffer shows in both; InErrors also counts every datagram dexmond's socket filter
# drops (all but ALARM_ACK: host/src/publish/udpm_filter.hpp), so only RcvbufErrors means loss.
udp_errors() {
  awk '/^Udp:/ && !h { for (i = 2; i <= NF; i++) col[$i] = i; h = 1; next }
       /^Udp:/ { print $col["RcvbufErrors"], $col["InErrors"] }' /proc/net/snmp
}

# dxm_start NAME CONFIG URL [dexmond args...]: lcm-logger into $T/NAME.lcmlog and dexmond on IFACE; waits until dexmond's first STATUS is in the
# log. Sets LOGGER_PID, DAEMON_PID. 1 if they do not come up.
dxm_start() {
  local name=$1 cfg=$2 url=$3
  shift 3
  UDP0=$(udp_errors)
  bg_start "${PIN_LOG[@]}" lcm-logger -q -f --flush-interval=200 --lcm-url="$url" "$T/$name.lcmlog" > "$T/$name.logger" 2>&1
  LOGGER_PID=$BG_PID
  bg_start "${PIN_RX[@]}" "$DXM_OUT/bin/dexmond" --config "$cfg" --lcm-url "$url" "$@" 2> "$T/$name.err"
  DAEMON_PID=$BG_PID
  wait_for 90 grep -qa DEXMON_STATUS "$T/$name.lcmlog"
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

# dxm_stop NAME: let dexmond and the logger drain, stop dexmond (TERM, its exit status in
# DAEMON_RC), then the logger. The last line of dexmond's stderr goes to a TAP comment.
dxm_stop() {
  local name=$1
  wait_idle 40 "$DAEMON_PID" "$LOGGER_PID" || echo "# $name: dexmond/lcm-logger still busy after 40 s (the VM cannot keep up)"
  DAEMON_RC=0
  bg_stop "$DAEMON_PID" TERM || DAEMON_RC=$?
  wait_idle 20 "$LOGGER_PID" || true
  sleep 0.5  # > the logger's flush interval
  bg_stop "$LOGGER_PID" INT || true
  echo "# $(tail -n 1 "$T/$name.err")"
  echo "# $name: UDP RcvbufErrors/InErrors before $UDP0, after $(udp_errors); lcm-logger said: $(tr '\n' ' ' < "$T/$name.logger" | tail -c 300)"
}
