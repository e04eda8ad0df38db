#!/usr/bin/env bash
# The soak (issue 29 item 6; docs/faults.md "Soak"): hardware-in-the-loop courses one after the
# other, in real time, for N minutes. Each run is toolchain/hil.sh (traverse-sim and
# traverse-vehicle as separate processes over the vehicle's links); each course's state folder
# is kept from run to run (--keep-state OUT/state/COURSE), so the map memory, the route memory
# and the colour models it saves are loaded and saved again every run, as on a robot that
# drives the same course day after day (one folder for two courses would hand one course's
# route memory to the other).
# While each run drives, the resident memory (VmRSS) and the open descriptors of both programs
# are sampled every few seconds. Reports, per run and over the soak: goals reached (the vehicle's
# own mission succeeded and the simulator's truth agrees), deadline misses, allocations after
# start, RSS and descriptors at the start and at the end of each run, and the largest growth
# inside a run; all in OUT/summary.json.
#
#   bash toolchain/soak.sh --minutes N [--courses "smoke open_field"] [--out DIR (hil/soak)]
#                          [--sim BIN --vehicle-bin BIN]   (prebuilt binaries: no build)
#
# The machine's own wake-up latency is measured beside it: with cyclictest (Debian rt-tests,
# installed by setup.sh) a probe thread per core at SCHED_FIFO 99, above every Traverse thread,
# wakes every millisecond and logs each wake-up later than 10 ms with its CLOCK_MONOTONIC time.
# Per run the summary gives the probe's late wake-ups inside the run beside the vehicle's deadline
# misses, so a stall of the whole machine (a virtual machine's host, a kernel path without a
# preemption point) is told apart from a late cycle of the controller's own.
# A course is started only while the time left is at least 1 minute, so the soak ends within
# about one run of N minutes. Exit 0 when every run's mission succeeded at the goal with no
# deadline miss and no allocation after start; 1 otherwise (the figures say which).
set -euo pipefail
cd "$(dirname "$0")/.."

minutes="" courses="smoke open_field" out=hil/soak sim_bin="" vehicle_bin=""
usage() { sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//'; }
while [ $# -gt 0 ]; do
  case $1 in
    --minutes) minutes=$2; shift 2 ;;
    --courses) courses=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --sim) sim_bin=$2; shift 2 ;;
    --vehicle-bin) vehicle_bin=$2; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) echo "soak.sh: unknown option: $1" >&2; usage >&2; exit 2 ;;
  esac
done
case $minutes in
  ''|*[!0-9.]*) echo "soak.sh: --minutes N is required (a number of minutes)" >&2; exit 2 ;;
esac
if [ -z "$sim_bin" ] || [ -z "$vehicle_bin" ]; then
  cmake --preset release >/dev/null
  cmake --build --preset release -j "$(nproc)" --target traverse-sim traverse-vehicle
  sim_bin=build/release/sim/realtime/traverse-sim
  vehicle_bin=build/release/firmware_like/boards/vehicle/traverse-vehicle
fi
mkdir -p "$out"
out=$(cd "$out" && pwd)
rm -rf "$out"/run* "$out/state" "$out/samples.tsv"
state=$out/state

# sample PID: "rss_kib fds" of a live process, nothing when it is gone (always status 0: the
# process may end between the two reads, and set -e must not end the soak for it).
sample() {
  local rss fds
  rss=$(sed -n 's/^VmRSS:[[:space:]]*\([0-9]*\) kB/\1/p' "/proc/$1/status" 2>/dev/null) || return 0
  fds=$(ls "/proc/$1/fd" 2>/dev/null | wc -l) || return 0
  if [ -n "$rss" ]; then echo "$rss $fds"; fi
  return 0
}

monotonic() { python3 -c 'import time; print(f"{time.clock_gettime(time.CLOCK_MONOTONIC):.3f}")'; }
probe=""
if command -v cyclictest >/dev/null; then
  cyclictest -m -S -d 0 -p 99 -i 1000 -q --spike=10000 -D "$(awk -v m="$minutes" 'BEGIN { printf "%d", m * 60 + 600 }')" \
    > "$out/probe.txt" 2>&1 &
  probe=$!
  trap '[ -z "$probe" ] || kill "$probe" 2>/dev/null || true' EXIT
else
  echo "soak.sh: cyclictest (rt-tests) not found: the machine's own latency is not measured" >&2
