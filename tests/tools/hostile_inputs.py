#!/usr/bin/env python3
"""Every program and subcommand against hostile inputs (issue 29's must-show: no abort, no crash,
no hang over 10 s, every refusal with a reason).

Each case gives one input of one command line a hostile file in place of a good one: empty,
random bytes, text with NULs and invalid UTF-8, one 1 MB line, a folder, a FIFO nobody writes,
a symlink loop, a missing path, /dev/zero (endless), a truncated copy of the good file, and for
images a PNG whose header declares 60000 x 60000 pixels. A case passes when the program ends by
itself with an exit code (no signal: 134 is an abort, 139 a crash), within the limit, prints no
sanitizer report, and, when it refuses (exit code not 0), says why in a line that names the
input (its path or its file name).

  hostile_inputs.py --traverse PATH --sim PATH --vehicle PATH --ocu PATH --source SOURCE_DIR
                    --work SCRATCH
                    [--time-factor K] [-k NAME]
"""
import argparse
import os
import random
import shutil
import struct
import subprocess
import sys
import zlib

LIMIT_S = 10.0


def png_bomb(path):
    """A valid PNG signature and IHDR declaring 60000 x 60000 RGB, then a tiny IDAT and IEND."""
    def chunk(kind, data):
        return (struct.pack(">I", len(data)) + kind + data +
                struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))
    ihdr = struct.pack(">IIBBBBB", 60000, 60000, 8, 2, 0, 0, 0)
    body = chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(b"\0" * 1024)) + chunk(b"IEND", b"")
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + body)


def make_hostiles(work, good):
    """The hostile stand-ins for one good input: {name: path}."""
    rng = random.Random(29)
    h = {}
    def write(name, data):
        p = os.path.join(work, name)
        with open(p, "wb") as f:
            f.write(data)
        h[name] = p
    write("empty", b"")
    write("random_bytes", bytes(rng.getrandbits(8) for _ in range(65536)))
    write("nul_and_bad_utf8", b"key = \"\x00\xff\xfe\xc3\x28\"\n\x00\x00[table\n\xed\xa0\x80=1\n")
    write("one_megabyte_line", b"x" * (1 << 20))
    if good and os.path.isfile(good):
        with open(good, "rb") as f:
            data = f.read()
        # Cut at the middle; a text file just after the next opening quote past it, so the cut
        # copy can never be a shorter valid file (half of a TOML file may end between tables).
        cut = len(data) // 2
        if good.endswith(".toml"):
            quote = data.find(b'= "', cut)
            cut = quote + 3 if quote >= 0 else cut
        write("truncated_" + os.path.basename(good), data[:cut])
    folder = os.path.join(work, "a_folder")
    os.makedirs(folder, exist_ok=True)
    h["a_folder"] = folder
    fifo = os.path.join(work, "a_fifo")
    if not os.path.exists(fifo):
        os.mkfifo(fifo)
    h["a_fifo"] = fifo
    loop = os.path.join(work, "symlink_loop")
    if not os.path.lexists(loop):
        os.symlink("symlink_loop", loop)
    h["symlink_loop"] = loop
    h["missing"] = os.path.join(work, "no_such_file")
    h["dev_zero"] = "/dev/zero"
    return h


def sanitizer_report(text):
    return ("runtime error:" in text or "AddressSanitizer" in text or
            "LeakSanitizer" in text or "UndefinedBehaviorSanitizer" in text)


def run_case(name, argv, hostile_path, limit_s, cwd):
    try:
        p = subprocess.run(argv, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                           stderr=subprocess.PIPE, timeout=limit_s, cwd=cwd)
    except subprocess.TimeoutExpired:
        return "hung: still running after %.0f s" % limit_s
    out = (p.stdout + p.stderr).decode("utf-8", "replace")
    if p.returncode < 0:
        return "killed by signal %d\n%s" % (-p.returncode, out[-2000:])
    if p.returncode in (134, 139):
        return "exit %d (abort or crash)\n%s" % (p.returncode, out[-2000:])
    if sanitizer_report(out):
        return "sanitizer report\n%s" % out[-3000:]
    if p.returncode != 0:
        base = os.path.basename(hostile_path.rstrip("/"))
        if not out.strip():
            return "refused (exit %d) without a word" % p.returncode
        if hostile_path not in out and base not in out:
            return "refused (exit %d) without naming %s:\n%s" % (p.returncode, base, out[-1000:])
    return None


