#!/usr/bin/env bash
# `traverse run --course smoke --runs 1 --record r.mcap` (docs/recording.md; issue 28): the run
# is the one without recording (its sim_hash matches a run without --record), allocates nothing
# after start with the recorder on (its deadline misses are printed: CPU time, not asserted), and
# leaves a file that @mcap/core reads in full with the recorder's counts and both eyes' raw camera
# pairs (tests/record/js/check_recording.mjs --pairs); then the file cut at every chunk
# boundary and at random offsets reads up to its last whole chunk with @mcap/core's stream reader
# and with ours (tests/record/js/check_cuts.mjs).
#   record_smoke_test.sh TRAVERSE OUT_DIR
set -euo pipefail
traverse=$1 out=$2
root=$(cd "$(dirname "$0")/../.." && pwd)
js=$root/tests/record/js
rm -rf "$out" && mkdir -p "$out"
cd "$root"
field() { node -e "const r=require('$1'); console.log(r.runs[0]['$2'])"; }

"$traverse" run --course smoke --runs 1 --fresh --quiet --out "$out/plain" > "$out/plain.log"
"$traverse" run --course smoke --runs 1 --fresh --quiet --out "$out/recorded" \
  --record "$out/r.mcap" > "$out/recorded.log"
cat "$out/recorded.log"
plain_hash=$(field "$out/plain/smoke/report.json" sim_hash)
recorded_hash=$(field "$out/recorded/smoke/report.json" sim_hash)
allocations=$(field "$out/recorded/smoke/report.json" allocations_after_start)
misses=$(field "$out/recorded/smoke/report.json" deadline_misses)
# Deadline misses are CPU time measured per cycle (machine speed): printed, not asserted.
echo "sim_hash without recording $plain_hash, with $recorded_hash; allocations after start $allocations; deadline misses $misses"
[ "$plain_hash" = "$recorded_hash" ] || { echo "FAIL: recording changed the run"; exit 1; }
[ "$allocations" = 0 ] || { echo "FAIL: $allocations allocations after start with recording on"; exit 1; }
# Both eyes' raw pairs (sp1_*.pair) are in it, every pair SP1 grabbed, at the run's 256 x 192.
node "$js/check_recording.mjs" --pairs 256x192 "$out/r.counts.json" "$out/r.mcap"
node "$js/check_cuts.mjs" "$out/r.mcap" "$traverse" $((32 * 1024 * 1024))
echo "record_smoke: ok"
