#!/usr/bin/env bash
# `traverse replay` (docs/recording.md; issue 28): a lockstep recording of smoke replayed with
# --check reports every output of every replayable node identical (the determinism claim made
# testable); with one node's parameter changed (--config: the follower's top speed) it reports
# the first difference, on that node's output, exit 4; --step prints the channels each release
# changed; a node that reads devices is refused; with --share, `traverse peek` sees the replay.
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
# The operator station's way in: with --share the replay's channels are in shared memory as a
# live vehicle's, and `traverse peek` (through a vehicle file naming that instance) sees the
# stepped replay write them.
instance=replay$$
sed -e "s|^instance = \"\"|instance = \"$instance\"|" -e "s|^config_dir = .*|config_dir = \"$root/config\"|" \
    -e "s|^rate_groups = \"\.\./|rate_groups = \"$root/config/|" config/vehicle/sim.toml \
    > "$out/vehicle.toml"
mkfifo "$out/steps"
"$traverse" replay "$out/r.mcap" --step --share "$instance" < "$out/steps" > "$out/share.log" 2>&1 &
replay=$!
exec 7> "$out/steps"
for _ in $(seq 300); do
  [ -e "/dev/shm/traverse-vehicle.pose.local.$instance" ] && break
  sleep 0.1
done
"$traverse" peek --vehicle "$out/vehicle.toml" --channel pose.local --seconds 2 > "$out/peek.log" 2>&1 &
peek=$!
sleep 0.5
for _ in $(seq 300); do echo >&7; sleep 0.005; done
wait "$peek" || true
echo q >&7
exec 7>&-
wait "$replay" || true
cat "$out/peek.log"
grep -q "peek: [1-9][0-9]* new messages on pose.local" "$out/peek.log" ||
  { echo "FAIL: peek saw nothing of the shared replay"; exit 1; }
echo "record_replay: ok"
