#!/usr/bin/env bash
# Stepping a replay from the operator station (docs/recording.md "Stepping from the operator
# station"; issue 28 item 4): a lockstep recording of smoke replayed with `traverse replay --step
# --vehicle FILE` (its [operator] address and key, its [ocu] instance). First the command path
# alone (tests/ocu/replay_step_test.mjs: datagrams in the page's format straight to the replay:
# good ones step it, forged, replayed and other operators' are refused and counted and step
# nothing); then the page (tests/ocu/replay_browser_test.mjs: chromium through playwright-core,
# a real click on Step through traverse-ocu; the replay runs one release and the page shows
# its time). Fast: no simulator, no real-time priority.
#   ocu_replay_test.sh TRAVERSE TRAVERSE_OCU OUT_DIR
set -euo pipefail
traverse=$1 ocu=$2 out=$3
root=$(cd "$(dirname "$0")/../.." && pwd)
rm -rf "$out" && mkdir -p "$out"
cd "$root"
"$traverse" run --course smoke --runs 1 --fresh --quiet --out "$out/run" --record "$out/r.mcap" \
  > "$out/run.log"

instance=ocureplay$$
port=$(python3 -c 'import socket; s=socket.socket(socket.AF_INET, socket.SOCK_DGRAM); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')
sed -e "s|^instance = \"\"|instance = \"$instance\"|" -e "s|^config_dir = .*|config_dir = \"$root/config\"|" \
    -e "s|^rate_groups = \"\.\./|rate_groups = \"$root/config/|" \
    -e "s|^listen = .*|listen = \"127.0.0.1:$port\"|" -e "s|^key_file = .*|key_file = \"$out/operator.key\"|" \
    config/vehicle/sim.toml > "$out/vehicle.toml"
grep -q "^instance = \"$instance\"" "$out/vehicle.toml" || { echo "FAIL: no instance in the vehicle file"; exit 1; }
"$ocu" keygen --out "$out/operator.key" > /dev/null
"$ocu" keygen --out "$out/other.key" --key-id 7 > /dev/null

# The replay's terminal stays open (a fifo nobody writes): every step comes from the station.
mkfifo "$out/terminal"
"$traverse" replay "$out/r.mcap" --step --nodes wm1,follower --vehicle "$out/vehicle.toml" \
  < "$out/terminal" > "$out/replay.log" 2> "$out/replay.err" &
replay=$!
exec 7> "$out/terminal"
ocu_pid=""
cleanup() {
  [ -z "$ocu_pid" ] || kill -INT "$ocu_pid" 2>/dev/null || true
  echo q >&7 2>/dev/null || true
  exec 7>&- || true
  kill "$replay" 2>/dev/null || true
  wait 2>/dev/null || true
}
trap cleanup EXIT
for _ in $(seq 300); do grep -q "^operator station: steps" "$out/replay.log" && break; sleep 0.1; done
grep -q "^operator station: steps" "$out/replay.log" ||
  { echo "FAIL: the replay did not open its station link"; cat "$out/replay.err"; exit 1; }

node tests/ocu/replay_step_test.mjs --listen "127.0.0.1:$port" --key-file "$out/operator.key" \
  --other-key-file "$out/other.key" --log "$out/replay.log"

"$ocu" --vehicle "$out/vehicle.toml" --port 0 > "$out/ocu.log" 2> "$out/ocu.err" &
ocu_pid=$!
url=""
for _ in $(seq 100); do
  url=$(sed -n 's|^traverse-ocu: serving \(http://[0-9.:]*/\).*|\1|p' "$out/ocu.log")
  [ -n "$url" ] && break
  kill -0 "$ocu_pid" 2>/dev/null || { cat "$out/ocu.err" >&2; exit 1; }
  sleep 0.1
done
[ -n "$url" ] || { echo "FAIL: traverse-ocu did not start" >&2; exit 1; }
node tests/ocu/replay_browser_test.mjs --url "$url" --key-file "$out/operator.key" \
  --log "$out/replay.log" --screenshot "$out/replay.png"
echo "ocu_replay: ok"
