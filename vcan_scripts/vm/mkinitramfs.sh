#!/usr/bin/env bash
# Build the micro-VM's initramfs: busybox-static, vcan_scripts/vm/init, and the
# virtio-pci + 9p modules (with their dependencies, in load order, decompressed).
#
# usage: mkinitramfs.sh KERNEL_DIR OUT.cpio.gz     (KERNEL_DIR from fetch_kernel.sh)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
kdir=${1:?usage: mkinitramfs.sh KERNEL_DIR OUT}
out=${2:?usage: mkinitramfs.sh KERNEL_DIR OUT}
ver=$(cat "$kdir/VERSION")
mdir=$kdir/lib/modules/$ver
busybox=/bin/busybox
[[ $(ldd "$busybox" 2>&1 || true) == *"not a dynamic"* ]] ||
  { echo "mkinitramfs: $busybox is not static (install busybox-static)" >&2; exit 1; }

# What the guest needs to mount the host root: virtio PCI transport and 9p over it.
WANT=(virtio_pci 9pnet_virtio 9p)

# modules.dep lists a module's dependencies so that loading them right to left works.
declare -A seen=()
order=()
path_of() {  # module name -> path relative to mdir (names use - or _ interchangeably)
  local n=${1//-/[-_]}
  n=${n//_/[-_]}
  grep -E "(^|/)${n}\.ko(\.(xz|zst|gz))?:" "$mdir/modules.dep" | head -n1 | cut -d: -f1
}
add() {
  local p=$1 line deps i
  [ -n "${seen[$p]:-}" ] && return 0
  line=$(grep -E "^${p//./\\.}:" "$mdir/modules.dep")
  read -r -a deps <<< "${line#*:}"
  for ((i = ${#deps[@]} - 1; i >= 0; i--)); do add "${deps[i]}"; done
  seen[$p]=1
  order+=("$p")
}
for m in "${WANT[@]}"; do
  p=$(path_of "$m")
  [ -n "$p" ] || { echo "mkinitramfs: module $m not in $mdir/modules.dep" >&2; exit 1; }
  add "$p"
done

stage=$(mktemp -d "${out%/*}/.initramfs.XXXXXX")
trap 'rm -rf "$stage" "$stage.cpio.gz"' EXIT
mkdir -p "$stage"/{bin,sbin,dev,proc,sys,newroot,lib/modules}
cp "$busybox" "$stage/bin/busybox"
install -m 0755 "$here/init" "$stage/init"
: > "$stage/lib/modules/load.list"
for p in "${order[@]}"; do
  base=$(basename "$p"); name=${base%%.ko*}
  case $p in
    *.ko.xz)  xz -dc "$mdir/$p" ;;
    *.ko.zst) zstd -qdc "$mdir/$p" ;;
    *.ko.gz)  gzip -dc "$mdir/$p" ;;
    *.ko)     cat "$mdir/$p" ;;
  esac > "$stage/lib/modules/$name.ko"
  echo "$name" >> "$stage/lib/modules/load.list"
done
# The kernel opens /dev/console for /init before anything is mounted.
mknod -m 600 "$stage/dev/console" c 5 1
(cd "$stage" && find . -mindepth 1 | LC_ALL=C sort | cpio -o -H newc -R 0:0 --quiet) |
  gzip -1 > "$stage.cpio.gz"
mv "$stage.cpio.gz" "$out"  # atomic: a VM booting meanwhile reads the old or the new one
echo "mkinitramfs: $out: $(tr '\n' ' ' < "$stage/lib/modules/load.list")" >&2
