#!/usr/bin/env bash
# Runs every libFuzzer target of tests/fuzz far longer than CI does (issue 29 item 5): each until
# it has executed --runs inputs or for --max-seconds, whichever comes first, from its seed corpus
# plus what earlier long runs found (build/fuzz/tests/fuzz/corpus/<name>, kept between runs), and
# writes the executions, coverage and any crash per target to docs/fuzzing.md.
#
#   bash toolchain/fuzz-long.sh [--runs N] [--max-seconds S] [--jobs J] [--only NAME] [--no-docs]
#
# Defaults: 10,000,000 executions or 3600 s per target, one target at a time per job (2 jobs).
# A crash leaves its input in build/fuzz/fuzz-long/<name>/ (crash-*, leak-*, timeout-*, oom-*),
# printed at the end and named in the table; the script then exits 1.
set -euo pipefail
cd "$(dirname "$0")/.."

runs=10000000
max_seconds=3600
jobs=2
only=""
write_docs=1
while [ $# -gt 0 ]; do
  case "$1" in
    --runs) runs="$2"; shift 2 ;;
    --max-seconds) max_seconds="$2"; shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    --only) only="$2"; shift 2 ;;
    --no-docs) write_docs=0; shift ;;
    -h|--help) sed -n '2,13p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "fuzz-long: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done

bash toolchain/setup.sh >/dev/null
cmake --preset fuzz >/dev/null
# The fuzz targets by name, as toolchain/test.sh builds them: the whole tree does not build with
# clang 14.
mapfile -t targets < <(ctest --preset fuzz -L fuzz -N | sed -n 's/^ *Test *#[0-9]*: //p')
if [ -n "$only" ]; then targets=("$only"); fi
cmake --build --preset fuzz -j "$jobs" --target "${targets[@]}" >/dev/null

build=build/fuzz/tests/fuzz
out=build/fuzz/fuzz-long
mkdir -p "$out"

# The options ctest gives each target (dictionary, seeds), read from its CTestTestfile line.
run_one() {
  local name=$1 dir=$out/$1 line dict seeds
  mkdir -p "$dir" "$build/corpus/$name"
  line=$(grep "add_test(\[=\[$name\]=\]" "$build/CTestTestfile.cmake")
  dict=$(grep -o '"-dict=[^"]*"' <<<"$line" | tr -d '"' || true)
  seeds=$(grep -o '"[^"]*/corpus/'"$name"'"\|"[^"]*/fixtures/fuzz/'"$name"'"' <<<"$line" |
          tr -d '"' | grep -v "^$PWD/$build" | head -1 || true)
  local start=$SECONDS
  (cd "$dir" && "$PWD/../../tests/fuzz/$name" -runs="$runs" -max_total_time="$max_seconds" \
      -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 $dict \
      "$OLDPWD/$build/corpus/$name" $seeds) >"$dir/log.txt" 2>&1 && status=ok || status=failed
  local secs=$((SECONDS - start))
  local execs cov ft crash
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$dir/log.txt" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$dir/log.txt" | tail -1 | cut -d' ' -f2)
  ft=$(grep -o 'ft: [0-9]*' "$dir/log.txt" | tail -1 | cut -d' ' -f2)
  crash=$(cd "$dir" && ls crash-* leak-* timeout-* oom-* 2>/dev/null | head -3 | tr '\n' ' ' || true)
  echo "$name|${execs:-0}|${secs}|${cov:-?}|${ft:-?}|${status}|${crash:-none}" >"$dir/result"
  echo "fuzz-long: $name: ${execs:-0} executions in ${secs} s, cov ${cov:-?}, ft ${ft:-?}, $status ${crash}"
}

pids=()
for name in "${targets[@]}"; do
  run_one "$name" &
  pids+=($!)
  while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do sleep 1; done
done
wait

failed=0
rows=""
for name in "${targets[@]}"; do
  IFS='|' read -r n execs secs cov ft status crash <"$out/$name/result"
  [ "$status" = ok ] || failed=1
  rows+="| \`$n\` | $execs | $secs | $cov | $ft | $crash |"$'\n'
done

if [ "$write_docs" = 1 ]; then
  python3 - "$runs" "$max_seconds" "$rows" <<'EOF'
import datetime, re, subprocess, sys
runs, secs, rows = sys.argv[1], sys.argv[2], sys.argv[3]
commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                        text=True).stdout.strip()
path = "docs/fuzzing.md"
text = open(path).read()
table = ("<!-- fuzz-long results: written by toolchain/fuzz-long.sh, do not edit by hand -->\n"
         "Last long run: commit %s, %s, at most %s executions or %s s per target "
         "(`bash toolchain/fuzz-long.sh --runs %s --max-seconds %s`).\n\n"
         "| target | executions | seconds | coverage (cov) | features (ft) | crashes |\n"
         "|---|---|---|---|---|---|\n%s<!-- end of fuzz-long results -->"
         % (commit, datetime.date.today().isoformat(), runs, secs, runs, secs, rows))
new = re.sub(r"<!-- fuzz-long results:.*?<!-- end of fuzz-long results -->", table, text,
             flags=re.S)
open(path, "w").write(new)
EOF
  echo "fuzz-long: wrote docs/fuzzing.md"
fi
if [ "$failed" = 1 ]; then
  echo "fuzz-long: a target found a crash, leak or timeout: see build/fuzz/fuzz-long/*/log.txt" >&2
  exit 1
fi
