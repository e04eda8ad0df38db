#!/usr/bin/env bash
# The controller killed mid-run and started again, as systemd's Restart=on-failure would
# (docs/vehicle.md "Start, stop, restart"): traverse-vehicle is SIGKILLed while driving the smoke
# course with a 2 s map checkpoint. Started again without --start it must say that the last run
# did not stop cleanly, take WM2's checkpoint as its map memory, and stay idle (mission IDLE: BG0
# holds the wheels at zero until a start command). Started a third time with --start
# it reaches the goal by the simulator's truth, and a clean stop leaves no restart marker.
#   hil_restart_test.sh TRAVERSE_SIM TRAVERSE_VEHICLE OUT_DIR
set -euo pipefail
sim=$1 vehicle=$2 out=$3
cd "$(dirname "$0")/../.."
rm -rf "$out"
mkdir -p "$out"
links=$out/links
shm=/traverse-restart-$$-eye
# The shipped config with a 2 s checkpoint, so that a kill after a few seconds leaves one.
cp -r config "$out/config"
sed -i 's/^checkpoint_period_s = .*/checkpoint_period_s = 2.0/' "$out/config/world_model.toml"
sed -e "s|/tmp/traverse-sim|$links|g" -e "s|shm:/traverse-sim-eye|shm:$shm|g" \
    -e "s|^instance = \"\"|instance = \"restart-$$\"|" \
    -e "s|^key_file = .*|key_file = \"$out/operator.key\"|" \
    config/vehicle/sim.toml > "$out/config/vehicle/restart.toml"
# The operator link's key for this run (config/vehicle/sim.toml [operator]; docs/security.md).
(umask 077 && printf '# Traverse operator key (docs/security.md), for this run only.\nkey_id = 1\nkey = "%s"\n' \
  "$(od -An -N32 -tx1 /dev/urandom | tr -d ' \n')" > "$out/operator.key")
state=$out/state

"$sim" --course smoke --config config --links "$links" --camera-shm "$shm" \
  --summary "$out/sim.json" --status 2 --rt-priority 60 > "$out/sim.log" 2>&1 &
sim_pid=$!
cleanup() { kill -KILL "${vehicle_pid:-}" 2>/dev/null || true; kill -INT "$sim_pid" 2>/dev/null || true; }
trap cleanup EXIT
for _ in $(seq 100); do
  [ -S "$links/can.sock" ] && [ -f "$links/eye1.yml" ] && break
  sleep 0.1
done
run() {  # run NAME ARGS...: traverse-vehicle in the background, its log in NAME.log
  local name=$1
  shift
  "$vehicle" --vehicle "$out/config/vehicle/restart.toml" --goal "$links/goal.toml" \
    --state "$state" "$@" > "$out/$name.log" 2>&1 &
  vehicle_pid=$!
}
fail() { echo "FAIL: $*"; for f in "$out"/run*.log; do echo "== $f"; cat "$f"; done; exit 1; }

run run1 --start
for _ in $(seq 150); do grep -q "RUNNING" "$out/run1.log" && break; sleep 0.1; done
grep -q "RUNNING" "$out/run1.log" || fail "the first run never reported RUNNING"
sleep 3
[ -f "$state/wm2_memory.trvs.checkpoint" ] || fail "no map checkpoint after 3 s of a 2 s period"
kill -KILL "$vehicle_pid"
wait "$vehicle_pid" 2>/dev/null || true
[ -f "$state/vehicle.running" ] || fail "a killed run left no restart marker"

run run2 --seconds 4 --summary "$out/run2.json"
wait "$vehicle_pid" || fail "the restarted image did not exit 0 after --seconds"
grep -q "restarted: the last run did not stop cleanly" "$out/run2.log" ||
  fail "the restart was not reported"
grep -q "restarted: map memory from the last checkpoint" "$out/run2.log" ||
  fail "the checkpoint was not taken as the map memory"
grep -q "idle: wheels held at zero until started" "$out/run2.log" || fail "not idle"
grep -q '"mission":"IDLE"' "$out/run2.json" || fail "the mission started without a start command"
[ -f "$state/vehicle.running" ] && fail "a clean stop left the restart marker"

run run3 --start --until-done --seconds 60 --summary "$out/run3.json"
wait "$vehicle_pid" || fail "the third run did not exit 0"
grep -q "restarted" "$out/run3.log" && fail "a run after a clean stop says it restarted"
kill -INT "$sim_pid"
wait "$sim_pid" || true
trap - EXIT
python3 - "$out" <<'PY'
import json, sys
out = sys.argv[1]
v = json.load(open(f"{out}/run3.json"))
s = json.load(open(f"{out}/sim.json"))
problems = []
if v["mission"] != "SUCCEEDED":
    problems.append(f"third run: mission {v['mission']}")
if not s["reached_goal"]:
    problems.append("the simulator's truth: goal not reached")
if v["allocations_after_start"] != 0:
    problems.append(f"{v['allocations_after_start']} allocations after start")
if problems:
    print("FAIL: " + "; ".join(problems))
    sys.exit(1)
print("ok: killed, came back idle with its checkpoint and said why, then reached the goal")
PY
