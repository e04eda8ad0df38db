#!/usr/bin/env bash
# `traverse replay` (docs/recording.md; issue 28): a lockstep recording of smoke replayed with
# --check reports every output of every replayable node identical (the determinism claim made
# testable); with one node's parameter changed (--config: the follower's top speed) it reports
# the first difference, on that node's output, exit 4; --step prints the channels each release
# changed; a node that reads devices is refused.
#   record_replay_test.sh TRAVERSE OUT_DIR
set -euo pipefail
traverse=$1 out=$2
root=$(cd "$(dirname "$0")/../.." && pwd)
rm -rf "$out" && mkdir -p "$out"
cd "$root"
"$traverse" run --course smoke --runs 1 --fresh --quiet --out "$out/run" --record "$out/r.mcap" \
  > "$out/run.log"
"$traverse" replay "$out/r.mcap" --check | tee "$out/same.log"
grep -q "^every output identical: [1-9][0-9]* messages compared" "$out/same.log" ||
  { echo "FAIL: the replay of the same build differs"; exit 1; }

cp -r config "$out/config"
sed -i 's/^max_speed_mps = 1.3$/max_speed_mps = 0.9/' "$out/config/follower.toml"
grep -q "^max_speed_mps = 0.9" "$out/config/follower.toml" || { echo "FAIL: no edit"; exit 1; }
status=0
"$traverse" replay "$out/r.mcap" --check --config "$out/config" > "$out/changed.log" || status=$?
cat "$out/changed.log"
[ "$status" = 4 ] || { echo "FAIL: exit $status with a changed follower, expected 4"; exit 1; }
grep -q "^first difference: t [0-9.]* s, channel [a-z0-9_.]* (.*written by follower): message" \
  "$out/changed.log" || { echo "FAIL: the first difference is not the follower's"; exit 1; }

printf '\n\nq\n' | "$traverse" replay "$out/r.mcap" --step --nodes wm1,follower > "$out/step.log"
cat "$out/step.log"
grep -q "t 0.002 s: .*drive.command" "$out/step.log" ||
  { echo "FAIL: --step did not show the follower's first drive command"; exit 1; }
status=0
"$traverse" replay "$out/r.mcap" --nodes pose 2> "$out/refused.log" || status=$?
[ "$status" = 1 ] && grep -q "reads devices" "$out/refused.log" ||
  { echo "FAIL: pose was not refused"; exit 1; }
echo "record_replay: ok"
