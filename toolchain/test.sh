#!/usr/bin/env bash
# All the tests, as CI runs them (.ci/run calls exactly this): set up what is missing, then
#   1. host debug build with AddressSanitizer + UndefinedBehaviorSanitizer, every test;
#   2. ThreadSanitizer build, the concurrency tests;
#   3. aarch64 cross build, every test under qemu-aarch64;
#   4. armhf cross build, every test under qemu-arm;
#   5. the parser fuzzers (clang, libFuzzer with ASan+UBSan), each for a bounded time;
#   6. formatting check with clang-format.
# Stops at the first failure with a non-zero exit. Usage: toolchain/test.sh [--quick] (host only).
set -euo pipefail
cd "$(dirname "$0")/.."

quick=0
for arg in "$@"; do
  case "$arg" in
    --quick) quick=1 ;;
    -h | --help)
      sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'
      exit 0
      ;;
    *) echo "test.sh: unknown option '$arg' (try --help)" >&2; exit 2 ;;
  esac
done

bash toolchain/setup.sh
jobs=$(nproc)
start=$(date +%s)
step() { echo; echo "=== $* ($(( $(date +%s) - start )) s) ==="; }

# run_preset PRESET [LABEL]: configure, build, test. With a label, only the tests carrying it are
# built and run (each test is one binary named like its target).
run_preset() {
  local preset=$1 label=${2:-}
  step "configure and build: $preset${label:+ (tests labelled $label)}"
  cmake --preset "$preset" >/dev/null
  if [ -n "$label" ]; then
    mapfile -t targets < <(ctest --preset "$preset" -L "$label" -N | sed -n 's/^ *Test *#[0-9]*: //p')
    cmake --build --preset "$preset" -j "$jobs" --target "${targets[@]}"
    step "tests: $preset (label $label)"
    ctest --preset "$preset" -j "$jobs" -L "$label"
  else
    cmake --build --preset "$preset" -j "$jobs"
    step "tests: $preset"
    ctest --preset "$preset" -j "$jobs"
  fi
}

run_preset debug
if [ "$quick" = 0 ]; then
  run_preset tsan concurrency
  run_preset aarch64
  run_preset armhf
  run_preset fuzz fuzz  # only the fuzz targets: the rest of the tree is built and tested above
fi

step "formatting (clang-format)"
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  mapfile -t sources < <(git ls-files '*.cpp' '*.hpp')
else
  mapfile -t sources < <(find firmware_like drivers perception mapping planning sim ocu tests bench \
    -name '*.cpp' -o -name '*.hpp')
fi
clang-format --dry-run -Werror "${sources[@]}"
echo "clang-format: ${#sources[@]} files formatted correctly"

step "all tests passed"
