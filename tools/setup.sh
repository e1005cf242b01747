#!/usr/bin/env bash
# Installs every Debian 12 package the project needs. Idempotent; run as root.
set -euo pipefail

packages=(
  build-essential pkg-config cmake ccache git python3
  libeigen3-dev liburdfdom-dev libyaml-cpp-dev libcli11-dev libfmt-dev
  libsundials-dev libode-dev
  libfastrtps-dev libfastcdr-dev fastddsgen
  can-utils libsocketcan-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  # independent oracles used only by tests
  libdart-dev libdart-utils-urdf-dev libdart-external-ikfast-dev
  libvisp-dev
  # plots of the plan and closed-loop runs
  python3-matplotlib
  # real CAN stack for socket-level tests: a Debian kernel booted in QEMU
  qemu-system-x86 busybox-static cpio
  # libFuzzer for the firmware_bridge frame-decoder fuzzers
  clang libclang-rt-14-dev
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  echo "setup: all ${#packages[@]} packages present"
else
  SUDO=""
  [[ $(id -u) -eq 0 ]] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
fi

# Guest kernel (Debian package, extracted, not installed) for the firmware_bridge QEMU tests; cached
# in the build tree so that the build and ctest never download. Elsewhere: FB_GUEST_KERNEL_DIR=DIR here
# and -DFB_GUEST_KERNEL_DIR=DIR for CMake.
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$top/firmware_bridge/tools/fetch_guest_kernel.sh" "${FB_GUEST_KERNEL_DIR:-$top/build/guest-kernel}"
