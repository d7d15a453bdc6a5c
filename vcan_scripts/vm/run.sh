#!/usr/bin/env bash
# Run a command as root inside the CAN micro-VM (QEMU/TCG, Debian kernel, host root over 9p,
# vcan0 up, lo with multicast) for hosts whose kernel has no CAN; exit with its status.
#
# usage: vcan_scripts/vm/run.sh [--timeout S] [--reason-file F] [--] CMD [ARGS...]
#   Runs CMD in the current directory; its stdout/stderr stream to ours; stdin is /dev/null.
#   The host root is READ-ONLY in the guest; /tmp, /run, /var/tmp are tmpfs. Write results
#   to $DEXMON_VM_SHARE (a per-run directory under build/vm/runs, visible on the host while
#   the run lasts; removed afterwards unless DEXMON_VM_KEEP=1).
#   Passed in: PATH PYTHONPATH LCM_DEFAULT_URL OUT BUILD SAN LANG LC_ALL TZ and every DEXMON_*;
#   set in the guest: DEXMON_VM=1, DEXMON_VM_SHARE, DEXMON_VM_KERNEL (modprobe -d DIR MODULE).
# Exit: CMD's status; 124 if the run timed out (--timeout, or DEXMON_VM_TIMEOUT, default 600);
#   125 if the VM did not boot or set up (reason on stderr as "vm-run: ..." and in F).
# Inside the VM already (DEXMON_VM=1) it just runs CMD. DEXMON_VM_VERBOSE=1 prints boot times;
# DEXMON_VM_SMP (2) and DEXMON_VM_MEM_MB (1024) size the guest; DEXMON_VM_KARGS adds kernel
# arguments, DEXMON_VM_QEMU_ARGS QEMU arguments (split on spaces). DEXMON_VM_ACCEL (tcg): KVM
# guests hang on this machine (verified: no console output, killed by the timeout).
set -euo pipefail
# All in one function: bash parses it whole before running, so editing this file while a
# run is in flight cannot change what that run executes.
main() {
  here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
  root=$(cd "$here/../.." && pwd)
  timeout_s=${DEXMON_VM_TIMEOUT:-600}
  reason_file=
  while (($#)); do
    case $1 in
      --timeout) timeout_s=$2; shift 2 ;;
      --reason-file) reason_file=$2; shift 2 ;;
      --) shift; break ;;
      -*) echo "vm-run: unknown option $1" >&2; exit 2 ;;
      *) break ;;
    esac
  done
  (($#)) || { echo "usage: $0 [--timeout S] [--reason-file F] [--] CMD [ARGS...]" >&2; exit 2; }
  [ "${DEXMON_VM:-}" = 1 ] && exec "$@"

  fail() {  # VM-level failure: not the command's
    echo "vm-run: $*" >&2
    [ -z "$reason_file" ] || echo "$*" > "$reason_file"
    exit 125
  }

  build=${BUILD:-build}
  case $build in /*) ;; *) build=$root/$build ;; esac
  vmdir=$build/vm
  kdir=$vmdir/kernel
  initrd=$vmdir/initramfs.cpio.gz

  # The image is normally built by make (vcan_scripts/build.mk); build it if missing or stale.
  if [ ! -f "$kdir/.stamp" ]; then
    "$here/fetch_kernel.sh" "$vmdir" >&2 || fail "cannot fetch the VM kernel"
  fi
  if [ ! -f "$initrd" ] || [ "$here/init" -nt "$initrd" ] || [ "$here/mkinitramfs.sh" -nt "$initrd" ] ||
     [ "$kdir/.stamp" -nt "$initrd" ]; then
    "$here/mkinitramfs.sh" "$kdir" "$initrd" >&2 || fail "cannot build the VM initramfs"
  fi
  command -v qemu-system-x86_64 > /dev/null || fail "qemu-system-x86_64 not installed"

  # Each run holds a lock on its dir while QEMU lives (QEMU inherits the fd). Sweep the dirs
  # of runs killed with -9: older than 10 min and unlocked.
  mkdir -p "$vmdir/runs"
  for d in $(find "$vmdir/runs" -mindepth 1 -maxdepth 1 -name 'run.*' -mmin +10 2> /dev/null); do
    [ -f "$d/.lock" ] && flock -n "$d/.lock" true && rm -rf "$d"
  done
  # Its physical path: the guest mounts the share there in the host root, where a symlink on
  # the way (build/vm linked to another checkout's) would point outside it.
  run=$(cd "$(mktemp -d "$vmdir/runs/run.XXXXXX")" && pwd -P)
  exec {lock_fd}> "$run/.lock"
  flock "$lock_fd"
  share=$run/share
  mkdir -p "$share"
  [[ ! "$share$here" =~ [[:space:]] ]] || fail "paths with spaces are not supported: $share"

  pids=()
  cleanup() {
    for p in "${pids[@]}"; do kill "$p" 2> /dev/null || true; done
    ((${#pids[@]} == 0)) || wait "${pids[@]}" 2> /dev/null || true
    [ "${DEXMON_VM_KEEP:-}" = 1 ] && echo "vm-run: kept $run" >&2 || rm -rf "$run"
  }
  trap cleanup EXIT
  trap 'exit 130' INT TERM

  {
    for v in PATH PYTHONPATH LCM_DEFAULT_URL OUT BUILD SAN LANG LC_ALL TZ $(compgen -e | grep '^DEXMON_' || true); do
      [ -z "${!v+x}" ] || printf 'export %s=%q\n' "$v" "${!v}"
    done
    printf 'export DEXMON_VM=1 DEXMON_VM_SHARE=%q DEXMON_VM_KERNEL=%q\n' "$share" "$kdir"
    printf 'DEXMON_VM_PWD=%q\n' "$PWD"
    printf 'DEXMON_VM_CMD=('; printf '%q ' "$@"; printf ')\n'
  } > "$share/job.sh"

  # The guest's ttyS1/ttyS2 arrive on FIFOs that cat forwards to our stdout/stderr. QEMU's
  # pipe chardev writes P.out and reads P.in (with one FIFO it would read back its own output).
  mkfifo "$run/out.in" "$run/out.out" "$run/err.in" "$run/err.out"
  cat "$run/out.out" & pids+=($!); out_pid=$!
  cat "$run/err.out" >&2 & pids+=($!); err_pid=$!

  t0=$(date +%s.%N)
  set +e
  timeout -k 10 "$timeout_s" qemu-system-x86_64 \
    -accel "${DEXMON_VM_ACCEL:-tcg}" -machine pc -cpu max -smp "${DEXMON_VM_SMP:-2}" -m "${DEXMON_VM_MEM_MB:-1024}" \
    -nodefaults -no-user-config -display none -vga none -monitor none -nic none -no-reboot \
    -kernel "$kdir/vmlinuz" -initrd "$initrd" \
    -append "console=ttyS0 quiet panic=-1 mitigations=off ${DEXMON_VM_KARGS:-} dexmon_share=$share dexmon_guest=$here/guest.sh dexmon_repo=$root" \
    -fsdev local,id=r,path=/,security_model=none,readonly=on,multidevs=remap \
    -device virtio-9p-pci,fsdev=r,mount_tag=hostroot \
    -fsdev local,id=p,path="$root",security_model=none,readonly=on,multidevs=remap \
    -device virtio-9p-pci,fsdev=p,mount_tag=repo \
    -fsdev local,id=s,path="$share",security_model=none,multidevs=remap \
    -device virtio-9p-pci,fsdev=s,mount_tag=share \
    -serial file:"$run/console.log" \
    -chardev pipe,id=out,path="$run/out" -serial chardev:out \
    -chardev pipe,id=err,path="$run/err" -serial chardev:err ${DEXMON_VM_QEMU_ARGS:-} &
  qpid=$!
  pids+=("$qpid")  # a TERM to us ends it too (timeout passes the signal on to QEMU)
  wait "$qpid"
  qrc=$?
  set -e
  t1=$(date +%s.%N)
  # Unblock a cat still waiting for a writer (QEMU never started), then let both drain.
  for f in out err; do exec {fd}<> "$run/$f.out"; exec {fd}>&-; done
  wait "$out_pid" "$err_pid" 2> /dev/null || true
  pids=()

  if [ "${DEXMON_VM_VERBOSE:-}" = 1 ]; then
    echo "vm-run: wall $(awk "BEGIN { printf \"%.1f\", $t1 - $t0 }") s; guest uptime at chroot $(cat "$share/booted_s" 2> /dev/null || echo -) s," \
         "ready $(cat "$share/ready_s" 2> /dev/null || echo -) s" >&2
  fi
  if [ ! -f "$share/rc" ]; then
    if ((qrc == 124 || qrc == 137)); then
      echo "vm-run: timed out after $timeout_s s" >&2
      [ -z "$reason_file" ] || echo "timed out after $timeout_s s" > "$reason_file"
      exit 124
    fi
    reason="no exit status from the guest (qemu exit $qrc)"
    if [ ! -f "$share/booted_s" ]; then  # the console's own words: init's error or the panic
      why=$(grep -m2 -E 'dexmon-vm: .*(fail|not set)|Kernel panic' "$run/console.log" 2> /dev/null ||
            grep -v '^$' "$run/console.log" 2> /dev/null | tail -n 3)
      reason="vm did not boot (qemu exit $qrc): $(printf '%s' "$why" | sed 's/^\[ *[0-9.]*\] //' | tr '\n' ' ')"
    fi
    fail "$reason"
  fi
  rc=$(cat "$share/rc")
  if ((rc == 125)) && [ -f "$share/setup_error" ]; then
    fail "vm setup: $(cat "$share/setup_error")"
  fi
  exit "$rc"
}
main "$@"
exit