# Inputs read as streams, as a pipe or standard input is: a FIFO nobody writes or /dev/zero is a
# stream that has not ended, and the tool waits for its end as `cat` would. Every other hostile
# file is still given to them.
STREAMS = {"nmea", "can_decode_log"}


def commands(t, sim, veh, ocu, src, scratch):
    """(name, good input, [argv with {} for the input]) for every program and subcommand."""
    cfg = os.path.join(src, "config")
    fx = os.path.join(src, "tests", "fixtures")
    png = os.path.join(fx, "color", "grass_lower_half.png")
    wall = os.path.join(src, "tests", "tools", "wall_16.png")
    dbc = os.path.join(cfg, "vehicle.dbc")
    log = os.path.join(fx, "candump", "motohawk_trace.log")
    amap = os.path.join(fx, "movingai", "arena.map")
    scen = os.path.join(fx, "movingai", "arena.map.scen")
    nmea = os.path.join(fx, "nmea", "GPSmap-76S.log")
    smoke = os.path.join(cfg, "courses", "smoke.toml")
    goal = os.path.join(scratch, "goal.toml")
    with open(goal, "w") as f:
        f.write("# a good goal file for the cases that break the vehicle file\n"
                "[goal]\nutm_zone = 18\nhemisphere = \"north\"\neasting = 500000.0\nnorthing = 4400000.0\n"
                "tolerance_m = 2.0\ntime_limit_s = 60.0\n")
    out = lambda n: os.path.join(scratch, "out_" + n)
    return [
        ("nmea", nmea, [t, "nmea", "{}"]),
        ("can_decode_dbc", dbc, [t, "can", "decode", "--dbc", "{}", log]),
        ("can_decode_log", log, [t, "can", "decode", "--dbc", dbc, "{}"]),
        ("plan_map", amap, [t, "plan", "--map", "{}", "--scen", scen]),
        ("plan_scen", scen, [t, "plan", "--map", amap, "--scen", "{}"]),
        ("plan_grid", wall, [t, "plan", "--grid", "{}", "--start", "1,1", "--goal", "10,10",
                             "--out", out("plan.png")]),
        ("plan_config", os.path.join(cfg, "planner.toml"),
         [t, "plan", "--map", amap, "--scen", scen, "--config", "{}"]),
        ("stereo_left", png, [t, "stereo", "--left", "{}", "--right", png, "--out", out("d.pfm")]),
        ("stereo_calib", None, [t, "stereo", "--left", png, "--right", png, "--calib", "{}",
                                "--out", out("d.pfm")]),
        ("classify_image", png, [t, "classify", "--image", "{}", "--out", out("c.png")]),
        ("classify_config", os.path.join(cfg, "color_model.toml"),
         [t, "classify", "--image", png, "--config", "{}", "--out", out("c.png")]),
        ("classify_models", None, [t, "classify", "--image", png, "--models", "{}",
                                   "--out", out("c.png")]),
        ("calibrate_list", None, [t, "calibrate", "stereo", "--list", "{}", "--board-cols", "9",
                                  "--board-rows", "6", "--square", "0.025",
                                  "--out", out("cal.yml")]),
        ("sim_snapshot_course", smoke, [t, "sim", "snapshot", "--course", "{}",
                                        "--out", out("snap")]),
        ("sim_snapshot_cameras", os.path.join(cfg, "sim_cameras.toml"),
         [t, "sim", "snapshot", "--course", "smoke", "--cameras", "{}", "--out", out("snap")]),
        ("run_course", smoke, [t, "run", "--course", "{}", "--runs", "1", "--quiet",
                               "--out", out("run")]),
        ("run_config", None, [t, "run", "--course", "smoke", "--config", "{}", "--runs", "1",
                              "--quiet", "--out", out("run")]),
        ("demo_config", os.path.join(cfg, "demo", "channels.toml"),
         [t, "demo", "--config", "{}", "--seconds", "0.2", "--no-rt", "--quiet",
          "--instance", "hostile"]),
        ("watch_config", os.path.join(cfg, "demo", "channels.toml"),
         [t, "watch", "--config", "{}", "--seconds", "0.2", "--instance", "hostile"]),
        ("sim_course", smoke, [sim, "--course", "{}", "--seconds", "0.1",
                               "--can-socket", os.path.join(scratch, "can.sock"),
                               "--camera-rate", "0", "--status", "0"]),
        ("vehicle_file", os.path.join(cfg, "vehicle", "sim.toml"),
         [veh, "--vehicle", "{}", "--goal", goal, "--seconds", "0.1",
          "--state", os.path.join(scratch, "state")]),
        ("peek_vehicle", os.path.join(cfg, "vehicle", "sim.toml"),
         [t, "peek", "--vehicle", "{}", "--channel", "wm1.surface", "--seconds", "0"]),
        ("ocu_vehicle", os.path.join(cfg, "vehicle", "sim.toml"),
         [ocu, "--vehicle", "{}", "--port", "0"]),
        ("ocu_keygen_out", None, [ocu, "keygen", "--out", "{}"]),
        ("vehicle_goal", None, [veh, "--vehicle", os.path.join(cfg, "vehicle", "sim.toml"),
                                "--goal", "{}", "--seconds", "0.1",
                                "--state", os.path.join(scratch, "state")]),
    ]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--traverse", required=True, help="the traverse program")
    ap.add_argument("--sim", required=True, help="the traverse-sim program")
    ap.add_argument("--vehicle", required=True, help="the traverse-vehicle program")
    ap.add_argument("--ocu", required=True, help="the traverse-ocu program")
    ap.add_argument("--source", required=True, help="the source folder")
    ap.add_argument("--work", required=True, help="a scratch folder (emptied first)")
    ap.add_argument("--time-factor", type=float, default=1.0,
                    help="scales the 10 s hang limit (sanitizer builds run slower)")
    ap.add_argument("-k", default="", help="only the commands whose name contains this")
    args = ap.parse_args()
    shutil.rmtree(args.work, ignore_errors=True)
    os.makedirs(args.work)
    limit = LIMIT_S * args.time_factor
    failures = []
    passed = 0
    work = os.path.abspath(args.work)
    programs = [os.path.abspath(p) for p in (args.traverse, args.sim, args.vehicle, args.ocu)]
    for name, good, argv in commands(*programs, os.path.abspath(args.source), work):
        if args.k and args.k not in name:
            continue
        if not os.path.exists(argv[0]):
            failures.append("%s: %s is not built" % (name, argv[0]))
            continue
        case_dir = os.path.join(work, name)
        os.makedirs(case_dir, exist_ok=True)
        hostiles = make_hostiles(case_dir, good)
        if name.startswith(("plan_grid", "stereo_left", "classify_image")):
            bomb = os.path.join(case_dir, "bomb_60000x60000.png")
            png_bomb(bomb)
            hostiles["png_bomb"] = bomb
        if name in STREAMS:
            del hostiles["a_fifo"], hostiles["dev_zero"]
        for kind, path in sorted(hostiles.items()):
            full = [a.replace("{}", path) for a in argv]
            why = run_case(name, full, path, limit, case_dir)
            if why:
                failures.append("%s with %s: %s" % (name, kind, why))
                print("FAIL %s with %s: %s" % (name, kind, why.splitlines()[0]), flush=True)
            else:
                passed += 1
    for f in failures:
        print("\n--- " + f)
    print("\n%d passed, %d failed" % (passed, len(failures)))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
