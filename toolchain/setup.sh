#!/usr/bin/env bash
# Installs every Debian 12 package that Traverse needs to build, test, cross-build and benchmark.
# Idempotent: packages already present are left alone, and apt is not touched when nothing is missing.
# Run as root (or with sudo available).
set -euo pipefail

packages=(
  # host build
  build-essential cmake ninja-build ccache clang-format pkg-config
  python3                               # toolchain/hil.sh and the HIL tests read JSON summaries
  rt-tests                              # cyclictest: toolchain/soak.sh measures the machine's own wake-up latency
  # libraries (header-only or host-only where noted)
  libgtest-dev libgmock-dev googletest  # unit tests; /usr/src/googletest is rebuilt for cross targets
  libbenchmark-dev                      # bench/ (host only)
  libtomlplusplus-dev                   # config files (used header-only, so cross builds need no arm libs)
  libeigen3-dev                         # fixed-size linear algebra (header-only)
  libcli11-dev                          # command lines (header-only)
  libgeographiclib-dev geographiclib-tools  # UTM conversion (static library); GeoConvert for tests
  libboost-graph-dev                    # bench/: Boost Graph Library's A* as the planner's peer
  # OpenCV for cameras, calibration and image I/O (host builds; see docs/camera.md for the boards)
  libopencv-dev
  opencv-doc                            # OpenCV's sample data: all 13 stereo_calib chessboard pairs (tests/tools)
  zlib1g-dev                            # `traverse sim snapshot` writes palette PNGs (OpenCV cannot)
  libsodium-dev                         # operator command MACs (docs/security.md); boards link it too
  libzstd-dev liblz4-dev                # the recorder's chunk compression (docs/recording.md); boards too
  # the operator station (ocu/, host only): HTTP and WebSocket, JSON, and the browser its tests drive
  libcivetweb-dev nlohmann-json3-dev chromium
  # fuzzing the parsers (tests/fuzz): clang with libFuzzer and the sanitizer runtimes
  clang libclang-rt-14-dev
  # cross builds and running their tests under emulation
  g++-aarch64-linux-gnu g++-arm-linux-gnueabihf qemu-user
)

# GeographicLib is not multi-arch co-installable, so the boards' static library is unpacked from
# Debian's arm64 and armhf packages into /opt/traverse-cross/<triple> (see toolchain/cross-common.cmake).
cross_libs() {
  # Libraries the boards link that have no multiarch package installed on the host: unpacked from
  # Debian's arm packages (dpkg-deb -x, no install) into /opt/traverse-cross/<triple>, which
  # toolchain/cross-common.cmake searches. libsodium: operator command MACs (docs/security.md);
  # libzstd and liblz4: the recorder's chunk compression (docs/recording.md).
  local arch triple root pkg marker
  for arch in arm64 armhf; do
    case $arch in arm64) triple=aarch64-linux-gnu ;; armhf) triple=arm-linux-gnueabihf ;; esac
    root=/opt/traverse-cross/$triple
    for pkg in libgeographiclib-dev libsodium-dev libsodium23 libzstd-dev liblz4-dev; do
      case $pkg in
        libgeographiclib-dev) marker=libGeographicLib.a ;;
        libsodium-dev) marker=libsodium.a ;;
        libsodium23) marker=libsodium.so.23 ;;
        libzstd-dev) marker=libzstd.a ;;
        liblz4-dev) marker=liblz4.a ;;
      esac
      [ -e "$root/usr/lib/$triple/$marker" ] && continue
      echo "setup: unpacking $pkg:$arch into $root"
      if ! dpkg --print-foreign-architectures | grep -qx "$arch"; then
        $SUDO dpkg --add-architecture "$arch"
        need_update=1
      fi
      if [ "${need_update:-0}" = 1 ]; then
        $SUDO apt-get update -qq
        need_update=0
      fi
      local tmp
      tmp=$(mktemp -d)
      chmod 777 "$tmp"
      (cd "$tmp" && apt-get download -qq "$pkg:$arch")
      $SUDO mkdir -p "$root"
      $SUDO dpkg-deb -x "$tmp"/"$pkg"_*_"$arch".deb "$root"
      rm -rf "$tmp"
    done
  done
}

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
else
  echo "setup: installing ${missing[*]}"
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
cross_libs

# The operator station's JavaScript (ocu/package.json, pinned by ocu/package-lock.json): the MAC
# library the page loads and the real clients its tests drive. Node and npm come from Debian only
# when the machine has none: a node already on the PATH (another source, another version) is
# kept, never replaced by apt. `npm ci` runs when node_modules is missing or was installed from
# another lock file (its hash is kept beside the modules).
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  echo "setup: installing Debian's nodejs and npm (no node or npm on the PATH)"
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends nodejs npm
fi
# npm ci in FOLDER (relative to the checkout) unless its node_modules came from this lock file.
npm_install() {
  local dir lock_hash
  dir=$(cd "$(dirname "$0")/../$1" && pwd)
  lock_hash=$(sha256sum "$dir/package-lock.json" | cut -d' ' -f1)
  if [ "$(cat "$dir/node_modules/.traverse-lock-sha256" 2>/dev/null)" != "$lock_hash" ]; then
    echo "setup: npm ci in $1/ (node $(node --version))"
    (cd "$dir" && npm ci --no-audit --no-fund --loglevel=error)
    echo "$lock_hash" > "$dir/node_modules/.traverse-lock-sha256"
  else
    echo "setup: $1/node_modules matches its package-lock.json"
  fi
}
npm_install ocu
# The recorder tests' independent MCAP reader (tests/record/js/package.json, pinned by its lock
# file): Foxglove's @mcap/core and @mcap/support.
npm_install tests/record/js
echo "setup: done"
