#!/usr/bin/env bash
# The board split in the loop (docs/vehicle.md "The board split"): toolchain/hil.sh --boards 3 on
# the smoke course, traverse-sim and three traverse-vehicle processes (eye0, eye1, planner)
# joined by UDP bridges on the loopback. Asserts what does not depend on the machine's speed: the
# goal reached by the simulator's truth, no allocation after start on any board, drive commands at
# the drive base, clean stops, no bridge datagram refused, each eye's SP1 status received on the
# planner board (the supervisor sees the eye boards' SP1s alive) and the supervisor's command and
# the pose on each eye board.
# Deadline misses are printed, never asserted.
#   hil_smoke_split_test.sh TRAVERSE_SIM TRAVERSE_VEHICLE OUT_DIR
set -euo pipefail
sim=$1 vehicle=$2 out=$3
cd "$(dirname "$0")/../.."
bash toolchain/hil.sh --course smoke --boards 3 --sim "$sim" --vehicle-bin "$vehicle" \
  --out "$out" | tee "$out.last"
python3 - "$out" <<'PY'
import json, re, sys
out = sys.argv[1]
s = json.load(open(f"{out}/summary.json"))
problems = []
if not s["reached_goal"]:
    problems.append("the simulator's truth: goal not reached")
if s["mission"] != "SUCCEEDED":
    problems.append(f"mission {s['mission']}, not SUCCEEDED")
if s.get("boards") != 3:
    problems.append(f"boards {s.get('boards')}, not 3")
if s["allocations_after_start"] != 0:
    problems.append(f"{s['allocations_after_start']} allocations after start")
if s["commands_seen"] <= 0:
    problems.append("no drive command reached the drive base")
if s["bad_commands"] != 0:
    problems.append(f"{s['bad_commands']} drive commands refused by the drive base")
if s["vehicle_exit"] != 0 or s["sim_exit"] != 0:
    problems.append(f"exit codes: vehicle {s['vehicle_exit']}, sim {s['sim_exit']}")
if s["bridge_refused"] != 0:
    problems.append(f"{s['bridge_refused']} bridge datagrams refused")
def accepted(log, channel):
    m = re.search(r"bridge recv " + re.escape(channel) + r"\s+accepted (\d+)", log)
    return int(m.group(1)) if m else 0
# The handshake both ways and the pose: these do not depend on the machine's speed. How many
# stereo batches cross does (a slow debug simulator renders few pairs): printed, not asserted.
planner = open(f"{out}/vehicle-planner.log").read()
for channel in ("sp1_left.status", "sp1_right.status"):
    if accepted(planner, channel) == 0:
        problems.append(f"the planner board received no {channel}")
for eye, sp1 in (("eye0", "sp1_left"), ("eye1", "sp1_right")):
    log = open(f"{out}/vehicle-{eye}.log").read()
    for channel in ("pose.local", f"{sp1}.command"):
        if accepted(log, channel) == 0:
            problems.append(f"board {eye} received no {channel}")
stereo = {c: accepted(planner, c) for c in ("sp1_left.stereo", "sp1_right.stereo")}
print(f"stereo batches at the planner board {stereo} (printed, not asserted)")
print(f"deadline misses {s['deadline_misses']} (printed, not asserted); bridge lost "
      f"{s['bridge_lost']}; wake-up p99.9 {s['wakeup_p999_us']}")
if problems:
    print("FAIL: " + "; ".join(problems))
    sys.exit(1)
print("ok: goal reached by the truth over three boards, 0 allocations after start, "
      f"{s['commands_seen']} commands at the drive base, no bridge datagram refused, clean stop")
PY