fi
printf 'run\tstart_monotonic_s\tend_monotonic_s\n' > "$out/run_times.tsv"
start_s=$(date +%s)
end_s=$(( start_s + $(awk -v m="$minutes" 'BEGIN { printf "%d", m * 60 }') ))
run=0
printf 'run\tcourse\tprogram\tt_s\trss_kib\tfds\n' > "$out/samples.tsv"
while [ $(( $(date +%s) + 60 )) -le "$end_s" ] || [ "$run" = 0 ]; do
  for course in $courses; do
    [ $(( $(date +%s) + 60 )) -le "$end_s" ] || [ "$run" = 0 ] || break 2
    run=$(( run + 1 ))
    dir=$out/run$run-$course
    bash toolchain/hil.sh --course "$course" --sim "$sim_bin" --vehicle-bin "$vehicle_bin" \
      --out "$dir" --keep-state "$state/$course" > "$dir.out" 2>&1 &
    hil=$!
    t0=$(date +%s)
    run_start=$(monotonic)
    # The two programs (found by this run's own folder in their arguments) until the run ends.
    # Not once the vehicle is stopping: its shut-down closes descriptors and is no steady state.
    while kill -0 "$hil" 2>/dev/null; do
      if grep -q '^stopping:' "$dir/vehicle.log" 2>/dev/null; then
        sleep 1
        continue
      fi
      for pid in $(pgrep -f -- "--[a-z]* $dir/" 2>/dev/null || true); do
        name=$(cat "/proc/$pid/comm" 2>/dev/null || true)
        case $name in
          traverse-sim|traverse-vehic*)
            s=$(sample "$pid")
            [ -z "$s" ] || printf '%s\t%s\t%s\t%s\t%s\n' "$run" "$course" "$name" \
              "$(( $(date +%s) - t0 ))" "$(echo "$s" | tr ' ' '\t')" >> "$out/samples.tsv" ;;
        esac
      done
      sleep 5
    done
    rc=0
    wait "$hil" || rc=$?
    printf '%s\t%s\t%s\n' "$run" "$run_start" "$(monotonic)" >> "$out/run_times.tsv"
    echo "soak: run $run $course (hil.sh exit $rc): $(tail -1 "$dir.out")" >&2
  done
done
elapsed=$(( $(date +%s) - start_s ))
if [ -n "$probe" ]; then
  kill -INT "$probe" 2>/dev/null || true  # cyclictest prints its per-core maxima on SIGINT
  wait "$probe" 2>/dev/null || true
  probe=""
fi

python3 - "$out" "$run" "$elapsed" "$minutes" <<'PY'
import csv, glob, json, os, sys
out, runs, elapsed, minutes = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
samples = {}
for row in csv.DictReader(open(f"{out}/samples.tsv"), delimiter="\t"):
    program = "sim" if row["program"] == "traverse-sim" else "vehicle"  # comm: 15 characters
    samples.setdefault((int(row["run"]), program), []).append(
        (int(row["t_s"]), int(row["rss_kib"]), int(row["fds"])))
# The probe's wake-ups later than 10 ms ("T: 0 Spike: 36412: TS: 48577966624", microseconds)
# and the runs' CLOCK_MONOTONIC windows.
probe_spikes, probe_max_us, probe_ran = [], None, os.path.exists(f"{out}/probe.txt")
if probe_ran:
    for line in open(f"{out}/probe.txt"):
        f = line.split()
        if len(f) >= 6 and f[2] == "Spike:" and f[4] == "TS:":
            probe_spikes.append((int(f[5]) / 1e6, int(f[3].rstrip(":"))))
        elif "Max:" in f:
            probe_max_us = max(probe_max_us or 0, int(f[f.index("Max:") + 1]))
windows = {}
for row in csv.DictReader(open(f"{out}/run_times.tsv"), delimiter="\t"):
    windows[int(row["run"])] = (float(row["start_monotonic_s"]), float(row["end_monotonic_s"]))
per_run = []
for r in range(1, runs + 1):
    dirs = glob.glob(f"{out}/run{r}-*")
    d = next((x for x in dirs if os.path.isdir(x)), None)
    entry = {"run": r, "course": d.rsplit("-", 1)[-1] if d else "?"}
    try:
        s = json.load(open(f"{d}/summary.json"))
        entry.update({k: s[k] for k in ("reached_goal", "time_s", "mission", "deadline_misses",
                                        "allocations_after_start", "vehicle_exit", "sim_exit")})
    except (OSError, TypeError, ValueError, KeyError):
        entry.update({"reached_goal": False, "mission": "no summary", "deadline_misses": -1,
                      "allocations_after_start": -1})
    if probe_ran and r in windows:
        inside = [us for ts, us in probe_spikes if windows[r][0] <= ts <= windows[r][1]]
        entry["probe_wakeups_over_10ms"] = len(inside)
        entry["probe_worst_wakeup_ms"] = round(max(inside) / 1000, 1) if inside else None
    for program in ("vehicle", "sim"):
        rows = samples.get((r, program), [])
        # The first sample can catch the program still starting: from 5 s in when there is one.
        settled = [x for x in rows if x[0] >= 5] or rows
        if settled:
            entry[f"{program}_rss_kib"] = [settled[0][1], settled[-1][1]]
            entry[f"{program}_fds"] = [settled[0][2], settled[-1][2]]
            entry[f"{program}_rss_growth_kib"] = max(x[1] for x in settled) - settled[0][1]
    per_run.append(entry)
