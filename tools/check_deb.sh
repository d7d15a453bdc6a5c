#!/usr/bin/env bash
# The Debian package as an administrator meets it: `make deb` in one fresh Debian 12 root
# (fresh-debian of the shared tools beside the checkout), then in a second fresh root that gets only the .deb,
# tools/check_deb_installed.sh: apt-get install, every command as an unprivileged user in an
# empty directory, the unit, the conffiles, remove and purge.
#   usage (from the project root, as root): tools/check_deb.sh [OUTDIR]   (default build/check_deb)
#   env: CHECK_DEB=FILE skips the first root and checks that .deb instead; FRESH_DEBIAN=PATH
#        the fresh-debian tool (default: shared/tools/fresh-debian in the checkout's parent).
# Prints every command with its output; exit 0 only when both roots passed.
set -euo pipefail
cd "$(dirname "$0")/.."
out=$(realpath -m "${1:-build/check_deb}")
fresh=${FRESH_DEBIAN:-$(dirname "$PWD")/shared/tools/fresh-debian}
deb=${CHECK_DEB:-}
if [ -z "$deb" ]; then
  rm -rf "$out/deb" && mkdir -p "$out/deb"
  FRESH_ROOT=/var/tmp/dexmon-check-deb-build FRESH_OUT="$out/deb" "$fresh" \
    'make deb && cp build/dexmon_*_amd64.deb /work/out/ && ls -l /work/out'
  deb=$(ls "$out"/deb/dexmon_*_amd64.deb)
fi
deb=$(realpath "$deb")
echo "check_deb: $deb, $(stat -c %s "$deb") bytes"
FRESH_ROOT=/var/tmp/dexmon-check-deb-install FRESH_IN="$deb $PWD/tools/check_deb_installed.sh" "$fresh" \
  'bash /work/in/check_deb_installed.sh'
