#!/usr/bin/env bash
# Debian packages of the vehicle image for the host and both boards (docs/building.md
# "Packages"): configures build/release, build/aarch64 and build/armhf (or reuses them), builds
# only the packaged programs, runs `cpack -G DEB` in each and checks the result with
# toolchain/check_packages.sh. dist/ then holds
#   traverse-vehicle_<version>_amd64.deb  traverse-vehicle_<version>_arm64.deb
#   traverse-vehicle_<version>_armhf.deb
# Usage: toolchain/package.sh [PRESET...]   (default: release aarch64 armhf)
set -euo pipefail
cd "$(dirname "$0")/.."

presets=()
for arg in "$@"; do
  case "$arg" in
    -h | --help)
      sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//'
      exit 0
      ;;
    release | aarch64 | armhf) presets+=("$arg") ;;
    *) echo "package.sh: unknown preset or option '$arg' (try --help)" >&2; exit 2 ;;
  esac
done
[ ${#presets[@]} -gt 0 ] || presets=(release aarch64 armhf)

# What the packages hold: every program with an install() rule (toolchain/cmake/TraversePackaging.cmake).
targets=(traverse-vehicle)

bash toolchain/setup.sh
jobs=$(nproc)
start=$(date +%s)
mkdir -p dist
rm -f dist/traverse-vehicle_*.deb
for preset in "${presets[@]}"; do
  echo "=== $preset ($(( $(date +%s) - start )) s) ==="
  cmake --preset "$preset" >/dev/null
  cmake --build --preset "$preset" -j "$jobs" --target "${targets[@]}"
  (cd "build/$preset" && cpack -G DEB)
done
echo "=== check ($(( $(date +%s) - start )) s) ==="
arches=()
for preset in "${presets[@]}"; do
  case $preset in
    release) arches+=("$(dpkg --print-architecture)") ;;
    aarch64) arches+=(arm64) ;;
    armhf) arches+=(armhf) ;;
  esac
done
bash toolchain/check_packages.sh dist/ "${arches[@]}"
