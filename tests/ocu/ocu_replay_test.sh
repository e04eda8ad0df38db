#!/usr/bin/env bash
# Stepping a replay from the operator station (docs/recording.md "Stepping from the operator
# station"; issue 28 item 4): a lockstep recording of smoke replayed with `traverse replay --step
# --vehicle FILE` (its [operator] address and key, its [ocu] instance). First the command path
# alone (tests/ocu/replay_step_test.mjs: datagrams in the page's format straight to the replay:
# good ones step it, forged, replayed and other operators' are refused and counted and step
# nothing); then the page (tests/ocu/replay_browser_test.mjs: chromium through playwright-core,
# a real click on Step through traverse-ocu; the replay runs one release and the page shows
# its time); last, the station's advertisement of the replay's own channel (tests/ocu/
# replay_advertise_test.mjs: there while the replay runs, taken back once it ended). Fast: no
# simulator, no real-time priority.
#   ocu_replay_test.sh TRAVERSE TRAVERSE_OCU OUT_DIR
set -euo pipefail
traverse=$1 ocu=$2 out=$3
root=$(cd "$(dirname "$0")/../.." && pwd)
. "$root/tests/ocu/ocu_lib.sh"
rm -rf "$out" && mkdir -p "$out"
cd "$root"
"$traverse" run --course smoke --runs 1 --fresh --quiet --out "$out/run" --record "$out/r.mcap" \
  > "$out/run.log"

instance=ocureplay$$
port=$(free_udp_port)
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
address=$(ocu_address "$out/ocu.log" "$out/ocu.err" "$ocu_pid")
url=http://$address/
node tests/ocu/replay_browser_test.mjs --url "$url" --key-file "$out/operator.key" \
  --log "$out/replay.log" --screenshot "$out/replay.png"

# The replay's own channel: advertised while the replay shares it, unadvertised once it ended.
node tests/ocu/replay_advertise_test.mjs --url "ws://$address" --seconds 30 > "$out/advertise.log" &
advertise=$!
for _ in $(seq 200); do grep -q "^advertised" "$out/advertise.log" && break; sleep 0.1; done
echo q >&7
exec 7>&-  # the replay is gone: a later write would be SIGPIPE
wait "$replay" || true
wait "$advertise" || { cat "$out/advertise.log"; exit 1; }
tail -n 1 "$out/advertise.log"
echo "ocu_replay: ok"
