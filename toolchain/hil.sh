#!/usr/bin/env bash
# Hardware in the loop on the host (docs/vehicle.md "Hardware in the loop"): traverse-sim runs the
# course in real time as the vehicle, traverse-vehicle drives it through the links a real robot
# has (CAN socket, GPS and IMU ptys, both eyes in shared memory), with the course's goal handed
# over as a goal file. Waits for the mission to end (or the time limit), stops both, and writes
# hil/NAME/summary.json, printed as the last line.
#
#   bash toolchain/hil.sh --course NAME [--seconds S] [--size WxH] [--out DIR]
#                         [--sim BIN --vehicle-bin BIN]   (prebuilt binaries: no build)
#
# reached_goal is the simulator's truth, not the controller's opinion. Real-time figures
# (deadline misses, wake-up latency, worst cycles) depend on the machine: they are reported, and
# only a quiet machine's figures mean anything (docs/vehicle.md has ours).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

course="" seconds="" size="256x192" out="" sim_bin="" vehicle_bin="" boards=1
usage() { sed -n '2,13p' "$0" | sed 's/^# \{0,1\}//'; }
while [ $# -gt 0 ]; do
  case $1 in
    --course) course=$2; shift 2 ;;
    --seconds) seconds=$2; shift 2 ;;
    --size) size=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --sim) sim_bin=$2; shift 2 ;;
    --vehicle-bin) vehicle_bin=$2; shift 2 ;;
    --boards) boards=$2; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) echo "hil.sh: unknown option: $1" >&2; usage >&2; exit 2 ;;
  esac
done
[ -n "$course" ] || { echo "hil.sh: --course is required" >&2; usage >&2; exit 2; }
if [ "$boards" != 1 ]; then
  echo "hil.sh: --boards $boards: the board split (UDP bridges between the eye and planner" \
       "boards) is not built yet; only --boards 1 runs" >&2
  exit 2
fi

if [ -z "$sim_bin" ] || [ -z "$vehicle_bin" ]; then
  cmake --preset release >/dev/null
  cmake --build --preset release -j "$(nproc)" --target traverse-sim traverse-vehicle
  sim_bin=build/release/sim/realtime/traverse-sim
  vehicle_bin=build/release/firmware_like/boards/vehicle/traverse-vehicle
fi

out=${out:-hil/$course}
mkdir -p "$out"
out=$(cd "$out" && pwd)
links=$out/links
state=$out/state
rm -rf "$links" "$state"
shm=/traverse-hil-$$-eye  # this run's own segments: two runs at once do not meet

# The course's time limit bounds the wait, unless --seconds says otherwise.
course_file=$course
[ -f "$course_file" ] || course_file=config/courses/$course.toml
[ -f "$course_file" ] || { echo "hil.sh: no course $course (looked for $course_file)" >&2; exit 2; }
limit=$(sed -n 's/^time_limit_s *= *\([0-9.]*\).*/\1/p' "$course_file" | head -1)
seconds=${seconds:-$(( ${limit%.*} + 30 ))}

# The shipped vehicle file, pointed at this run's links and segments.
sed -e "s|/tmp/traverse-sim|$links|g" -e "s|shm:/traverse-sim-eye|shm:$shm|g" \
    -e "s|^config_dir = .*|config_dir = \"$root/config\"|" \
    -e "s|^rate_groups = \"\.\./|rate_groups = \"$root/config/|" \
    config/vehicle/sim.toml > "$out/vehicle.toml"

"$sim_bin" --course "$course" --config config --links "$links" --camera-shm "$shm" \
  --image-size "$size" --summary "$out/sim.json" --status 5 --rt-priority 60 \
  > "$out/sim.log" 2>&1 &
sim_pid=$!
cleanup() { kill -INT "$sim_pid" 2>/dev/null || true; wait "$sim_pid" 2>/dev/null || true; }
trap cleanup EXIT
for _ in $(seq 100); do
  [ -f "$links/goal.toml" ] && [ -S "$links/can.sock" ] && [ -f "$links/eye1.yml" ] && break
  kill -0 "$sim_pid" 2>/dev/null || { cat "$out/sim.log" >&2; exit 1; }
  sleep 0.1
done

vehicle_rc=0
"$vehicle_bin" --vehicle "$out/vehicle.toml" --goal "$links/goal.toml" --state "$state" \
  --start --until-done --seconds "$seconds" --summary "$out/vehicle.json" \
  > "$out/vehicle.log" 2>&1 || vehicle_rc=$?
kill -INT "$sim_pid" 2>/dev/null || true
sim_rc=0
wait "$sim_pid" || sim_rc=$?
trap - EXIT
[ -f "$out/vehicle.json" ] || { tail -20 "$out/vehicle.log" >&2; exit 1; }
[ -f "$out/sim.json" ] || { tail -20 "$out/sim.log" >&2; exit 1; }

python3 - "$course" "$out" "$vehicle_rc" "$sim_rc" <<'EOF'
import json, sys
course, out, vehicle_rc, sim_rc = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
v = json.load(open(f"{out}/vehicle.json"))
s = json.load(open(f"{out}/sim.json"))
summary = {
    "course": course,
    "reached_goal": s["reached_goal"],
    "time_s": s["time_to_goal_s"] if s["reached_goal"] else s["sim_time_s"],
    "mission": v["mission"],
    "deadline_misses": v["deadline_misses"],
    "allocations_after_start": v["allocations_after_start"],
    "wakeup_p999_us": v["wakeup_p999_us"],
    "worst_cycle_us": v["worst_cycle_us"],
    "camera_frames": s["camera_frames"],
    "camera_frames_dropped": v["camera_frames_dropped"],
    "camera_frames_skipped_by_sim": s["camera_frames_skipped"],
    "bumps": s["bumps"],
    "commands_seen": s["commands_seen"],
    "bad_commands": s["bad_commands"],
    "vehicle_exit": vehicle_rc,
    "sim_exit": sim_rc,
}
text = json.dumps(summary)
open(f"{out}/summary.json", "w").write(text + "\n")
print(text)
EOF
