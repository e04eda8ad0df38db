#!/usr/bin/env bash
# The whole fault matrix in hardware in the loop (docs/faults.md), one run at a time: every
# traverse-sim fault kind (tests/hil/hil_fault_test.sh), the disk filling up under a save
# (hil_disk_full_test.sh, needs root), the simulator killed and restarted
# (hil_device_loss_test.sh) and the controller killed and restarted (hil_restart_test.sh).
# Prints one line per row, with what was not met, and writes OUT/results.md, the table that
# docs/faults.md carries as the last results. About 7 minutes in real time.
#
#   bash toolchain/faults.sh [--out DIR] [--sim BIN --vehicle-bin BIN]   (default out: hil/faults)
set -uo pipefail
cd "$(dirname "$0")/.."
out=hil/faults sim_bin="" vehicle_bin=""
while [ $# -gt 0 ]; do
  case $1 in
    --out) out=$2; shift 2 ;;
    --sim) sim_bin=$2; shift 2 ;;
    --vehicle-bin) vehicle_bin=$2; shift 2 ;;
    -h|--help) sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "faults.sh: unknown option: $1" >&2; exit 2 ;;
  esac
done
if [ -z "$sim_bin" ] || [ -z "$vehicle_bin" ]; then
  cmake --preset release >/dev/null || exit 1
  cmake --build --preset release -j "$(nproc)" --target traverse-sim traverse-vehicle || exit 1
  sim_bin=build/release/sim/realtime/traverse-sim
  vehicle_bin=build/release/firmware_like/boards/vehicle/traverse-vehicle
fi
mkdir -p "$out"
out=$(cd "$out" && pwd)
results=$out/results.md
{
  echo "| row | result | what the test printed |"
  echo "|---|---|---|"
} > "$results"
failures=0
row() {  # row NAME SCRIPT ARGS...: runs one test, keeps its output, adds a table line
  local name=$1 script=$2
  shift 2
  local rc=0
  bash "tests/hil/$script" "$sim_bin" "$vehicle_bin" "$out/$name" "$@" > "$out/$name.txt" 2>&1 || rc=$?
  local verdict=pass
  [ "$rc" = 0 ] || verdict=FAIL
  [ "$rc" = 77 ] && verdict=skipped
  [ "$verdict" = FAIL ] && failures=$(( failures + 1 ))
  local notes
  notes=$(grep -E '^(ok:|FAIL:|NOT MET|SKIP:|reported:|[a-z-]+: \{)' "$out/$name.txt" | tr '\n' ' ' |
          sed 's/|/\\|/g' | cut -c1-900)
  echo "| $name | $verdict | $notes |" >> "$results"
  echo "faults.sh: $name: $verdict" >&2
}
for kind in can-silence can-busoff gps-silence gps-jump imu-garbage camera-frozen-left cameras-lost; do
  row "$kind" hil_fault_test.sh "$kind"
done
row disk-full hil_disk_full_test.sh
# Row names stay clear of the words the tests look for in their logs ("restarted", "LOST").
row sim-kill hil_device_loss_test.sh
row controller-kill hil_restart_test.sh
echo "faults.sh: $failures failed; table in $results" >&2
cat "$results"
[ "$failures" = 0 ]