# A run is good when the vehicle's own mission succeeded and the simulator's truth agrees: a
# mission that timed out near the goal (the truth's radius) is a failed run, not a goal reached.
def good(e):
    return e.get("reached_goal") and e.get("mission") == "SUCCEEDED"
ok = [e for e in per_run if good(e)]
def first_last(key):
    have = [e[key] for e in per_run if key in e]
    return [have[0], have[-1]] if have else None
summary = {
    "minutes_asked": float(minutes), "elapsed_s": elapsed, "runs": runs,
    "goals_reached": len(ok),
    "truth_reached_but_mission_failed": [e["run"] for e in per_run
                                         if e.get("reached_goal") and not good(e)],
    "deadline_misses": sum(max(0, e["deadline_misses"]) for e in per_run),
    "allocations_after_start": sum(max(0, e["allocations_after_start"]) for e in per_run),
    "failed_runs": [e["run"] for e in per_run if not good(e)],
    "vehicle_rss_kib_first_run": first_last("vehicle_rss_kib") and first_last("vehicle_rss_kib")[0],
    "vehicle_rss_kib_last_run": first_last("vehicle_rss_kib") and first_last("vehicle_rss_kib")[1],
    "vehicle_fds_first_run": first_last("vehicle_fds") and first_last("vehicle_fds")[0],
    "vehicle_fds_last_run": first_last("vehicle_fds") and first_last("vehicle_fds")[1],
    "sim_rss_kib_first_run": first_last("sim_rss_kib") and first_last("sim_rss_kib")[0],
    "sim_rss_kib_last_run": first_last("sim_rss_kib") and first_last("sim_rss_kib")[1],
    "sim_fds_first_run": first_last("sim_fds") and first_last("sim_fds")[0],
    "sim_fds_last_run": first_last("sim_fds") and first_last("sim_fds")[1],
    "max_vehicle_rss_growth_in_a_run_kib": max((e.get("vehicle_rss_growth_kib", 0) for e in per_run), default=0),
    "max_sim_rss_growth_in_a_run_kib": max((e.get("sim_rss_growth_kib", 0) for e in per_run), default=0),
    "probe": None if not probe_ran else {
        "what": "cyclictest, one SCHED_FIFO 99 thread per core, 1 ms interval",
        "worst_wakeup_ms": None if probe_max_us is None else round(probe_max_us / 1000, 1),
        "wakeups_over_10ms": len(probe_spikes),
        "runs_with_misses": [e["run"] for e in per_run if e["deadline_misses"] > 0],
        "runs_with_misses_and_a_machine_stall": [
            e["run"] for e in per_run if e["deadline_misses"] > 0
            and e.get("probe_wakeups_over_10ms", 0) > 0],
    },
    "per_run": per_run,
}
json.dump(summary, open(f"{out}/summary.json", "w"), indent=1)
print(f"soak: {elapsed / 60:.1f} min ({minutes} asked), {runs} runs, {len(ok)} goals reached, "
      f"{summary['deadline_misses']} deadline misses, {summary['allocations_after_start']} "
      f"allocations after start")
for e in per_run:
    print(f"  run {e['run']:3d} {e['course']:<11} goal {'yes' if good(e) else 'NO '} "
          f"mission {e.get('mission')} "
          f"misses {e['deadline_misses']} alloc {e['allocations_after_start']} "
          f"vehicle rss {e.get('vehicle_rss_kib')} KiB fds {e.get('vehicle_fds')} "
          f"sim rss {e.get('sim_rss_kib')} KiB fds {e.get('sim_fds')}"
          + (f" probe >10ms {e['probe_wakeups_over_10ms']} worst {e['probe_worst_wakeup_ms']} ms"
             if "probe_wakeups_over_10ms" in e else ""))
print(json.dumps({k: v for k, v in summary.items() if k != "per_run"}))
sys.exit(0 if len(ok) == runs and summary["deadline_misses"] == 0
         and summary["allocations_after_start"] == 0 else 1)
PY
