#!/bin/bash
# Stage 2 of the CAN micro-VM, run by /init inside the chroot (the host's root, read-only):
# load CAN, give lo multicast for LCM, bring up vcan0, then run the job written by run.sh.
#
# usage (by init only): guest.sh SHARE_DIR
# SHARE_DIR/job.sh (from run.sh) exports the env and sets DEXMON_VM_PWD, DEXMON_VM_CMD=(...).
# A setup failure exits 125 and leaves its reason in SHARE_DIR/setup_error.
set -uo pipefail
share=${1:?usage: guest.sh SHARE_DIR}
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../.." && pwd)

fail() { echo "$*" > "$share/setup_error"; echo "dexmon-vm: $*" >&2; exit 125; }
# shellcheck source=/dev/null
source "$share/job.sh" || fail "cannot read $share/job.sh"
kdir=${DEXMON_VM_KERNEL:?job.sh did not set DEXMON_VM_KERNEL}

# Modules come from the unpacked Debian tree (modules.dep built by fetch_kernel.sh).
for m in can can-raw can-bcm can-gw vcan vxcan; do
  modprobe -d "$kdir" "$m" || fail "modprobe -d $kdir $m failed"
done
ip link set lo up multicast on &&
  ip route add 224.0.0.0/4 dev lo || fail "lo multicast setup failed"
# Emulated CPUs are slow and shared: let a reader that falls behind a burst (canplayer -t)
# queue ~10^4 frames instead of dropping them (raise per socket with SO_RCVBUF if needed),
# and the CPU backlog every looped-back CAN frame and LCM datagram goes through (netif_rx,
# 1000 by default) hold 200000, because softirqs lag in a loaded TCG guest.
sysctl -qw net.core.rmem_default=8388608 net.core.rmem_max=33554432 \
  net.core.netdev_max_backlog=200000 || fail "sysctl net.core failed"
# BLAS worker threads spin on 2 emulated CPUs; one thread is faster here.
export OPENBLAS_NUM_THREADS=${OPENBLAS_NUM_THREADS:-1}
"$root/vcan_scripts/setup_vcan.sh" vcan0 > /dev/null || fail "setup_vcan.sh vcan0 failed"
cut -d' ' -f1 /proc/uptime > "$share/ready_s"

cd "$DEXMON_VM_PWD" || fail "cannot cd $DEXMON_VM_PWD"
"${DEXMON_VM_CMD[@]}"
