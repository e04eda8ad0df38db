#!/usr/bin/env bash
# A recording killed with SIGKILL mid-run (docs/recording.md; issue 28): no summary, no footer,
# perhaps half a chunk at the end; both our reader (`traverse record-info`, exit 3 with a reason)
# and @mcap/core's stream reader (tests/record/js/count_stream.mjs) read the same messages, up
# to the last whole chunk, and there are some.
#   record_sigkill_test.sh TRAVERSE OUT_DIR
set -euo pipefail
traverse=$1 out=$2
root=$(cd "$(dirname "$0")/../.." && pwd)
rm -rf "$out" && mkdir -p "$out"
cd "$root"
"$traverse" run --course smoke --runs 1 --fresh --quiet --out "$out/run" --record "$out/k.mcap" \
  > "$out/run.log" 2>&1 &
pid=$!
# Until the file holds a few chunks (about 10 s of simulated time), then no chance to finish it.
for _ in $(seq 600); do
  size=$(stat -c %s "$out/k.mcap" 2>/dev/null || echo 0)
  [ "$size" -gt $((24 * 1024 * 1024)) ] && break
  kill -0 "$pid" 2>/dev/null || break
  sleep 0.1
done
kill -KILL "$pid"
wait "$pid" 2>/dev/null || true
echo "killed at $(stat -c %s "$out/k.mcap") bytes"
status=0
"$traverse" record-info "$out/k.mcap" > "$out/ours.json" || status=$?
[ "$status" = 3 ] || { echo "FAIL: record-info exit $status, expected 3 (cut short)"; exit 1; }
node "$root/tests/record/js/count_stream.mjs" "$out/k.mcap" > "$out/theirs.json"
node -e "
const ours = require('$out/ours.json'), theirs = require('$out/theirs.json');
console.log('ours:', ours.messages, 'messages in', ours.chunks, 'chunks:', ours.problem);
console.log('@mcap/core stream reader:', theirs.messages, 'messages, reached the end:', theirs.done);
if (ours.complete || theirs.done) { console.log('FAIL: the killed file reads as complete'); process.exit(1); }
if (ours.messages === 0) { console.log('FAIL: nothing readable'); process.exit(1); }
if (ours.messages !== theirs.messages) { console.log('FAIL: the readers disagree'); process.exit(1); }
"
echo "record_sigkill: ok"
