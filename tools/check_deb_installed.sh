#!/usr/bin/env bash
# tools/check_deb.sh's second root: installs /work/in/dexmon_*.deb with Debian's own packages,
# then runs each command of an installed dexmon as the unprivileged user `diver` in an empty
# directory, with the checkout (/work/project) unreadable to it; then the unit, the conffiles,
# and what `dpkg -r` keeps and `dpkg -P` removes. Every command is printed with its output;
# the exit status is the number of failed checks.
set -uo pipefail
export DEBIAN_FRONTEND=noninteractive
failed=0
check() { # DESCRIPTION COMMAND...: runs it, prints it and its exit status, counts a failure
  local what=$1
  shift
  echo "==> $what"
  echo "\$ $*"
  "$@" 2>&1
  local rc=$?
  echo "(exit $rc)"
  [ "$rc" = 0 ] || { failed=$((failed + 1)); echo "FAILED: $what"; }
}
cd /work/in
check "the package lists" apt-get update -q
check "install the package" apt-get install -y -q ./dexmon_*_amd64.deb
check "what the checks use: man-db, systemd (for systemd-analyze)" \
  apt-get install -y -q --no-install-recommends man-db systemd
chmod 0700 /work/project /work/shared 2>/dev/null
useradd -m diver
work=$(setpriv --reuid=diver --regid=diver --init-groups mktemp -d /tmp/empty.XXXXXX)
as() { # DIR COMMAND...: COMMAND as diver in DIR, a minimal environment
  local dir=$1
  shift
  setpriv --reuid=diver --regid=diver --init-groups env -i PATH=/usr/bin:/bin HOME=/home/diver LANG=C.UTF-8 \
    sh -c 'cd "$0" && exec "$@"' "$dir" "$@"
}
check "the checkout is out of diver's reach" sh -c "! setpriv --reuid=diver --regid=diver --init-groups ls /work/project"
check "dexmon --version" as "$work" dexmon --version
check "dexmond --version" as "$work" dexmond --version
check "dexmon eval" as "$work" dexmon eval --q 0,30,-30,0,45,0 --pressure-mpa 110
check "dexmon config --check" as "$work" dexmon config --check /etc/dexmon/dexmon.yaml
check "dexmon study" as "$work" dexmon study --out s
check "dexmon study's files" as "$work" sh -c 'ls -l s && head -8 s/table2.csv'
check "dexmon study from /" as / dexmon study --no-plot --out "$work/s_from_root"
check "dexmon calibrate" as "$work" dexmon calibrate /usr/share/dexmon/recordings/oil_nominal.log.gz --out c
check "calibration.yaml" as "$work" sh -c 'ls -l c && cat c/calibration.yaml'
check "dexmond --replay" as "$work" dexmond --replay /usr/share/dexmon/recordings/tank_hydraulic_22.log.gz \
  --fast --exit-at-end --record r.lcmlog --lcm-url memq:// --journal j.sqlite
check "dexmon report" as "$work" dexmon report r.lcmlog -o rep
check "the report's files" as "$work" ls -l r.lcmlog rep
check "dexmon alarms report" as "$work" dexmon alarms report --journal j.sqlite --out a
check "the alarm report's files" as "$work" sh -c 'ls -l a && cat a/report.json'
check "man dexmond" as "$work" sh -c 'man -P cat dexmond | head -25'
check "man dexmon.yaml" as "$work" sh -c 'man -P cat dexmon.yaml | head -25'
check "the unit file" ls -l /lib/systemd/system/dexmond.service
check "systemd-analyze verify" systemd-analyze verify /lib/systemd/system/dexmond.service
check "the service's user and state" sh -c 'getent passwd dexmond && ls -ld /var/lib/dexmond'
check "the conffiles" dpkg-query -W -f='${Conffiles}\n' dexmon
check "dpkg -r" dpkg -r dexmon
check "dpkg -r keeps /etc/dexmon and /var/lib/dexmond" ls -ld /etc/dexmon /var/lib/dexmond
check "dpkg -P" dpkg -P dexmon
check "dpkg -P removes /etc/dexmon and /var/lib/dexmond" sh -c '! ls -ld /etc/dexmon /var/lib/dexmond'
echo "check_deb_installed: $failed failed"
exit "$failed"
