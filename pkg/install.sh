#!/usr/bin/env bash
# Installs the files of pkg/install.list (its header says the format) under $DESTDIR$PREFIX, or
# lists them: the one list `make install` and the Debian package are made from.
#   usage: pkg/install.sh install|list LIST    (from the checkout's root)
#   env:   PREFIX (default /usr/local), DESTDIR (default none), OUT (default build/default),
#          BUILD (default build), VERSION (default debian/changelog's)
# list prints each installed file's path (without DESTDIR), one a line, in the list's order.
# install copies each with its mode (directories 0755); without DESTDIR, as root, it then
# creates the service's user and directories as the package's postinst does (systemd-sysusers,
# systemd-tmpfiles, when present).
set -euo pipefail
what=${1:?usage: pkg/install.sh install|list LIST}
list=${2:?usage: pkg/install.sh install|list LIST}
PREFIX=${PREFIX:-/usr/local}
DESTDIR=${DESTDIR:-}
OUT=${OUT:-build/default}
BUILD=${BUILD:-build}
VERSION=${VERSION:-$(sed -n '1{s/.*(//;s/).*//;p;}' debian/changelog)}
PREFIX=${PREFIX%/}

if [ "$PREFIX" = /usr ]; then
  sysconfdir=/etc unitdir=/lib/systemd/system
else
  sysconfdir=$PREFIX/etc unitdir=$PREFIX/lib/systemd/system
fi
bindir=$PREFIX/bin datadir=$PREFIX/share libdir=$PREFIX/lib

expand() { # the {name}s of the list's fields
  local s=$1
  s=${s//\{bindir\}/$bindir}
  s=${s//\{datadir\}/$datadir}
  s=${s//\{docdir\}/$datadir/doc/dexmon}
  s=${s//\{mandir\}/$datadir/man}
  s=${s//\{libdir\}/$libdir}
  s=${s//\{sysconfdir\}/$sysconfdir}
  s=${s//\{unitdir\}/$unitdir}
  s=${s//\{out\}/$OUT}
  s=${s//\{build\}/$BUILD}
  printf '%s' "$s"
}

filter() { # FILTER SOURCE: the file's bytes as installed, on stdout
  case $1 in
    '') cat "$2" ;;
    subst) subst <"$2" ;;
    gzip) gzip -9n <"$2" ;;
    subst+gzip) subst <"$2" | gzip -9n ;;
    *) echo "pkg/install.sh: $list: unknown filter '$1'" >&2; exit 2 ;;
  esac
}
subst() {
  sed -e "s|@BINDIR@|$bindir|g" -e "s|@DATADIR@|$datadir|g" -e "s|@SYSCONFDIR@|$sysconfdir|g" -e "s|@VERSION@|$VERSION|g"
}

put() { # MODE DEST SOURCE FILTER
  local dir=$DESTDIR${2%/*}
  install -d -m 0755 "$dir"
  if [ -z "$4" ]; then
    install -m "$1" "$3" "$DESTDIR$2"
  else
    filter "$4" "$3" >"$DESTDIR$2.tmp"
    chmod "$1" "$DESTDIR$2.tmp"
    mv -f "$DESTDIR$2.tmp" "$DESTDIR$2"
  fi
}

n=0
while read -r mode dest src flt extra; do
  n=$((n + 1))
  case $mode in '' | '#'*) continue ;; esac
  if [ -z "$src" ] || [ -n "${extra:-}" ]; then
    echo "pkg/install.sh: $list:$n: expected MODE DESTINATION SOURCE [FILTER]" >&2
    exit 2
  fi
  dest=$(expand "$dest") src=$(expand "$src")
  shopt -s nullglob
  # shellcheck disable=SC2206 # the source is a glob
  matches=($src)
  shopt -u nullglob
  if ((${#matches[@]} == 0)); then
    echo "pkg/install.sh: $list:$n: $src: no such file (run make first)" >&2
    exit 1
  fi
  for f in "${matches[@]}"; do
    d=$dest
    [ "${dest%/}" = "$dest" ] || d=$dest${f##*/}
    case $what in
      list) echo "$d" ;;
      install) put "$mode" "$d" "$f" "${flt:-}" ;;
      *) echo "pkg/install.sh: install or list, not '$what'" >&2; exit 2 ;;
    esac
  done
done <"$list"

if [ "$what" = install ] && [ -z "$DESTDIR" ] && [ "$(id -u)" = 0 ]; then
  ! command -v systemd-sysusers >/dev/null || systemd-sysusers "$libdir/sysusers.d/dexmond.conf"
  ! command -v systemd-tmpfiles >/dev/null || systemd-tmpfiles --create "$libdir/tmpfiles.d/dexmond.conf"
fi
