#!/usr/bin/env bash
# Disk full during a save (docs/faults.md): the vehicle's state folder is a small tmpfs of its
# own (a real ENOSPC from the kernel, no preload). A first smoke run saves the map memory, the
# route memory and the colour models into it; then the rest of the tmpfs is filled and a second
# run drives the course again. Expected: it keeps driving and reaches the goal, each failed save
# is reported naming the file and the reason, and every file the first run saved is still there,
# byte for byte (a failed save never replaces or truncates what was saved). Needs root for the
# mount: without it the test is skipped (exit 77).
#   hil_disk_full_test.sh TRAVERSE_SIM TRAVERSE_VEHICLE OUT_DIR
set -euo pipefail
sim=$1 vehicle=$2 out=$3
cd "$(dirname "$0")/../.."
state=$out/state
if mountpoint -q "$state" 2>/dev/null; then umount "$state"; fi
rm -rf "$out"
mkdir -p "$state"
if ! mount -t tmpfs -o size=16m,mode=0755 traverse-disk-full "$state" 2>/dev/null; then
  echo "SKIP: cannot mount a tmpfs for the state folder (needs root)"
  exit 77
fi
trap 'umount "$state" 2>/dev/null || true' EXIT

bash toolchain/hil.sh --course smoke --sim "$sim" --vehicle-bin "$vehicle" --out "$out/run1" \
  --keep-state "$state" | tail -1
(cd "$state" && find . -type f ! -name 'vehicle.running' -print0 | sort -z | xargs -0 sha256sum) \
  > "$out/saved_before.sha256"
# Fill what is left: the next save's temporary file gets ENOSPC.
dd if=/dev/zero of="$state/filler" bs=64k 2>/dev/null || true
df -k "$state" | tail -1

bash toolchain/hil.sh --course smoke --sim "$sim" --vehicle-bin "$vehicle" --out "$out/run2" \
  --keep-state "$state" | tee "$out.last" | tail -1
rm -f "$state/filler"
python3 - "$out" <<'PY'
import json, re, subprocess, sys
out = sys.argv[1]
s = json.load(open(f"{out}/run2/summary.json"))
log = open(f"{out}/run2/vehicle.log").read()
problems = []
if not s["reached_goal"]:
    problems.append("the simulator's truth: goal not reached with the disk full")
if s["mission"] != "SUCCEEDED":
    problems.append(f"mission {s['mission']}, not SUCCEEDED")
if s["allocations_after_start"] != 0:
    problems.append(f"{s['allocations_after_start']} allocations after start")
reports = [l for l in log.splitlines() if re.search(r"No space left on device", l)]
if not reports:
    problems.append("no failed save reported with its reason (No space left on device)")
elif not any(re.search(r"/state/|\.trvs|\.yml|\.toml", l) for l in reports):
    problems.append(f"the failed save does not name its file: {reports[0]}")
check = subprocess.run(["sha256sum", "--quiet", "-c", f"{out}/saved_before.sha256"],
                       cwd=f"{out}/state", capture_output=True, text=True)
if check.returncode != 0:
    problems.append("a file saved before the disk filled changed or went: "
                    + (check.stdout + check.stderr).strip().replace("\n", "; "))
for line in reports[:6]:
    print(f"reported: {line}")
saved = [l.split()[1][2:] for l in open(f"{out}/saved_before.sha256") if l.strip()]
# WM2's and the route's checkpoints are written every memory.checkpoint_period_s (30 s) by the
# background saver: a smoke run (about 15 s) attempts none, so there is no failed save to name.
saved = [name for name in saved if not name.endswith(".checkpoint")]
for name in saved:
    if not any(name in l for l in reports):
        problems.append(f"no report names the failed save of {name}")
print(f"vehicle exit {s['vehicle_exit']} (a failed save of the learnt models exits 1)")
if problems:
    print("FAIL: " + "; ".join(problems))
    sys.exit(1)
print("ok: disk full: goal reached, every failed save named with its reason, nothing saved lost")
PY
