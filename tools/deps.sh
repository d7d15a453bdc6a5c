#!/usr/bin/env bash
# Install what dexmon needs on Debian 12, and only what is missing: apt packages
# (as root) and the Python test tools in a virtual environment under build/venv.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build}

APT_PKGS=(
  build-essential pkg-config
  libeigen3-dev liburdfdom-dev libyaml-cpp-dev         # model
  liblcm-dev liblcm-bin liblcm-java libjchart2d-java   # LCM, lcm-gen, lcm-logger, lcm-spy
  default-jdk                                          # javac for the type jar; lcm-spy's window needs
                                                       # the full JRE's AWT (libawt_xawt.so), not -headless
  libcmocka-dev                                        # unit tests
  zlib1g-dev                                           # dexmond: .gz candump logs
  libssl-dev                                           # operator commands: HMAC-SHA256, RAND_bytes (libcrypto)
  libsqlite3-dev                                       # the alarm journal (SQLite, WAL)
  can-utils iproute2 kmod                              # canplayer, candump, ip link, modprobe
  qemu-system-x86 busybox-static cpio zstd xz-utils    # CAN micro-VM on kernels without vcan
  gcc-arm-none-eabi libnewlib-arm-none-eabi            # make firmware-arm (Cortex-M4)
  clang libclang-rt-14-dev libfuzzer-14-dev            # make fuzz, SAN=1
  clang-format                                         # make format; make test checks it
  valgrind                                             # heap and instruction counts in bench/soak
  python3-venv python3-dev                             # build/venv
  xvfb xauth                                           # lcm-spy under Xvfb; xvfb-run needs xauth (a Recommends)
  procps                                               # sysctl: the VM guest raises its socket limits
  xdotool imagemagick                                  # screenshots (import): lcm-spy test, demo/spy_screenshot.sh
  junit4                                               # unit tests of the lcm-spy plugins' model (spy/test)
  chromium                                             # dexmon report: the report test renders the HTML headless
  python3-numpy python3-matplotlib                     # dexmon report and the plotters run with Debian's python3
  time                                                 # /usr/bin/time: the report test's peak RSS
  man-db                                               # test_installed: man renders the installed man pages
  debhelper lintian                                    # make deb (dpkg-buildpackage, dh) and its check
)

missing=()
for p in "${APT_PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if ((${#missing[@]})); then
  if [ "$(id -u)" != 0 ]; then
    echo "deps: missing Debian packages: ${missing[*]} (run 'make deps' as root)" >&2
    exit 1
  fi
  echo "deps: installing ${missing[*]}"
  apt-get update -q
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

venv=$BUILD/venv
req=tests/requirements.txt
if [ ! -x "$venv/bin/python" ]; then
  echo "deps: creating $venv"
  /usr/bin/python3 -m venv "$venv"
fi
want=$(sha256sum < "$req")
if [ "$want" != "$(cat "$venv/.requirements.sha256" 2>/dev/null)" ]; then
  echo "deps: pip install -r $req"
  "$venv/bin/pip" install -q --disable-pip-version-check -r "$req"
  echo "$want" > "$venv/.requirements.sha256"
fi
