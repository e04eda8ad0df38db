#!/usr/bin/env bash
# The station against the stand-in vehicle (tests/ocu/ocu_fake_vehicle.cpp), with a real
# Foxglove client (tests/ocu/foxglove_client_test.mjs): every advertised channel decoded with its
# schema, parameters read-only, and forged commands forwarded to the vehicle's [operator] address
# byte for byte (the vehicle, not the station, judges them); then a station whose viewers need
# the key (--view-needs-key). Fast, no simulator.
#   ocu_fake_test.sh TRAVERSE_OCU OCU_FAKE_VEHICLE OUT_DIR
set -euo pipefail
ocu=$1 fake=$2 out=$3
root=$(cd "$(dirname "$0")/../.." && pwd)
. "$root/tests/ocu/ocu_lib.sh"
rm -rf "$out" && mkdir -p "$out"
instance=ocutest$$
# The test vehicle file, with an [operator] address and key of this run's own.
cp "$root/tests/ocu/fake_vehicle.toml" "$out/vehicle.toml"
sed -i "s|\.\./\.\./config|$root/config|g" "$out/vehicle.toml"
port=$(free_udp_port)
printf '\n[operator]\nlisten = "127.0.0.1:%s"\nkey_file = "%s/operator.key"\n' "$port" "$out" >> "$out/vehicle.toml"
"$ocu" keygen --out "$out/operator.key" > /dev/null

"$fake" --vehicle "$out/vehicle.toml" --instance "$instance" --seconds 120 \
  --datagrams-out "$out/datagrams.txt" > "$out/fake.log" 2>&1 &
fake_pid=$!
ocu_pid=""
cleanup() {
  [ -z "$ocu_pid" ] || kill -INT "$ocu_pid" 2>/dev/null || true
  kill -INT "$fake_pid" 2>/dev/null || true
  wait 2>/dev/null || true
}
trap cleanup EXIT
for _ in $(seq 50); do grep -q "channels created" "$out/fake.log" && break; sleep 0.1; done

"$ocu" --vehicle "$out/vehicle.toml" --instance "$instance" --port 0 > "$out/ocu.log" 2> "$out/ocu.err" &
ocu_pid=$!
url=ws://$(ocu_address "$out/ocu.log" "$out/ocu.err" "$ocu_pid")
node "$root/tests/ocu/foxglove_client_test.mjs" --url "$url" --seconds 20 --forged 200 \
  --datagrams-file "$out/datagrams.txt"

# A second station on the same vehicle whose viewers need the key.
"$ocu" --vehicle "$out/vehicle.toml" --instance "$instance" --port 0 --view-needs-key \
  > "$out/ocu-key.log" 2> "$out/ocu-key.err" &
key_pid=$!
trap 'kill -INT "$key_pid" 2>/dev/null || true; cleanup' EXIT
url=ws://$(ocu_address "$out/ocu-key.log" "$out/ocu-key.err" "$key_pid")
node "$root/tests/ocu/view_key_test.mjs" --url "$url" --key-file "$out/operator.key"
