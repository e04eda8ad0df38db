#!/usr/bin/env bash
# `traverse replay` (docs/recording.md; issue 28): a lockstep recording of smoke replayed with
# --check reports every output of every replayable node identical (the determinism claim made
# testable), SP1 included, run again on every camera pair it grabbed; with one node's parameter
# changed (--config: the follower's top speed, then SP1's stereo matcher) it reports the first
# difference, on that node's output, exit 4; --step prints the channels each release changed; a
# node that reads devices is refused; pairs thinned to one a second leave SP1 stood in for, and
# the replay says why; with --share, `traverse peek` sees the replay.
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
# SP1 ran again on its recorded pairs (every pair it grabbed, as many as the recorder counted),
# and its outputs were among those compared.
for eye in sp1_left sp1_right; do
  pairs=$(node -e "const c=require('$out/r.counts.json'); console.log(c.channels.find(x=>x.topic==='$eye.pair').recorded)")
  [ "$pairs" -gt 0 ] || { echo "FAIL: no $eye pairs recorded"; exit 1; }
  grep -q "^$eye: on its $pairs recorded camera pairs$" "$out/same.log" ||
    { echo "FAIL: $eye was not replayed on its $pairs pairs"; exit 1; }
  grep -q "^every output identical: .*[(, ]$eye [1-9][0-9]*[,)].*; $eye read $pairs pairs" "$out/same.log" ||
    { echo "FAIL: $eye's outputs were not compared, or it did not read all $pairs pairs"; exit 1; }
done

# A replay with one config file edited (NAME FILE SED_EXPRESSION EDITED_LINE): exit 4, and the
# first difference on $NAME.log must match the given pattern (grep -E).
first_difference() {
  local name=$1 file=$2 edit=$3 edited=$4 pattern=$5 status=0
  cp -r config "$out/config_$name"
  sed -i "$edit" "$out/config_$name/$file"
  grep -q "$edited" "$out/config_$name/$file" || { echo "FAIL: no edit of $file"; exit 1; }
  "$traverse" replay "$out/r.mcap" --check --config "$out/config_$name" > "$out/$name.log" || status=$?
  cat "$out/$name.log"
  [ "$status" = 4 ] || { echo "FAIL: exit $status with $file edited, expected 4"; exit 1; }
  grep -Eq "^first difference: $pattern" "$out/$name.log" ||
    { echo "FAIL: the first difference is not the one $file's edit makes"; exit 1; }
}
# The follower's top speed: the follower's output differs first.
first_difference follower follower.toml 's/^max_speed_mps = 1.3$/max_speed_mps = 0.9/' \
  "^max_speed_mps = 0.9" "t [0-9.]+ s, channel [a-z0-9_.]+ \(.*written by follower\): message"
# SP1's stereo matcher (its uniqueness ratio): one of SP1's outputs, with its channel and field.
first_difference stereo stereo.toml 's/^uniqueness_ratio = 15 /uniqueness_ratio = 40 /' \
  "^uniqueness_ratio = 40 " \
  "t [0-9.]+ s, channel sp1_(left|right)\.[a-z]+ \([A-Za-z]+, written by sp1_(left|right)\): message [0-9]+, field [a-z_]+"

printf '\n\nq\n' | "$traverse" replay "$out/r.mcap" --step --nodes wm1,follower > "$out/step.log"
cat "$out/step.log"
grep -q "t 0.002 s: .*drive.command" "$out/step.log" ||
  { echo "FAIL: --step did not show the follower's first drive command"; exit 1; }
status=0
"$traverse" replay "$out/r.mcap" --nodes pose 2> "$out/refused.log" || status=$?
[ "$status" = 1 ] && grep -q "reads devices" "$out/refused.log" ||
  { echo "FAIL: pose was not refused"; exit 1; }

# Pairs thinned to one a second: SP1 is stood in for, the replay says why in one line, every
# other node still replays identical, and --nodes sp1_left is refused with that reason.
"$traverse" run --course smoke --runs 1 --fresh --quiet --out "$out/thin" --record "$out/thin.mcap" \
  --record-pair-period 1 > "$out/thin_run.log"
"$traverse" replay "$out/thin.mcap" --check > "$out/thin.log"
cat "$out/thin.log"
grep -q "^sp1_left, sp1_right stood in for: the recording holds at most one pair per 1 s (pair_period_s), not every pair SP1 grabbed$" \
  "$out/thin.log" || { echo "FAIL: the thinned recording did not say why SP1 is stood in for"; exit 1; }
grep -q "^every output identical: " "$out/thin.log" || { echo "FAIL: the thinned replay differs"; exit 1; }
if grep -q "sp1_left [0-9]" "$out/thin.log"; then echo "FAIL: SP1 was compared"; exit 1; fi
status=0
"$traverse" replay "$out/thin.mcap" --nodes sp1_left 2> "$out/thin_refused.log" || status=$?
[ "$status" = 1 ] && grep -q "sp1_left cannot be replayed: the recording holds at most one pair per 1 s" \
  "$out/thin_refused.log" || { echo "FAIL: sp1_left was not refused on thinned pairs"; exit 1; }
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
