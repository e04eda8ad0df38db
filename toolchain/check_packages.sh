#!/usr/bin/env bash
# shellcheck disable=SC2015  # `check && ok || fail`: ok only prints, it never fails
# Checks the vehicle image's .deb packages that toolchain/package.sh wrote (docs/building.md
# "Packages"), one per architecture, without installing them:
#   - control (dpkg-deb -I): name, architecture, version, maintainer, Depends on the board's own
#     libc6/libstdc++6/libgcc-s1 (no cross-toolchain names), maintainer scripts, and every file
#     under /etc/traverse a conffile;
#   - contents (dpkg-deb -c): the program, the systemd unit, the sysusers.d entry, the config;
#   - the program (readelf -h): ELF class and machine of the architecture (X86-64, AArch64, ARM
#     with the hard-float ABI);
#   - the unit: the keys docs/vehicle.md promises, and `systemd-analyze verify` when present;
#   - the packaged program run (natively or under qemu-aarch64 / qemu-arm): --version names the
#     package's version, and it starts idle from the packaged /etc/traverse against stand-in
#     devices (a CAN socket and two ptys, made by python3), then stops with exit 0.
# Usage: toolchain/check_packages.sh DIR [ARCH...]   (default ARCH: amd64 arm64 armhf)
#        --no-run skips running the programs.
set -euo pipefail

run=1
dir=""
arches=()
for arg in "$@"; do
  case "$arg" in
    -h | --help)
      sed -n '3,16p' "$0" | sed 's/^# \{0,1\}//'
      exit 0
      ;;
    --no-run) run=0 ;;
    amd64 | arm64 | armhf) arches+=("$arg") ;;
    -*) echo "check_packages.sh: unknown option '$arg' (try --help)" >&2; exit 2 ;;
    *)
      if [ -n "$dir" ]; then
        echo "check_packages.sh: one folder only ('$dir', then '$arg')" >&2
        exit 2
      fi
      dir=$arg
      ;;
  esac
