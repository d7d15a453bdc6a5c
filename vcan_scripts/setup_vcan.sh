#!/usr/bin/env bash
# Bring up a virtual CAN interface (idempotent): load vcan, add the link if absent, set it up.
# usage: setup_vcan.sh [iface]   (default vcan0; inside the micro-VM the module comes from
#        the unpacked Debian kernel in $DEXMON_VM_KERNEL, via modprobe -d)
set -euo pipefail
iface=${1:-vcan0}

if ! ip link show dev "$iface" > /dev/null 2>&1; then
  if [ ! -d /sys/module/vcan ]; then
    modprobe vcan 2> /dev/null ||
      { [ -n "${DEXMON_VM_KERNEL:-}" ] && modprobe -d "$DEXMON_VM_KERNEL" vcan; } ||
      echo "setup_vcan: cannot load vcan (trying ip link anyway)" >&2
  fi
  ip link add dev "$iface" type vcan
fi
ip -details link show dev "$iface" | grep -qw vcan ||
  { echo "setup_vcan: $iface exists but is not a vcan device" >&2; exit 1; }
ip link set dev "$iface" up
ip -brief link show dev "$iface"
