#!/usr/bin/env bash
# The one entry point of the vcan/LCM integration tests: runs every tests/integration/test_*.sh
# (sorted) on the host if its kernel has vcan, otherwise inside ONE boot of the CAN micro-VM.
#
# usage: tests/integration/run.sh [-k] [NAME_REGEX]  (e.g. `run.sh lcm` runs test_lcm_*.sh)
#   -k / DEXMON_KEEP_TMP=1 keeps each test's temp dir. Every test gets "vcan0" as $1 and
#   prints TAP lines; a script that exits non-zero without a "not ok" line is reported as
#   "not ok - <script> exited N". A VM that cannot boot is "not ok - vm boot: <reason>".
# Env: DEXMON_ITEST_TIMEOUT (per script, s, default 300); DEXMON_VM_TIMEOUT (whole VM, default
# 120 + scripts x per-script timeout: a guard against a hung guest that never cuts a script
# its own timeout would let finish).
# If the VM dies or times out, each script it did not finish gets its own "not ok" line.
set -euo pipefail
# All in one function: bash parses it whole before running, so editing this file while a
# run is in flight cannot change what that run executes.
main() {
  here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
  root=$(cd "$here/../.." && pwd)
  cd "$root"
  if [ "${1:-}" = -k ]; then export DEXMON_KEEP_TMP=1; shift; fi
  filter=${1:-}
  iface=vcan0

  host_has_vcan() {
    local probe=dxmprobe$$
    ip link add dev "$probe" type vcan 2> /dev/null || return 1
    ip link delete dev "$probe"
  }

  # run_here: run the scripts on this kernel (the host's, or the guest's inside the VM).
  run_here() {
    local t name rc out nfail ntap
    if ! out=$(vcan_scripts/setup_vcan.sh "$iface" 2>&1); then
      echo "not ok - setup_vcan.sh $iface"
      echo "#   $out"
      return 1
    fi
    local any=0 status=0
    for t in "$here"/test_*.sh; do
      name=$(basename "$t")
      [ -z "$filter" ] || [[ $name =~ $filter ]] || continue
      any=1
      echo "# $name"
      out=$(mktemp)
      local t0=$SECONDS
      set +e
      timeout -k 5 "${DEXMON_ITEST_TIMEOUT:-300}" bash "$t" "$iface" < /dev/null 2>&1 | tee "$out"
      rc=${PIPESTATUS[0]}
      set -e
      nfail=$(grep -c '^not ok' "$out" || true)
      ntap=$(grep -cE '^(not )?ok\b' "$out" || true)
      rm -f "$out"
      echo "# $name: exit $rc after $((SECONDS - t0)) s"
      if ((rc == 124)); then
        echo "not ok - $name timed out after ${DEXMON_ITEST_TIMEOUT:-300} s"
      elif ((rc != 0 && nfail == 0)); then
        echo "not ok - $name exited $rc"
      elif ((rc == 0 && ntap == 0)); then
        echo "not ok - $name printed no TAP line"
      fi
      ((rc == 0 && ntap > 0)) || status=1
    done
    ((any)) || { echo "not ok - no integration test matches '$filter'"; return 1; }
    return $status
  }

  if [ "${DEXMON_VM:-}" = 1 ] || host_has_vcan; then
    [ "${DEXMON_VM:-}" = 1 ] && echo "# inside the CAN micro-VM ($(uname -r))" || echo "# host kernel has vcan"
    run_here
    exit
  fi

  # No vcan here: boot the micro-VM once and run this same script inside it.
  reason=$(mktemp)
  log=$(mktemp)
  trap 'rm -f "$reason" "$log"' EXIT
  echo "# host kernel has no vcan: running inside the CAN micro-VM"
  set +e
  local scripts=("$here"/test_*.sh)
  vcan_scripts/vm/run.sh --timeout "${DEXMON_VM_TIMEOUT:-$((120 + ${#scripts[@]} * ${DEXMON_ITEST_TIMEOUT:-300}))}" \
    --reason-file "$reason" -- \
    bash tests/integration/run.sh ${filter:+"$filter"} | tee "$log"
  rc=${PIPESTATUS[0]}
  set -e
  if ((rc == 124 || rc == 125)); then
    why=$(cat "$reason" 2> /dev/null)
    why=${why:-vm exit $rc}
    if ((rc == 125)) && ! grep -q 'no exit status' "$reason"; then
      echo "not ok - vm boot: $why"
    else  # timed out, or died while the tests ran
      echo "not ok - vm run: $why"
    fi
    # Name every script the VM took down with it, so the count stays real.
    for t in "$here"/test_*.sh; do
      name=$(basename "$t")
      [ -z "$filter" ] || [[ $name =~ $filter ]] || continue
      grep -q "^# $name: exit" "$log" && continue
      if grep -qx "# $name" "$log"; then
        echo "not ok - $name cut off: $why"
      elif ((rc == 124)) || grep -q '^# inside the CAN micro-VM' "$log"; then
        echo "not ok - $name not run: $why"
      fi
    done
  fi
  exit $rc
}
main "$@"
exit
