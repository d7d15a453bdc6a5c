#!/usr/bin/env bash
# Fetch Debian's stock kernel for the CAN micro-VM and unpack it under build/vm/kernel
# (vmlinuz + modules + modules.dep). The .deb is cached in build/vm/deb: fetched once.
#
# usage: fetch_kernel.sh VMDIR        (e.g. build/vm; never touches the host's /boot)
# Writes VMDIR/kernel/{vmlinuz,VERSION,lib/modules/<ver>/...} and VMDIR/kernel/.stamp.
set -euo pipefail
vmdir=${1:?usage: fetch_kernel.sh VMDIR}
mkdir -p "$vmdir/deb"
vmdir=$(cd "$vmdir" && pwd)

# One downloader at a time (several make/run.sh may start together).
exec 9>"$vmdir/.fetch.lock"
flock 9

deb=$(ls "$vmdir"/deb/linux-image-*-amd64_*.deb 2>/dev/null | sort -V | tail -n1 || true)
if [ -z "$deb" ]; then
  # The exact image package the metapackage points at, e.g. linux-image-6.1.0-58-amd64.
  pick() { apt-cache depends linux-image-amd64 2>/dev/null |
           sed -n 's/^ *Depends: \(linux-image-[0-9][^ ]*-amd64\)$/\1/p' | head -n1; }
  pkg=$(pick)
  if [ -z "$pkg" ]; then
    echo "fetch_kernel: apt has no linux-image-amd64; running apt-get update" >&2
    apt-get update -q >&2
    pkg=$(pick)
  fi
  [ -n "$pkg" ] || { echo "fetch_kernel: cannot resolve linux-image-amd64" >&2; exit 1; }
  echo "fetch_kernel: downloading $pkg (cached in $vmdir/deb)" >&2
  tmp=$(mktemp -d "$vmdir/deb/.dl.XXXXXX")
  # apt's sandbox user cannot write here; -o APT::Sandbox::User=root avoids the warning.
  (cd "$tmp" && apt-get download -q -o APT::Sandbox::User=root "$pkg" >&2)
  mv "$tmp"/*.deb "$vmdir/deb/"
  rmdir "$tmp"
  deb=$(ls "$vmdir"/deb/"$pkg"_*.deb)
fi

kdir=$vmdir/kernel
if [ -f "$kdir/.stamp" ] && [ "$(cat "$kdir/.stamp")" = "$(basename "$deb")" ]; then
  exit 0  # already unpacked from this .deb
fi
rm -rf "$kdir.new" && mkdir -p "$kdir.new"
dpkg-deb -x "$deb" "$kdir.new"
ver=$(ls "$kdir.new/lib/modules")
[ -f "$kdir.new/boot/vmlinuz-$ver" ] || { echo "fetch_kernel: no vmlinuz in $deb" >&2; exit 1; }
# The .deb ships no modules.dep (postinst runs depmod); build it for the unpacked tree.
depmod -b "$kdir.new" "$ver"
ln -s "boot/vmlinuz-$ver" "$kdir.new/vmlinuz"
echo "$ver" > "$kdir.new/VERSION"
basename "$deb" > "$kdir.new/.stamp"
rm -rf "$kdir" && mv "$kdir.new" "$kdir"
echo "fetch_kernel: $kdir ready (kernel $ver)" >&2
