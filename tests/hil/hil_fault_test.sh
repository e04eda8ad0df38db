#!/usr/bin/env bash
# One row of the fault matrix (docs/faults.md) in hardware in the loop: toolchain/hil.sh on the
# smoke course with traverse-sim's --fault KIND from 6 s for a few seconds, then the behaviour
# docs/faults.md expects, asserted only where it does not depend on the machine's speed: the
# goal reached by the simulator's truth after the fault, the report lines in the vehicle's log,
# and for the CAN faults the wheels commanded to zero within a bound taken from config/comms.toml
# (the timeout plus the stop ramp from the top speed) plus a generous slack; with both cameras
# lost, a stop while blind (BG1's [perception] max_pair_age_s). What the controller
# is expected to do but does not yet is printed as "NOT MET", never asserted (docs/faults.md
# says which).
#   hil_fault_test.sh TRAVERSE_SIM TRAVERSE_VEHICLE OUT_DIR KIND
set -euo pipefail
sim=$1 vehicle=$2 out=$3 kind=$4
cd "$(dirname "$0")/../.."
case $kind in
  can-silence|can-busoff) window=6:4 ;;
  gps-silence|gps-jump) window=6:6 ;;
  imu-garbage) window=6:6 ;;
  camera-frozen-left|cameras-lost) window=6:6 ;;
  *) echo "hil_fault_test.sh: unknown kind $kind" >&2; exit 2 ;;
esac
mkdir -p "$out"
bash toolchain/hil.sh --course smoke --sim "$sim" --vehicle-bin "$vehicle" --out "$out" \
  --fault "$kind@$window" | tee "$out.last"
python3 - "$out" "$kind" <<'PY'
import json, re, sys, tomllib
out, kind = sys.argv[1], sys.argv[2]
s = json.load(open(f"{out}/summary.json"))
sim = json.load(open(f"{out}/sim.json"))
# The run's own folder names (e.g. .../gps-jump/links/gps) must not match a report pattern.
log = open(f"{out}/vehicle.log").read().replace(out, "OUT")
comms = tomllib.load(open("config/comms.toml", "rb"))
problems, not_met, notes = [], [], []
f = s["faults"][0]
if not (f["begun"] and f["ended"]):
    problems.append(f"the fault window did not run whole: {f}")
if not s["reached_goal"]:
    problems.append("the simulator's truth: goal not reached after the fault")
if s["mission"] != "SUCCEEDED":
    problems.append(f"mission {s['mission']}, not SUCCEEDED")
if s["allocations_after_start"] != 0:
    problems.append(f"{s['allocations_after_start']} allocations after start")
if s["vehicle_exit"] != 0 or s["sim_exit"] != 0:
    problems.append(f"exit codes: vehicle {s['vehicle_exit']}, sim {s['sim_exit']}")
def says(pattern, what):
    if not re.search(pattern, log, re.M):
        problems.append(f"the vehicle log does not say {what} ({pattern!r})")
limits, timeouts = comms.get("limits", {}), comms.get("timeouts", {})
ramp_s = limits.get("max_speed_mps", 1.5) / limits.get("max_decel_mps2", 2.0)
slack_s = 1.5  # a loaded machine's late cycles; the figure itself is printed, not asserted
if kind in ("can-silence", "can-busoff"):
    # Silence: BG0's status timeout, then its stop ramp. Bus-off: nothing reaches the drive base,
    # whose own 100 ms command watchdog stops the wheels.
    timeout_s = (timeouts.get("status_ms", 100) if kind == "can-silence" else 100) / 1000
    bound = timeout_s + ramp_s + slack_s
    z = f["commanded_zero_after_s"]
    if z < 0 or z > bound:
        problems.append(f"wheels commanded zero after {z} s, bound {bound:.2f} s "
                        f"({timeout_s} s timeout + {ramp_s:.2f} s ramp + {slack_s} s slack)")
    says(r"^can: LOST", "that the drive base went silent")
    says(r"^can: back", "that the drive base came back")
    says(r"^supervisor: degraded:.* module", "the supervisor's degraded module")
    if f["moving_again_after_end_s"] < 0:
        problems.append("the vehicle never moved again after the fault")
    if kind == "can-busoff":
        # BG0 asks for error frames: the bus-off is its own fault, named, and so is its end.
        says(r"^can: BUS-OFF", "that the bus went off")
        says(r"^can: bus-off ended", "that the bus-off ended")
elif kind == "gps-silence":
    says(r"^supervisor: degraded: gps", "that the supervisor went to the local pose")
    says(r"^supervisor: degraded: none|^supervisor: degraded:(?!.*gps)", "that GPS came back")
    if f["distance_in_fault_m"] < 1.0:
        problems.append(f"drove {f['distance_in_fault_m']} m on the local pose, not on")
    if f["stopped_after_s"] >= 0:
        not_met.append(f"stopped {f['stopped_after_s']} s into the GPS silence")
elif kind == "gps-jump":
    if sim["gps_sentences_moved"] <= 0:
        problems.append("no GPS sentence was moved")
    # POSE's gate refuses the moved fixes and, after max_consecutive_rejections, resets to them.
    says(r"^gps: POSE refuses fixes: \d+ rejected", "that POSE refuses the jumped fixes")
    says(r"^gps: POSE reset to the fixes", "that POSE reset to the fixes")
    notes.append("the reset to the jumped fixes is by design (25 refusals): the controller "
                 "then drives on a pose 20 m off until the jump ends and it resets back")
elif kind == "imu-garbage":
    if sim["serial_bytes_garbled"] <= 0:
        problems.append("no IMU byte was garbled")
    says(r"^imu: bad frames \d+", "that the IMU frames are refused")
    says(r"imu BAD", "imu BAD on a progress line")
    says(r"^imu: good frames again", "that good IMU frames came back")
elif kind == "camera-frozen-left":
    says(r"^sp1_left camera: FROZEN", "that the left eye is frozen")
    says(r"^sp1_left camera: no longer frozen", "that the left eye came back")
    if re.search(r"^sp1_right camera: FROZEN", log, re.M):
        problems.append("the right eye, which was not frozen, was reported frozen")
elif kind == "cameras-lost":
    if sim["camera_frames_withheld"] <= 0:
        problems.append("no camera pair was withheld")
    says(r"^sp1_left camera: source lost", "that the left eye was lost")
    says(r"^sp1_right camera: source lost", "that the right eye was lost")
    # BG1's perception rule: no fresh pair for max_pair_age_s (1 s), then the stop ramp.
    if f["stopped_after_s"] < 0:
        problems.append(f"did not slow to a stop blind: drove {f['distance_in_fault_m']} m "
                        f"in {f['duration_s']} s without cameras")
    says(r"^supervisor: degraded:.* perception", "the supervisor's degraded perception")
    says(r"eyes (?!ok )\S+ (?!ok )\S+ ", "a progress line with neither eye ok")
print(f"{kind}: {json.dumps(f)}")
for n in not_met:
    print(f"NOT MET (docs/faults.md): {n}")
for n in notes:
    print(f"NOTE (met as expected; what it costs): {n}")
if problems:
    print("FAIL: " + "; ".join(problems))
    sys.exit(1)
print(f"ok: {kind}: the expected behaviour that is asserted holds; goal reached after the fault")
PY
