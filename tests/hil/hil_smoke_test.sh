#!/usr/bin/env bash
# CI's hardware-in-the-loop smoke test (docs/vehicle.md "Hardware in the loop"): toolchain/hil.sh
# on the smoke course with the binaries of this build. Asserts only what does not depend on the
# machine's speed: the simulator's truth says the goal was reached, no allocation after start,
# the drive commands reached BG0's peer and none was refused, both programs stopped cleanly.
# Deadline misses and latencies are printed, never asserted: a loaded CI machine is no board.
#   hil_smoke_test.sh TRAVERSE_SIM TRAVERSE_VEHICLE OUT_DIR
set -euo pipefail
sim=$1 vehicle=$2 out=$3
cd "$(dirname "$0")/../.."
bash toolchain/hil.sh --course smoke --sim "$sim" --vehicle-bin "$vehicle" --out "$out" |
  tee "$out.last"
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
