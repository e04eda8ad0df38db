# Shared by the station's shell tests (sourced): a free UDP port for an [operator] address, and
# the wait for a started traverse-ocu to say where it serves.

# free_udp_port: a port on 127.0.0.1 nobody is bound to now.
free_udp_port() {
  python3 -c 'import socket; s=socket.socket(socket.AF_INET, socket.SOCK_DGRAM); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'
}

# ocu_address LOG ERR PID: waits up to 10 s for "traverse-ocu: serving http://HOST:PORT/" in LOG
# and prints HOST:PORT; fails (with ERR shown) when the station exits first or never says it.
ocu_address() {
  local log=$1 err=$2 pid=$3 address=""
  for _ in $(seq 100); do
    address=$(sed -n 's|^traverse-ocu: serving http://\([0-9.:]*\)/.*|\1|p' "$log")
    [ -n "$address" ] && { echo "$address"; return 0; }
    kill -0 "$pid" 2>/dev/null || { cat "$err" >&2; return 1; }
    sleep 0.1
  done
  echo "traverse-ocu did not start" >&2
  cat "$err" >&2
  return 1
}
