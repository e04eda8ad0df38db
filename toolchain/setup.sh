#!/usr/bin/env bash
# Installs every Debian 12 package that Traverse needs to build, test, cross-build and benchmark.
# Idempotent: packages already present are left alone, and apt is not touched when nothing is missing.
# Run as root (or with sudo available).
set -euo pipefail

packages=(
  # host build
  build-essential cmake ninja-build ccache clang-format pkg-config
  # libraries (header-only or host-only where noted)
  libgtest-dev libgmock-dev googletest  # unit tests; /usr/src/googletest is rebuilt for cross targets
  libbenchmark-dev                      # bench/ (host only)
  libtomlplusplus-dev                   # config files (used header-only, so cross builds need no arm libs)
  libeigen3-dev                         # fixed-size linear algebra (header-only)
  libcli11-dev                          # command lines (header-only)
  # OpenCV for cameras, calibration and image I/O (host builds; see docs/camera.md for the boards)
  libopencv-dev
  # fuzzing the parsers (tests/fuzz): clang with libFuzzer and the sanitizer runtimes
  clang libclang-rt-14-dev
  # cross builds and running their tests under emulation
  g++-aarch64-linux-gnu g++-arm-linux-gnueabihf qemu-user
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi

echo "setup: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "setup: done"
