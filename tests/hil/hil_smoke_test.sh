#!/usr/bin/env bash
# CI's hardware-in-the-loop smoke test (docs/vehicle.md "Hardware in the loop"): toolchain/hil.sh
# on the smoke course with the binaries of this build. Asserts only what does not depend on the
# machine's speed: the simulator's truth says the goal was reached, no allocation after start,
# the drive commands reached BG0's peer and none was refused, both programs stopped cleanly.
# With TRAVERSE given, a second process (`traverse peek`) reads WM1's surface and the left eye's
# image from shared memory while the vehicle image drives, and must see new messages on both.
# Deadline misses and latencies are printed, never asserted: a loaded CI machine is no board.
#   hil_smoke_test.sh TRAVERSE_SIM TRAVERSE_VEHICLE OUT_DIR [TRAVERSE]
set -euo pipefail
sim=$1 vehicle=$2 out=$3 traverse=${4:-}
cd "$(dirname "$0")/../.."
mkdir -p "$out"
rm -f "$out/vehicle.log" "$out.peek-surface" "$out.peek-image"
bash toolchain/hil.sh --course smoke --sim "$sim" --vehicle-bin "$vehicle" --out "$out" |
  tee "$out.last" &
hil=$!
if [ -n "$traverse" ]; then
  for _ in $(seq 300); do
    grep -q '^started' "$out/vehicle.log" 2>/dev/null && break
    sleep 0.1
  done
  # hil.sh's copy of the vehicle file names this run's [ocu] instance.
  "$traverse" peek --vehicle "$out/vehicle.toml" --channel wm1.surface --seconds 3 \
    > "$out.peek-surface" 2>&1 &
  "$traverse" peek --vehicle "$out/vehicle.toml" --channel sp1_left.image --seconds 3 \
    > "$out.peek-image" 2>&1 || true
  wait $! || true
fi
wait "$hil"
for f in "$out.peek-surface" "$out.peek-image"; do
  [ -z "$traverse" ] || { tail -1 "$f"; grep -Eq '^peek: [1-9][0-9]* new' "$f" ||
    { echo "FAIL: a second process saw nothing new in shared memory ($f)"; cat "$f"; exit 1; }; }
done
python3 - "$out/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
problems = []
if not s["reached_goal"]:
    problems.append("the simulator's truth: goal not reached")
if s["mission"] != "SUCCEEDED":
    problems.append(f"mission {s['mission']}, not SUCCEEDED")
if s["allocations_after_start"] != 0:
    problems.append(f"{s['allocations_after_start']} allocations after start")
if s["commands_seen"] <= 0:
    problems.append("no drive command reached the drive base")
if s["bad_commands"] != 0:
    problems.append(f"{s['bad_commands']} drive commands refused by the drive base")
if s["vehicle_exit"] != 0 or s["sim_exit"] != 0:
    problems.append(f"exit codes: vehicle {s['vehicle_exit']}, sim {s['sim_exit']}")
print(f"deadline misses {s['deadline_misses']} (printed, not asserted); wake-up p99.9 "
      f"{s['wakeup_p999_us']}")
if problems:
    print("FAIL: " + "; ".join(problems))
    sys.exit(1)
print("ok: goal reached by the truth, 0 allocations after start, "
      f"{s['commands_seen']} commands at the drive base, clean stop")
PY
