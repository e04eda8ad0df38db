#!/usr/bin/env bash
# The operator station with real clients during a hardware-in-the-loop run on smoke
# (toolchain/hil.sh --ocu PORT: traverse-sim, traverse-vehicle and traverse-ocu): MODE foxglove
# runs @foxglove/ws-protocol's FoxgloveClient (tests/ocu/foxglove_client_test.mjs: every channel
# decoded with its schema, 1,000 forged commands refused and counted by the vehicle); MODE browser
# runs chromium through playwright-core (tests/ocu/browser_test.mjs: map, hierarchy, a goal from
# the page, the e-stop; the screenshot). Either way the vehicle's summary must show no
# allocation after start with the station and its clients attached; deadline misses are
# printed, never asserted (a loaded CI machine is no board).
#   ocu_hil_test.sh MODE TRAVERSE_SIM TRAVERSE_VEHICLE TRAVERSE_OCU OUT_DIR [SCREENSHOT]
set -euo pipefail
mode=$1 sim=$2 vehicle=$3 ocu=$4 out=$5 screenshot=${6:-$5/ocu.png}
root=$(cd "$(dirname "$0")/../.." && pwd)
cd "$root"
rm -rf "$out"
mkdir -p "$out"
port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')
case $mode in
  foxglove) hil_args=(--seconds 60 --keep-running) ;;
  # The operator starts the mission from the page, after setting its goal.
  browser) hil_args=(--seconds 100 --no-start) ;;
  *) echo "ocu_hil_test.sh: MODE is foxglove or browser" >&2; exit 2 ;;
esac
bash toolchain/hil.sh --course smoke --sim "$sim" --vehicle-bin "$vehicle" --ocu "$port" \
  --ocu-bin "$ocu" --out "$out/hil" "${hil_args[@]}" > "$out/hil.log" 2>&1 &
hil_pid=$!
finish() { wait "$hil_pid" 2>/dev/null || true; }
trap finish EXIT
for _ in $(seq 300); do
  [ -f "$out/hil/ocu.url" ] && break
  kill -0 "$hil_pid" 2>/dev/null || { cat "$out/hil.log" >&2; exit 1; }
  sleep 0.1
done
[ -f "$out/hil/ocu.url" ] || { echo "the operator station did not start" >&2; exit 1; }
key_file=$(python3 -c '
import os, sys, tomllib
path = sys.argv[1]
key = tomllib.load(open(path, "rb")).get("operator", {}).get("key_file", "")
print(key if not key or key.startswith("/") else os.path.join(os.path.dirname(path), key))
' "$out/hil/vehicle.toml")

client_rc=0
if [ "$mode" = foxglove ]; then
  node tests/ocu/foxglove_client_test.mjs --url "ws://127.0.0.1:$port" --seconds 40 \
    --forged 1000 --expect-link --key-file "$key_file" || client_rc=$?
else
  node tests/ocu/browser_test.mjs --url "http://127.0.0.1:$port/" --key-file "$key_file" \
    --screenshot "$screenshot" --seconds 90 || client_rc=$?
fi
hil_rc=0
wait "$hil_pid" || hil_rc=$?
trap - EXIT
tail -1 "$out/hil.log"
python3 - "$out/hil/summary.json" "$client_rc" "$hil_rc" <<'PY'
import json, sys
client_rc, hil_rc = int(sys.argv[2]), int(sys.argv[3])
s = json.load(open(sys.argv[1]))
problems = []
if client_rc != 0:
    problems.append(f"the client failed (exit {client_rc})")
if hil_rc != 0:
    problems.append(f"hil.sh failed (exit {hil_rc})")
if s["allocations_after_start"] != 0:
    problems.append(f"{s['allocations_after_start']} allocations after start with the station attached")
if s["vehicle_exit"] != 0 or s["sim_exit"] != 0:
    problems.append(f"exit codes: vehicle {s['vehicle_exit']}, sim {s['sim_exit']}")
print(f"with the station attached: deadline misses {s['deadline_misses']} (printed, not asserted), "
      f"allocations after start {s['allocations_after_start']}, mission {s['mission']}")
if problems:
    print("FAIL: " + "; ".join(problems))
    sys.exit(1)
print("ok")
PY
