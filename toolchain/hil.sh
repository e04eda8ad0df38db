#!/usr/bin/env bash
# Hardware in the loop on the host (docs/vehicle.md "Hardware in the loop"): traverse-sim runs the
# course in real time as the vehicle, traverse-vehicle drives it through the links a real robot
# has (CAN socket, GPS and IMU ptys, both eyes in shared memory), with the course's goal handed
# over as a goal file. Waits for the mission to end (or the time limit), stops both, and writes
# hil/NAME/summary.json, printed as the last line.
#
#   bash toolchain/hil.sh --course NAME [--boards 1|3] [--seconds S] [--size WxH] [--out DIR]
#                         [--sim BIN --vehicle-bin BIN]   (prebuilt binaries: no build)
#                         [--ocu PORT [--ocu-bin BIN]] [--keep-running] [--no-start]
#                         [--record FILE.mcap] [--fault KIND@START:DURATION]... [--keep-state DIR]
#
# --record FILE.mcap records the vehicle's channels (docs/recording.md): a [record] table with
# that path in this run's copy of the vehicle file; the counts go to FILE.counts.json.
# --keep-state DIR uses DIR as the vehicle's state folder and keeps what is in it (the map and
# route memories, the colour models of runs before); without it OUT/state starts empty.
# --fault passes a fault to traverse-sim (repeatable; docs/faults.md): a link misbehaves from
# START for DURATION simulated seconds. The summary then carries the simulator's "faults" (how
# the vehicle answered each) and the vehicle log's device and supervisor lines stay in
# OUT/vehicle.log.
#
# --ocu PORT starts the operator station (docs/ocu.md) beside the run, on 127.0.0.1:PORT, until
# the run ends: open http://127.0.0.1:PORT/ or connect Foxglove to ws://127.0.0.1:PORT. The key
# its commands need is the vehicle file's [operator] key_file; hil.sh makes one with
# `traverse-ocu keygen` when it is missing. OUT/ocu.url holds the address once it serves.
# --keep-running keeps the vehicle running after the mission has ended, until --seconds (a
# station's clients still see its channels). --no-start leaves the vehicle idle, wheels held,
# until an operator starts the mission (from the station's page, as on the robot).
#
# --boards 3 runs the board split (docs/vehicle.md "The board split"): three traverse-vehicle
# processes, --board eye0, eye1 and planner, joined by UDP bridges on the loopback; the summary
# merges them (deadline misses and allocations summed, the worst cycle per node).
#
# reached_goal is the simulator's truth, not the controller's opinion: the true position came
# within the goal radius plus three sigma of the course's GPS error (as `traverse run` judges a
# goal; goal_tolerance_m in hil/NAME/sim.json). Real-time figures
# (deadline misses, wake-up latency, worst cycles) depend on the machine: they are reported, and
# only a quiet machine's figures mean anything (docs/vehicle.md has ours).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

course="" seconds="" size="256x192" out="" sim_bin="" vehicle_bin="" boards=1 ocu_port="" ocu_bin="" until_done=--until-done start=--start record=""
usage() { sed -n '2,38p' "$0" | sed 's/^# \{0,1\}//'; }
fault_args=()
keep_state=""
while [ $# -gt 0 ]; do
  case $1 in
    --course) course=$2; shift 2 ;;
    --seconds) seconds=$2; shift 2 ;;
    --size) size=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --sim) sim_bin=$2; shift 2 ;;
    --vehicle-bin) vehicle_bin=$2; shift 2 ;;
    --boards) boards=$2; shift 2 ;;
    --ocu) ocu_port=$2; shift 2 ;;
    --ocu-bin) ocu_bin=$2; shift 2 ;;
    --keep-running) until_done=""; shift ;;
    --no-start) start=""; shift ;;
    --record) record=$2; shift 2 ;;
    --fault) fault_args+=(--fault "$2"); shift 2 ;;
    --keep-state) keep_state=$2; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) echo "hil.sh: unknown option: $1" >&2; usage >&2; exit 2 ;;
  esac
done
[ -n "$course" ] || { echo "hil.sh: --course is required" >&2; usage >&2; exit 2; }
case $boards in
  1) board_names="" ;;
  # The vehicle file's split (config/vehicle/sim.toml [[board]]): the planner board last, since
  # it has the supervisor and so knows when the mission ends.
  3) board_names="eye0 eye1 planner" ;;
  *) echo "hil.sh: --boards $boards: 1 (every node in one process) or 3 (eye0, eye1, planner)" >&2
     exit 2 ;;
esac

if [ -z "$sim_bin" ] || [ -z "$vehicle_bin" ]; then
  cmake --preset release >/dev/null
  cmake --build --preset release -j "$(nproc)" --target traverse-sim traverse-vehicle
  sim_bin=build/release/sim/realtime/traverse-sim
  vehicle_bin=build/release/firmware_like/boards/vehicle/traverse-vehicle
