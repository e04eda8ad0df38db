#!/usr/bin/env bash
# A hardware-in-the-loop run on smoke with recording on (toolchain/hil.sh --record; docs/
# recording.md): the vehicle image records through its [record] table in real time, the mission
# still reaches the goal with no allocation after start, and @mcap/core reads the file in full
# with the recorder's counts (tests/record/js/check_recording.mjs). Deadline misses and drops are
# printed, never asserted: a loaded CI machine is no board. Then the file replayed (docs/
# recording.md "The vehicle image's recordings"): --check is refused, naming what a real-time
# recording lacks; without it the nodes replay approximately to the end.
#   record_hil_test.sh TRAVERSE_SIM TRAVERSE_VEHICLE TRAVERSE OUT_DIR
set -euo pipefail
sim=$1 vehicle=$2 traverse=$3 out=$4
root=$(cd "$(dirname "$0")/../.." && pwd)
cd "$root"
rm -rf "$out" && mkdir -p "$out"
bash toolchain/hil.sh --course smoke --sim "$sim" --vehicle-bin "$vehicle" --out "$out" \
  --record "$out/h.mcap" | tee "$out.last"
grep '^recorded' "$out/vehicle.log"
node -e "
const s = JSON.parse(require('fs').readFileSync('$out/summary.json', 'utf8'));
console.log('deadline misses', s.deadline_misses, '(reported only)');
if (!s.reached_goal) { console.log('FAIL: the goal was not reached'); process.exit(1); }
if (s.allocations_after_start !== 0) { console.log('FAIL: allocations after start'); process.exit(1); }
"
node tests/record/js/check_recording.mjs "$out/h.counts.json" "$out/h.mcap"
status=0
"$traverse" replay "$out/h.mcap" --check > "$out/check.log" 2>&1 || status=$?
cat "$out/check.log"
[ "$status" = 1 ] && grep -q "needs what each node read in each cycle" "$out/check.log" ||
  { echo "FAIL: --check of a real-time recording was not refused with its reason (exit $status)"; exit 1; }
"$traverse" replay "$out/h.mcap" > "$out/replay.log" 2>&1 ||
  { cat "$out/replay.log"; echo "FAIL: the approximate replay failed"; exit 1; }
cat "$out/replay.log"
grep -q "^approximate: a recording of traverse-vehicle (real time)" "$out/replay.log" ||
  { echo "FAIL: the replay did not say it is approximate"; exit 1; }
echo "record_hil: ok"