done
[ -n "$dir" ] || { echo "usage: check_packages.sh DIR [ARCH...] [--no-run]" >&2; exit 2; }
[ ${#arches[@]} -gt 0 ] || arches=(amd64 arm64 armhf)

failures=0
fail() {
  echo "  FAIL: $*"
  failures=$((failures + 1))
}
ok() { echo "  ok: $*"; }

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# Stand-in devices for a start-up run: a SOCK_SEQPACKET listener (the CAN link, as traverse-sim
# offers it) and two ptys (GPS, IMU); runs the command with the paths substituted and reports
# its exit code and output.
start_up_run() {
  python3 - "$@" <<'PY'
import os, socket, subprocess, sys, tempfile
root = sys.argv[1]
emulator = sys.argv[2:]
with tempfile.TemporaryDirectory() as tmp:
    can = os.path.join(tmp, "can.sock")
    listener = socket.socket(socket.AF_UNIX, socket.SOCK_SEQPACKET)
    listener.bind(can)
    listener.listen(4)
    gps_master, gps_slave = os.openpty()
    imu_master, imu_slave = os.openpty()
    # Beside the packaged vehicle files, with their relative paths: the packaged layout is what
    # is under test.
    vehicle = os.path.join(root, "etc/traverse/vehicle/check.toml")
    with open(vehicle, "w") as f:
        f.write(f'''[vehicle]
name = "package check"
config_dir = ".."
rate_groups = "../controller/rate_groups_vehicle.toml"
state_dir = "{tmp}/state"
[can]
interface = "unix:{can}"
[gps]
port = "{os.ttyname(gps_slave)}"
[imu]
port = "{os.ttyname(imu_slave)}"
[timing]
sched_fifo = false
lock_memory = false
''')
    goal = os.path.join(tmp, "goal.toml")
    with open(goal, "w") as f:
        f.write('[goal]\nutm_zone = 17\nhemisphere = "north"\neasting = 585123.5\n'
                'northing = 4501234.25\n')
    program = os.path.join(root, "usr/bin/traverse-vehicle")
    result = subprocess.run(emulator + [program, "--vehicle", vehicle, "--goal", goal,
                                        "--seconds", "1"],
                            capture_output=True, text=True, timeout=120)
    sys.stdout.write(result.stdout + result.stderr)
    sys.exit(result.returncode)
PY
}

for arch in "${arches[@]}"; do
  case $arch in
    amd64) machine="Advanced Micro Devices X86-64" class=ELF64 emulator=() ;;
    arm64) machine="AArch64" class=ELF64 emulator=(qemu-aarch64 -L /usr/aarch64-linux-gnu) ;;
    armhf) machine="ARM" class=ELF32 emulator=(qemu-arm -L /usr/arm-linux-gnueabihf) ;;
  esac
  mapfile -t debs < <(find "$dir" -maxdepth 1 -name "traverse-vehicle_*_${arch}.deb" | sort)
  echo "== $arch: ${debs[*]:-no package}"
  if [ ${#debs[@]} -ne 1 ]; then
    fail "expected one traverse-vehicle_*_${arch}.deb in $dir, found ${#debs[@]}"
    continue
  fi
  deb=${debs[0]}

  # Control fields and scripts.
  info=$(dpkg-deb -I "$deb")
  field() { dpkg-deb -f "$deb" "$1"; }
  [ "$(field Package)" = traverse-vehicle ] && ok "Package: traverse-vehicle" ||
    fail "Package is '$(field Package)'"
  [ "$(field Architecture)" = "$arch" ] && ok "Architecture: $arch" ||
    fail "Architecture is '$(field Architecture)'"
  version=$(field Version)
  case "$(basename "$deb")" in
    "traverse-vehicle_${version}_${arch}.deb") ok "Version: $version (as in the file name)" ;;
    *) fail "Version '$version' does not match the file name $(basename "$deb")" ;;
  esac
  [ -n "$(field Maintainer)" ] && ok "Maintainer: $(field Maintainer)" || fail "no Maintainer"
  depends=$(field Depends)
  if [[ "$depends" == *libc6* && "$depends" == *libstdc++6* && "$depends" == *libgcc-s1* &&
    "$depends" != *-cross* && "$depends" != *:* ]]; then
    ok "Depends: $depends"
  else
    fail "Depends is '$depends' (want libc6, libstdc++6, libgcc-s1 without cross names)"
  fi
  for script in postinst prerm postrm; do
    if grep -Eq "^ +[0-9]+ bytes, +[0-9]+ lines +\* +$script " <<<"$info"; then
      ok "$script (executable)"
    else
      fail "no executable $script"
    fi
  done

  # Contents.
  contents=$(dpkg-deb -c "$deb" | awk '{print $6}')
  for path in ./usr/bin/traverse-vehicle ./lib/systemd/system/traverse-vehicle@.service \
    ./usr/lib/sysusers.d/traverse-vehicle.conf ./etc/traverse/vehicle.dbc \
    ./etc/traverse/supervisor.toml ./etc/traverse/controller/channels.toml \
    ./etc/traverse/controller/rate_groups_vehicle.toml ./etc/traverse/vehicle/sim.toml \
    ./etc/traverse/color_models/mulch.trvs; do
    grep -qxF "$path" <<<"$contents" && ok "contains ${path#.}" || fail "missing ${path#.}"
  done

  root=$work/$arch
  mkdir -p "$root/DEBIAN"
  dpkg-deb -x "$deb" "$root"
  dpkg-deb -e "$deb" "$root/DEBIAN"
  etc_files=$(cd "$root" && find etc -type f | sed 's|^|/|' | sort)
  conffiles=$(sort "$root/DEBIAN/conffiles" 2>/dev/null || true)
  if [ -n "$etc_files" ] && [ "$etc_files" = "$conffiles" ]; then
    ok "conffiles: all $(wc -l <<<"$etc_files") files under /etc/traverse"
  else
    fail "conffiles differ from the files under /etc: $(diff <(echo "$etc_files") \
      <(echo "$conffiles") | tr '\n' ' ')"
  fi

  # The program's architecture.
  header=$(readelf -h "$root/usr/bin/traverse-vehicle")
  got_machine=$(sed -n 's/^ *Machine: *//p' <<<"$header")
  got_class=$(sed -n 's/^ *Class: *//p' <<<"$header")
  [ "$got_machine" = "$machine" ] && [ "$got_class" = "$class" ] &&
    ok "readelf -h: $got_class, $got_machine" ||
    fail "readelf -h: $got_class, $got_machine (want $class, $machine)"
  if [ "$arch" = armhf ]; then
    grep -q 'hard-float ABI' <<<"$header" && ok "readelf -h: hard-float ABI" ||
      fail "readelf -h: not the hard-float ABI: $(grep Flags <<<"$header")"
  fi

  # The unit.
  unit=$root/lib/systemd/system/traverse-vehicle@.service
  for line in 'Type=notify' 'NotifyAccess=main' 'WatchdogSec=[0-9]+' 'Restart=on-failure' \
    'RestartSec=[0-9]+' 'LimitRTPRIO=[0-9]+' 'LimitMEMLOCK=infinity' \
    'AmbientCapabilities=CAP_SYS_NICE CAP_IPC_LOCK' 'User=traverse' 'StateDirectory=traverse/%i' \
    'KillSignal=SIG(INT|TERM)' 'TimeoutStopSec=[0-9]+' \
    'ExecStart=/usr/bin/traverse-vehicle --vehicle /etc/traverse/vehicle/%i.toml --goal /var/lib/traverse/%i/goal.toml --state /var/lib/traverse/%i'; do
    grep -Eqx "$line" "$unit" && ok "unit: $line" || fail "unit lacks $line"
  done
  grep -Eq '^u traverse ' "$root/usr/lib/sysusers.d/traverse-vehicle.conf" &&
    ok "sysusers.d: user traverse" || fail "sysusers.d: no user traverse"
  if command -v systemd-analyze >/dev/null; then
    # An instance of the template, against the package's own tree (so ExecStart's program is the
    # packaged one) with the build machine's targets and slices beside it, which the unit's
    # ordering and the default dependencies name; messages about those are not the unit's.
    for system_unit in /lib/systemd/system/*.target /lib/systemd/system/*.slice \
      /lib/systemd/system/systemd-networkd.service; do
      [ -e "$root/lib/systemd/system/${system_unit##*/}" ] || cp -P "$system_unit" \
        "$root/lib/systemd/system/" 2>/dev/null || true
    done
    verify=$(systemd-analyze verify --root="$root" \
      "$root/lib/systemd/system/traverse-vehicle@check.service" 2>&1 || true)
    problems=$(grep -F 'traverse-vehicle@' <<<"$verify" || true)
    [ -z "$problems" ] && ok "systemd-analyze verify: no complaint about the unit" ||
      fail "systemd-analyze verify: $problems"
  else
    echo "  skipped: systemd-analyze verify (systemd-analyze not installed)"
  fi

  # The packaged program, run.
  if [ "$run" = 0 ]; then
    echo "  skipped: running the program (--no-run)"
  elif [ ${#emulator[@]} -gt 0 ] && ! command -v "${emulator[0]}" >/dev/null; then
    echo "  skipped: running the program (${emulator[0]} not installed)"
  else
    said=$("${emulator[@]}" "$root/usr/bin/traverse-vehicle" --version 2>&1 || true)
    [[ "$said" =~ ^traverse-vehicle\ ${version//./\\.}\ \(commit\ [0-9a-f]+(-dirty)?\)$ ]] &&
      ok "${emulator[0]:-native} --version: $said" ||
      fail "--version says '$said' (want traverse-vehicle $version (commit ...))"
    if said=$(start_up_run "$root" "${emulator[@]}" 2>&1) &&
      grep -q '^idle: wheels held at zero until started$' <<<"$said" &&
      grep -q '^stopping: time limit' <<<"$said"; then
      ok "starts idle from the packaged /etc/traverse and stops with exit 0"
    else
      fail "start-up from the packaged /etc/traverse: $(tail -n 5 <<<"$said" | tr '\n' ' ')"
    fi
  fi
done

echo
if [ "$failures" -gt 0 ]; then
  echo "check_packages: $failures problem(s)"
  exit 1
fi
echo "check_packages: ${arches[*]}: all checks passed"