fi
if [ -n "$ocu_port" ] && [ -z "$ocu_bin" ]; then
  cmake --build --preset release -j "$(nproc)" --target traverse-ocu
  ocu_bin=build/release/ocu/traverse-ocu
fi

out=${out:-hil/$course}
mkdir -p "$out"
out=$(cd "$out" && pwd)
links=$out/links
state=$out/state
rm -rf "$links" "$state"
if [ -n "$keep_state" ]; then
  mkdir -p "$keep_state"
  state=$(cd "$keep_state" && pwd)
fi
shm=/traverse-hil-$$-eye  # this run's own segments: two runs at once do not meet

# The course's time limit bounds the wait, unless --seconds says otherwise.
course_file=$course
[ -f "$course_file" ] || course_file=config/courses/$course.toml
[ -f "$course_file" ] || { echo "hil.sh: no course $course (looked for $course_file)" >&2; exit 2; }
limit=$(sed -n 's/^time_limit_s *= *\([0-9.]*\).*/\1/p' "$course_file" | head -1)
seconds=${seconds:-$(( ${limit%.*} + 30 ))}

# The shipped vehicle file, pointed at this run's links and segments, and at a UDP port of its
# own for operator commands (two runs at once, or another vehicle, must not meet on 47200).
operator_port=$(python3 -c 'import socket; s=socket.socket(socket.AF_INET, socket.SOCK_DGRAM); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
sed -e "s|/tmp/traverse-sim|$links|g" -e "s|shm:/traverse-sim-eye|shm:$shm|g" \
    -e "s|^key_file = \"/tmp/traverse-vehicle-sim/operator.key\"|key_file = \"$out/operator.key\"|" \
    -e "s|^key_file = \"/tmp/traverse-vehicle-sim/bridge.key\"|key_file = \"$out/bridge.key\"|" \
    -e "s|^listen = \"127.0.0.1:[0-9]*\"|listen = \"127.0.0.1:$operator_port\"|" \
    -e "s|^config_dir = .*|config_dir = \"$root/config\"|" \
    -e "s|^rate_groups = \"\.\./|rate_groups = \"$root/config/|" \
    -e "s|^instance = \"\"|instance = \"hil-$$\"|" \
    config/vehicle/sim.toml > "$out/vehicle.toml"
[ -z "$record" ] || printf '\n[record]\npath = "%s"\n' "$record" >> "$out/vehicle.toml"
# The operator link's and the board split's keys for this run (config/vehicle/sim.toml
# [operator] and [bridge]; docs/security.md).
for key in operator bridge; do
  (umask 077 && printf '# Traverse %s key (docs/security.md), for this run only.\nkey_id = 1\nkey = "%s"\n' \
    "$key" "$(od -An -N32 -tx1 /dev/urandom | tr -d ' \n')" > "$out/$key.key")
done

"$sim_bin" --course "$course" --config config --links "$links" --camera-shm "$shm" \
  --image-size "$size" --summary "$out/sim.json" --status 5 --rt-priority 60 \
  ${fault_args[@]+"${fault_args[@]}"} > "$out/sim.log" 2>&1 &
sim_pid=$!
cleanup() { kill -INT "$sim_pid" 2>/dev/null || true; wait "$sim_pid" 2>/dev/null || true; }
trap cleanup EXIT
for _ in $(seq 100); do
  [ -f "$links/goal.toml" ] && [ -S "$links/can.sock" ] && [ -f "$links/eye1.yml" ] && break
  kill -0 "$sim_pid" 2>/dev/null || { cat "$out/sim.log" >&2; exit 1; }
  sleep 0.1
done

# The operator station, attached to the vehicle's shared channels as they appear (it retries
# until the vehicle is up), stopped after the vehicle.
ocu_pid=""
stop_ocu() {
  [ -n "$ocu_pid" ] || return 0
  kill -INT "$ocu_pid" 2>/dev/null || true
  wait "$ocu_pid" 2>/dev/null || true
  ocu_pid=""
}
if [ -n "$ocu_port" ]; then
  key_file=$(python3 -c '
import os, sys, tomllib
path = sys.argv[1]
key = tomllib.load(open(path, "rb")).get("operator", {}).get("key_file", "")
print(key if not key or key.startswith("/") else os.path.join(os.path.dirname(path), key))
' "$out/vehicle.toml")
  if [ -n "$key_file" ] && [ ! -f "$key_file" ]; then
    mkdir -p "$(dirname "$key_file")"
    "$ocu_bin" keygen --out "$key_file" >&2
  fi
  rm -f "$out/ocu.url"
  # With the board split, the station takes each channel from the board that writes it.
  "$ocu_bin" --vehicle "$out/vehicle.toml" --port "$ocu_port" > "$out/ocu.log" 2>&1 &
  ocu_pid=$!
  trap 'stop_ocu; cleanup' EXIT
  for _ in $(seq 100); do
    grep -q "^traverse-ocu: serving" "$out/ocu.log" && break
    kill -0 "$ocu_pid" 2>/dev/null || { cat "$out/ocu.log" >&2; exit 1; }
    sleep 0.1
  done
  echo "http://127.0.0.1:$ocu_port/" > "$out/ocu.url"
  echo "hil.sh: operator station at http://127.0.0.1:$ocu_port/ (log: $out/ocu.log)" >&2
fi

vehicle_rc=0
board_pids=()
stop_boards() {
  for pid in "${board_pids[@]}"; do kill -INT "$pid" 2>/dev/null || true; done
  for pid in "${board_pids[@]}"; do wait "$pid" 2>/dev/null || true; done
}
if [ -z "$board_names" ]; then
  "$vehicle_bin" --vehicle "$out/vehicle.toml" --goal "$links/goal.toml" --state "$state" \
    $start $until_done --seconds "$seconds" --summary "$out/vehicle.json" \
    > "$out/vehicle.log" 2>&1 || vehicle_rc=$?
  summaries="$out/vehicle.json"
else
  trap 'stop_boards; stop_ocu; cleanup' EXIT
  summaries=""
  for b in $board_names; do
    rm -f "$out/vehicle-$b.json"
    summaries="$summaries $out/vehicle-$b.json"
    args=(--vehicle "$out/vehicle.toml" --goal "$links/goal.toml" --state "$state/$b" --board "$b"
          $start --seconds "$seconds" --summary "$out/vehicle-$b.json")
    if [ "$b" = planner ]; then
      # The supervisor's board ends the run; the eye boards are stopped after it.
      "$vehicle_bin" "${args[@]}" $until_done > "$out/vehicle-$b.log" 2>&1 || vehicle_rc=$?
    else
      "$vehicle_bin" "${args[@]}" > "$out/vehicle-$b.log" 2>&1 &
      board_pids+=($!)
    fi
  done
  for pid in "${board_pids[@]}"; do kill -INT "$pid" 2>/dev/null || true; done
  for pid in "${board_pids[@]}"; do
    rc=0
    wait "$pid" || rc=$?
    [ "$vehicle_rc" != 0 ] || vehicle_rc=$rc
  done
  board_pids=()
fi
stop_ocu
kill -INT "$sim_pid" 2>/dev/null || true
sim_rc=0
wait "$sim_pid" || sim_rc=$?
trap - EXIT
for f in $summaries; do
  [ -f "$f" ] || { tail -20 "${f%.json}.log" >&2; exit 1; }
done
[ -f "$out/sim.json" ] || { tail -20 "$out/sim.log" >&2; exit 1; }

python3 - "$course" "$out" "$vehicle_rc" "$sim_rc" $summaries <<'EOF'
import json, sys
course, out, vehicle_rc, sim_rc = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
boards = [json.load(open(path)) for path in sys.argv[5:]]
s = json.load(open(f"{out}/sim.json"))
# One process, or the board split's three merged: the supervisor's board says how the mission
# ended; counts are summed; per node the worst cycle anywhere; per rate group the worst p99.9
# (each board has its own threads; "bridge" runs on every board of a split).
mission = next((b["mission"] for b in boards if b.get("board", "planner") == "planner"),
               boards[-1]["mission"])
wakeup, worst = {}, {}
for b in boards:
    for k, v in b["wakeup_p999_us"].items():
        wakeup[k] = max(v, wakeup.get(k, 0.0))
    for k, v in b["worst_cycle_us"].items():
        worst[k] = max(v, worst.get(k, 0.0))
summary = {
    "course": course,
    "reached_goal": s["reached_goal"],
    "time_s": s["time_to_goal_s"] if s["reached_goal"] else s["sim_time_s"],
    "mission": mission,
    "deadline_misses": sum(b["deadline_misses"] for b in boards),
    "allocations_after_start": sum(b["allocations_after_start"] for b in boards),
    "wakeup_p999_us": wakeup,
    "worst_cycle_us": worst,
    "camera_frames": s["camera_frames"],
    "camera_frames_dropped": sum(b["camera_frames_dropped"] for b in boards),
    "camera_frames_skipped_by_sim": s["camera_frames_skipped"],
    "bumps": s["bumps"],
    "commands_seen": s["commands_seen"],
    "bad_commands": s["bad_commands"],
    "vehicle_exit": vehicle_rc,
    "sim_exit": sim_rc,
}
if s.get("faults"):
    summary["faults"] = s["faults"]
if len(boards) > 1:
    summary["boards"] = len(boards)
    summary["bridge_refused"] = sum(b.get("bridge_refused", 0) for b in boards)
    summary["bridge_lost"] = sum(b.get("bridge_lost", 0) for b in boards)
text = json.dumps(summary)
open(f"{out}/summary.json", "w").write(text + "\n")
print(text)
EOF
