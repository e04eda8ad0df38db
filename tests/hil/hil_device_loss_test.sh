#!/usr/bin/env bash
# Killing the vehicle under a running controller (docs/vehicle.md "When devices go away"):
# traverse-sim is killed with SIGKILL mid-run, so every link goes at once. traverse-vehicle must
# say which devices it lost, keep running (BG0 commands zero while the drive base is silent), and
# when a new traverse-sim comes up behind the same link names, reconnect and drive again.
# Finally SIGTERM: the vehicle stops, saves, exits 0.
#   hil_device_loss_test.sh TRAVERSE_SIM TRAVERSE_VEHICLE OUT_DIR
set -euo pipefail
sim=$1 vehicle=$2 out=$3
cd "$(dirname "$0")/../.."
root=$(pwd)
rm -rf "$out"
mkdir -p "$out"
links=$out/links
shm=/traverse-loss-$$-eye
sed -e "s|/tmp/traverse-sim|$links|g" -e "s|shm:/traverse-sim-eye|shm:$shm|g" \
    -e "s|^instance = \"\"|instance = \"device-loss-$$\"|" \
    -e "s|^key_file = .*|key_file = \"$out/operator.key\"|" \
    -e "s|^config_dir = .*|config_dir = \"$root/config\"|" \
    -e "s|^rate_groups = \"\.\./|rate_groups = \"$root/config/|" \
    config/vehicle/sim.toml > "$out/vehicle.toml"
# The operator link's key for this run (config/vehicle/sim.toml [operator]; docs/security.md).
(umask 077 && printf '# Traverse operator key (docs/security.md), for this run only.\nkey_id = 1\nkey = "%s"\n' \
  "$(od -An -N32 -tx1 /dev/urandom | tr -d ' \n')" > "$out/operator.key")

start_sim() {  # $1: log name
  "$sim" --course open_field --config config --links "$links" --camera-shm "$shm" \
    --summary "$out/$1.json" --status 2 --rt-priority 60 > "$out/$1.log" 2>&1 &
  sim_pid=$!
  for _ in $(seq 100); do
    [ -S "$links/can.sock" ] && [ -f "$links/eye1.yml" ] && return 0
    sleep 0.1
  done
  echo "FAIL: traverse-sim did not come up"; cat "$out/$1.log"; return 1
}
# wait_for PATTERN SECONDS: the vehicle's log shows PATTERN in time.
wait_for() {
  for _ in $(seq $(( $2 * 10 ))); do
    grep -q "$1" "$out/vehicle.log" && return 0
    kill -0 "$vehicle_pid" 2>/dev/null || { echo "FAIL: traverse-vehicle exited"; cat "$out/vehicle.log"; return 1; }
    sleep 0.1
  done
  echo "FAIL: no '$1' from traverse-vehicle within $2 s"; cat "$out/vehicle.log"; return 1
}
cleanup() {
  kill -KILL "${vehicle_pid:-}" "${sim_pid:-}" 2>/dev/null || true
}
trap cleanup EXIT

rm -f "$links/can.sock"
start_sim sim1
"$vehicle" --vehicle "$out/vehicle.toml" --goal "$links/goal.toml" --state "$out/state" --start \
  --summary "$out/vehicle.json" > "$out/vehicle.log" 2>&1 &
vehicle_pid=$!
wait_for "RUNNING" 15
sleep 3
kill -KILL "$sim_pid"
wait "$sim_pid" 2>/dev/null || true
rm -f "$links/can.sock"  # what a killed simulator leaves behind is not a live socket
wait_for "can: LOST" 5
wait_for "gps: LOST" 5
wait_for "imu: LOST" 5
sleep 2
kill -0 "$vehicle_pid" || { echo "FAIL: traverse-vehicle did not keep running"; exit 1; }

start_sim sim2
wait_for "can: back" 15
wait_for "gps: back" 15
wait_for "imu: back" 15
sleep 6  # long enough to drive again
kill -TERM "$vehicle_pid"
vehicle_rc=0
wait "$vehicle_pid" || vehicle_rc=$?
kill -INT "$sim_pid"
wait "$sim_pid" || true
trap - EXIT
python3 - "$out" "$vehicle_rc" <<'PY'
import json, sys
out, rc = sys.argv[1], int(sys.argv[2])
v = json.load(open(f"{out}/vehicle.json"))
s = json.load(open(f"{out}/sim2.json"))
driven = s["start_distance_to_goal_m"] - s["final_distance_to_goal_m"]
problems = []
if rc != 0:
    problems.append(f"traverse-vehicle exit {rc} after SIGTERM")
if v["mission"] != "STOPPED":
    problems.append(f"mission {v['mission']} after SIGTERM, not STOPPED")
if driven < 1.0:
    problems.append(f"drove {driven:.1f} m towards the goal after the simulator came back")
if s["bad_commands"] != 0:
    problems.append(f"{s['bad_commands']} refused commands")
if v["allocations_after_start"] != 0:
    problems.append(f"{v['allocations_after_start']} allocations after start")
if problems:
    print("FAIL: " + "; ".join(problems))
    sys.exit(1)
print(f"ok: devices lost and back, drove {driven:.1f} m after the restart, stopped cleanly")
PY
