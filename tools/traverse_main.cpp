// `traverse`: the host program, with a subcommand per job: `run` (the main job: the controller and
// the simulator in closed loop, with reports), `eval` (the held-out evaluation on generated
// courses), `course generate` (a course of a generated
// family, its floor checked), `demo` (the demo controller), `watch`
// (another process attaching to its shared-memory channels), `peek` (one shared channel of a
// running vehicle image), `nmea` (decode a GPS log),
// `can decode` (a candump log through a DBC), `can dump` (live frames from an interface), `plan`
// (the A* planner on a benchmark or a cost image), `stereo` (an image pair to a PFM disparity,
// ours or OpenCV's matchers), `calibrate stereo` (chessboard pairs to a stereo calibration),
// `classify` (the colour classifier on an image) and `sim snapshot`
// (what the simulated vehicle sees).
#include <CLI/CLI.hpp>

#include <atomic>
#include <csignal>
#include <cstring>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include "firmware_like/boards/demo/demo_command.hpp"
#include "sim/runner/course_generate.hpp"
#include "sim/runner/eval_command.hpp"
#include "sim/runner/run_command.hpp"
#include "tools/can_decode_command.hpp"
#include "tools/can_dump_command.hpp"
#include "tools/classify_command.hpp"
#include "tools/nmea_command.hpp"
#include "tools/plan_command.hpp"
#include "tools/record_info_command.hpp"
#include "tools/replay_command.hpp"
#include "tools/sim_snapshot_command.hpp"
#include "tools/stereo_calibrate_command.hpp"
#include "tools/stereo_command.hpp"
#include "tools/vehicle_peek_command.hpp"

namespace {

std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler needs a lock-free flag");

extern "C" void on_stop_signal(int) {
  g_stop.store(true);
}

void install_stop_handlers() {
  struct sigaction action = {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

}  // namespace

int main(int argc, char** argv) {
  using traverse::boards::DemoCommandOptions;
  using traverse::boards::WatchCommandOptions;

  CLI::App app{"Traverse: a 4D/RCS controller for small off-road robots"};
  app.require_subcommand(1);

  DemoCommandOptions demo;
  CLI::App* demo_cmd = app.add_subcommand(
      "demo",
      "Run the demo controller: a supervisor and modules at 50, 10 and 5 Hz over local and "
      "shared-memory channels; prints the live hierarchy and a timing summary. Stops on "
      "Ctrl-C / SIGTERM.");
  demo_cmd->add_option("--config", demo.config, "Channel placement file (TOML)")->required();
  demo_cmd->add_option("--seconds", demo.seconds, "How long to run")->capture_default_str();
  demo_cmd->add_flag("--lockstep", demo.lockstep,
                     "Virtual clock, one thread, bit-for-bit repeatable");
  demo_cmd->add_flag("--no-rt", demo.no_rt, "Do not try SCHED_FIFO and mlockall");
  demo_cmd->add_flag("--quiet", demo.quiet, "Only the summary, no live hierarchy");
  demo_cmd->add_option("--instance", demo.instance,
                       "Suffix for shared-memory segment names, to run several side by side");

  WatchCommandOptions watch;
  CLI::App* watch_cmd = app.add_subcommand(
      "watch", "Attach to a running demo's shared-memory hierarchy channel and print it");
  watch_cmd->add_option("--config", watch.config, "The demo's channel placement file")->required();
  watch_cmd->add_option("--seconds", watch.seconds, "How long to watch")->capture_default_str();
  watch_cmd->add_option("--channel", watch.channel, "Name of the hierarchy channel")
      ->capture_default_str();
  watch_cmd->add_option("--instance", watch.instance, "The demo's --instance");

  traverse::tools::PeekCommandOptions peek;
  CLI::App* peek_cmd = app.add_subcommand(
      "peek",
      "Attach to one channel a running traverse-vehicle shares ([ocu] share_channels) and print "
      "its generation once a second, read-only (docs/vehicle.md)");
  peek_cmd->add_option("--vehicle", peek.vehicle_file, "The running image's vehicle file")
      ->required();
  peek_cmd->add_option("--channel", peek.channel, "The channel (config/controller/channels.toml)")
      ->required();
  peek_cmd->add_option("--board", peek.board, "The image's --board, for one board of the split");
  peek_cmd->add_option("--seconds", peek.seconds, "How long to watch")->capture_default_str();

  traverse::drivers::gps::NmeaCommandOptions nmea;
  std::string nmea_file;
  std::string nmea_date;
  CLI::App* nmea_cmd = app.add_subcommand(
      "nmea",
      "Decode an NMEA 0183 log (a file or - for standard input): one fix per reporting cycle, "
      "then counts of accepted and rejected sentences by reason on standard error");
  nmea_cmd->add_option("FILE", nmea_file, "The log, or - for standard input")->required();
  nmea_cmd->add_flag("--json", nmea.json, "One JSON object per fix instead of a table");
  nmea_cmd->add_option("--date", nmea_date,
                       "yyyy-mm-dd for logs whose sentences carry no date (no RMC or ZDA)");

  CLI::App* can_cmd =
      app.add_subcommand("can", "CAN tools: decode a candump log, dump live frames");
  can_cmd->require_subcommand(1);
  traverse::drivers::vehicle::CanDecodeOptions can_decode;
  CLI::App* decode_cmd = can_cmd->add_subcommand(
      "decode", "Decode a candump log with a DBC file; unknown ids are counted on standard error");
  decode_cmd->add_option("--dbc", can_decode.dbc_path, "The DBC file (e.g. config/vehicle.dbc)")
      ->required();
  decode_cmd->add_option("LOG", can_decode.log_path, "The candump log (candump -l format)")
      ->required();
  decode_cmd->add_flag("--json", can_decode.json, "One JSON object per frame instead of a table");
  traverse::drivers::can::CanDumpOptions can_dump;
  CLI::App* dump_cmd = can_cmd->add_subcommand(
      "dump", "Print live frames from a SocketCAN interface in candump log format");
  dump_cmd->add_option("IFACE", can_dump.interface, "The interface, e.g. can0")->required();
  dump_cmd->add_option("--max-frames", can_dump.max_frames, "Stop after this many (0: no limit)");
  dump_cmd->add_option("--seconds", can_dump.seconds, "Stop after this long (0: no limit)");
  std::string dump_dbc;
  dump_cmd->add_option("--dbc", dump_dbc, "Decode each frame's signals with this DBC file");

  traverse::tools::PlanCommandOptions plan;
  CLI::App* plan_cmd = app.add_subcommand(
      "plan",
      "A* on a Moving AI benchmark (--map, --scen; CSV row per problem) or on a cost image "
      "(--grid, grey level = cost) with the path drawn on a copy (--out)");
  plan_cmd->add_option("--map", plan.map, "Moving AI .map file");
  plan_cmd->add_option("--scen", plan.scen, "Moving AI .map.scen file of problems on --map");
  plan_cmd->add_option("--grid", plan.grid,
                       "Cost image, 8-bit grey: 0..250 cost, 254 unknown, 255 lethal");
  plan_cmd->add_option("--start", plan.start, "Start cell X,Y (without --scen)");
  plan_cmd->add_option("--goal", plan.goal, "Goal cell X,Y (without --scen)");
  plan_cmd->add_option("--out", plan.out, "With --grid: PNG to write with the path in red");
  plan_cmd->add_option("--config", plan.config, "Planner settings (e.g. config/planner.toml)");
  plan_cmd->add_option("--heading", plan.heading_deg,
                       "With --grid: vehicle heading at the start, degrees from +x, for the bias");

  traverse::tools::StereoCommandOptions stereo;
  CLI::App* stereo_cmd = app.add_subcommand(
      "stereo",
      "Disparity of a stereo pair (left is the reference) to a PFM file, with our matcher or "
      "OpenCV's for comparison");
  stereo_cmd->add_option("--left", stereo.left, "Left (reference) image")->required();
  stereo_cmd->add_option("--right", stereo.right, "Right image")->required();
  stereo_cmd->add_option("--calib", stereo.calib,
                         "OpenCV stereo calibration (M1 D1 M2 D2 R T): rectify first");
  stereo_cmd->add_option("--num-disp", stereo.num_disparities,
                         "Disparities searched, a multiple of 16 up to 256");
  stereo_cmd->add_option("--block", stereo.block, "Correlation window, odd");
  stereo_cmd->add_option("--matcher", stereo.matcher,
                         "block (or ours), sgm (semi-global), opencv-bm or opencv-sgbm");
  stereo_cmd->add_option("--out", stereo.out, "PFM file to write")->required();

  traverse::tools::StereoCalibrateOptions calibrate_stereo;
  CLI::App* calibrate_stereo_cmd =
      traverse::tools::add_stereo_calibrate_command(app, calibrate_stereo);

  traverse::tools::ClassifyCommandOptions classify;
  CLI::App* classify_cmd = app.add_subcommand(
      "classify",
      "SP1 colour classification of one image (ground models from the ground trapezoid) drawn "
      "as a PNG: ground green, cost red");
  classify_cmd->add_option("--image", classify.image, "Colour image of one eye")->required();
  classify_cmd->add_option("--config", classify.config,
                           "Colour settings (e.g. config/color_model.toml); default: its camera");
  classify_cmd->add_option("--models", classify.models,
                           "Folder of .trvs models (a priori, or a learned set) to use");
  classify_cmd->add_option("--frames", classify.frames, "Classify the image this many times");
  classify_cmd->add_option("--out", classify.out, "PNG overlay to write")->required();

  CLI::App* sim_cmd = app.add_subcommand("sim", "Simulator tools");
  sim_cmd->require_subcommand(1);
  traverse::tools::SimSnapshotOptions snapshot;
  CLI::App* snapshot_cmd = sim_cmd->add_subcommand(
      "snapshot",
      "What the vehicle sees on a course at time T: each eye's left and right PNG images, "
      "ground-truth depth (PFM, sky = inf) and labels (palette PNG, legend in labels.txt), the "
      "eye's calibration (OpenCV YAML), and overhead.png/overhead_cost.pgm of the true cost. With "
      "no controller the vehicle is placed on the straight line from the start towards the goal "
      "at 1.3 m/s (the start pose at T = 0, facing the goal after), stopping at the goal, "
      "obstacles ignored");
  snapshot_cmd
      ->add_option("--course", snapshot.course,
                   "Course NAME (config/courses/NAME.toml) or a course file path")
      ->required();
  snapshot_cmd->add_option("--time", snapshot.time_s, "Seconds since the start")
      ->capture_default_str();
  snapshot_cmd->add_option("--out", snapshot.out, "Directory to write (created if missing)")
      ->required();
  snapshot_cmd->add_option("--width", snapshot.width, "Image width")->capture_default_str();
  snapshot_cmd->add_option("--height", snapshot.height, "Image height")->capture_default_str();
  snapshot_cmd->add_option("--eye", snapshot.eye, "left, right or both")->capture_default_str();
  snapshot_cmd->add_option("--cameras", snapshot.cameras,
                           "Camera rig file (e.g. config/sim_cameras.toml); default: built in");

  std::string record_info_file;
  CLI::App* record_info_cmd = app.add_subcommand(
      "record-info",
      "A recording (traverse run --record) as our reader finds it, as JSON: complete or cut "
      "short (and why), chunks, each channel's schema and message count. Exit 0 when complete, "
      "3 when read only up to a cut or damage, 1 when it is no MCAP file");
  record_info_cmd->add_option("file", record_info_file, "The MCAP file")->required();

  traverse::tools::ReplayOptions replay;
  std::string replay_nodes;
  CLI::App* replay_cmd = app.add_subcommand(
      "replay",
      "A recording of `traverse run --record` fed back to the controller's nodes in lockstep on "
      "the recorded clock: every node not replayed (and POSE and comms, which read devices; "
      "SP1 too unless the recording holds every camera pair it grabbed) is stood in for by the "
      "messages it wrote. --check compares every output with the "
      "recording and reports the first cycle, channel and field that differ (exit 4). A "
      "traverse-vehicle recording replays approximately, without --check. docs/recording.md");
  replay_cmd->add_option("file", replay.file, "The MCAP file")->required();
  replay_cmd->add_option("--nodes", replay_nodes,
                         "Nodes to run, comma-separated (default: spc,wm1,follower,sp2,wm2,"
                         "planner,supervisor, and sp1_left,sp1_right when their pairs are all "
                         "recorded)");
  replay_cmd->add_option("--from", replay.from_s, "Check and step from this recorded time (s)");
  replay_cmd->add_option("--to", replay.to_s, "Stop at this recorded time (s)");
  replay_cmd->add_flag("--step", replay.step,
                       "One release per Enter, printing the channels it changed ('t T' runs "
                       "to T s, 'c' to the end, 'q' quits)");
  replay_cmd->add_flag("--check", replay.check,
                       "Compare every output with the recorded one; the first difference");
  replay_cmd->add_option("--config", replay.config,
                         "Config folder to replay with (default: the recording's)");
  replay_cmd->add_option("--state", replay.state,
                         "State folder the nodes start from (default: an empty one)");
  replay_cmd->add_option("--share", replay.share,
                         "Every channel in shared memory under this [ocu] instance, for the "
                         "operator station and `traverse peek` (with --step, as it steps)");
  replay_cmd->add_option("--vehicle", replay.vehicle,
                         "With --step: steps from the operator station too, by this vehicle "
                         "file's [operator] listen and key_file (and its [ocu] instance)");

  traverse::runner::RunCommandOptions run;
  CLI::App* run_cmd = app.add_subcommand(
      "run",
      "The main job: the controller and the simulator in lockstep on a course, --runs times, "
      "each run after the first starting from the WM2 map, route and colour models the run "
      "before saved; progress while it runs, then OUT/NAME/report.json, report.md and "
      "pictures (NAME: the course file's name key). Ctrl-C / SIGTERM ends the current run (it "
      "saves nothing) and reports the runs so far. Exit 0 when every run reached the goal, 3 "
      "when one did not, 130 when stopped");
  run_cmd->add_option("--course", run.course, "Course NAME (config/courses/NAME.toml) or a file")
      ->capture_default_str();
  run_cmd->add_option("--runs", run.runs, "Runs of the course")->capture_default_str();
  run_cmd->add_flag("--fresh", run.fresh, "Forget what earlier runs saved before run 1");
  run_cmd->add_flag("--no-stereo", run.no_stereo, "Drive without stereo obstacles");
  run_cmd->add_flag(
      "--baseline", run.baseline,
      "Learning off: stereo obstacles only, no colour models, no memory between runs");
  run_cmd->add_flag("--suite", run.suite,
                    "Every LAGR-like course, learning and baseline, then OUT/summary.md");
  run_cmd->add_option("--out", run.out, "Report folder")->capture_default_str();
  run_cmd->add_option("--config", run.config, "Config folder")->capture_default_str();
  run_cmd->add_option("--size", run.size, "Camera image size WxH (the rig's is 512x384)")
      ->capture_default_str();
  run_cmd
      ->add_option("--seed", run.seed,
                   "Added to the sensors' noise seeds (GPS, IMU, cameras); the world stays the "
                   "course's")
      ->capture_default_str();
  run_cmd->add_option("--world-seed", run.world_seed,
                      "Replace the course's [world] seed (terrain, patches, scatter, texture); "
                      "the course as run goes to OUT/NAME/course.toml");
  run_cmd
      ->add_option("--seeds", run.seeds,
                   "Repeat everything with seeds --seed .. --seed + N - 1 (OUT/seed-S each), "
                   "then OUT/seeds.md: means over seeds, the figures to compare changes by")
      ->capture_default_str();
  run_cmd->add_flag("--quiet", run.quiet, "No progress lines, only each run's result");
  run_cmd->add_option("--record", run.record,
                      "Record every channel into this MCAP file (FILE_run<N>.mcap for several "
                      "runs; docs/recording.md)");
  run_cmd->add_option("--record-compression", run.record_compression, "zstd, lz4 or none")
      ->check(CLI::IsMember({"zstd", "lz4", "none"}))
      ->capture_default_str();
  run_cmd
      ->add_option("--record-pair-period", run.record_pair_period_s,
                   "With --record: SP1's raw camera pairs at most one per this many seconds "
                   "(0: every pair, which replay needs to run SP1 again)")
      ->check(CLI::Range(0.0, 3600.0))
      ->capture_default_str();

  traverse::runner::CourseGenerateOptions generate;
  CLI::App* course_cmd = app.add_subcommand("course", "Course tools");
  course_cmd->require_subcommand(1);
  std::string family_names;
  for (std::string_view name : traverse::sim::course_family_names())
    family_names += (family_names.empty() ? "" : ", ") + std::string(name);
  CLI::App* generate_cmd = course_cmd->add_subcommand(
      "generate",
      "Write an ordinary course file of a generated family (docs/courses.md \"Generated "
      "families\"): the same file for the same family and seed; goal 80-150 m away at any "
      "bearing; the floor (the shortest clear path) checked, up to 8 draws, and the time limit "
      "set to 3x its time (at least 180 s). Prints the file, family, seed, goal distance and "
      "bearing, floor length and time. Families: " +
          family_names);
  generate_cmd->add_option("--family", generate.family, "One of: " + family_names)->required();
  generate_cmd->add_option("--seed", generate.seed, "The draw: any unsigned 64-bit number")
      ->required();
  generate_cmd->add_option("--out", generate.out, "The course file to write")->required();
  generate_cmd->add_option("--config", generate.config, "Config folder (comms.toml: body, speed)")
      ->capture_default_str();

  traverse::runner::EvalCommandOptions eval;
  CLI::App* eval_cmd = app.add_subcommand(
      "eval",
      "The held-out evaluation (docs/learning-eval.md): --count generated courses of --family "
      "from seed --from, each driven by the learning controller (3 runs from nothing) and the "
      "baseline (1 run), then OUT/summary.md and summary.json: per course the runs against the "
      "floor and the baseline, for the family the means and 95% intervals of run1/baseline, "
      "run3/baseline, run3/run1 and run3/floor and the failure rates. Tune on seeds 0-999, "
      "report on 10000-10049. Exit 0 when every course ran, 1 on an error, 130 when stopped");
  eval_cmd->add_option("--family", eval.family, "One of: " + family_names)->required();
  eval_cmd->add_option("--from", eval.from, "The first seed")->required();
  eval_cmd->add_option("--count", eval.count, "How many seeds (courses), 1 to 1000")
      ->capture_default_str();
  eval_cmd->add_option("--jobs", eval.jobs, "Courses driven at once (worker processes)")
      ->capture_default_str();
  eval_cmd->add_option("--out", eval.out, "Report folder")->capture_default_str();
  eval_cmd->add_option("--config", eval.config, "Config folder")->capture_default_str();
  eval_cmd->add_option("--size", eval.size, "Camera image size WxH (the rig's is 512x384)")
      ->capture_default_str();
  eval_cmd->add_flag("--quiet", eval.quiet, "No line per finished course, only the summary");

  CLI11_PARSE(app, argc, argv);
  install_stop_handlers();

  if (*demo_cmd)
    return traverse::boards::run_demo_command(demo, g_stop, std::cout, std::cerr);
  if (*watch_cmd)
    return traverse::boards::run_watch_command(watch, g_stop, std::cout, std::cerr);
  if (*peek_cmd)
    return traverse::tools::run_peek_command(peek, g_stop, std::cout, std::cerr);
  if (*nmea_cmd) {
    if (!nmea_date.empty())
      nmea.date = nmea_date;
    return traverse::drivers::gps::run_nmea_file(nmea, nmea_file, std::cin, std::cout, std::cerr);
  }
  if (*plan_cmd) {
    plan.heading_set = plan_cmd->count("--heading") > 0;
    return traverse::tools::run_plan_command(plan, std::cout, std::cerr);
  }
  if (*stereo_cmd)
    return traverse::tools::run_stereo_command(stereo, std::cout, std::cerr);
  if (*calibrate_stereo_cmd)
    return traverse::tools::run_stereo_calibrate_command(calibrate_stereo, std::cout, std::cerr);
  if (*classify_cmd)
    return traverse::tools::run_classify_command(classify, std::cout, std::cerr);
  if (*snapshot_cmd)
    return traverse::tools::run_sim_snapshot_command(snapshot, std::cout, std::cerr);
  if (*generate_cmd)
    return traverse::runner::run_course_generate_command(generate, std::cout, std::cerr);
  if (*eval_cmd) {
    eval.stop = &g_stop;
    return traverse::runner::run_eval_command(eval, std::cout, std::cerr);
  }
  if (*replay_cmd) {
    std::stringstream list(replay_nodes);
    for (std::string n; std::getline(list, n, ',');)
      if (!n.empty())
        replay.nodes.push_back(n);
    return traverse::tools::run_replay_command(replay, std::cin, std::cout, std::cerr);
  }
  if (*record_info_cmd)
    return traverse::tools::run_record_info_command(record_info_file, std::cout, std::cerr);
  if (*run_cmd) {
    run.stop = &g_stop;
    run.world_seed_set = run_cmd->count("--world-seed") > 0;
    return traverse::runner::run_run_command(run, std::cout, std::cerr);
  }
  if (*decode_cmd)
    return traverse::drivers::vehicle::run_can_decode(can_decode, std::cout, std::cerr);
  if (*dump_cmd) {
    auto dbc = std::make_unique<traverse::drivers::vehicle::Dbc>();
    std::unique_ptr<traverse::drivers::vehicle::DbcFrameAnnotator> annotator;
    if (!dump_dbc.empty()) {
      traverse::rcs::ConfigError error;
      if (!dbc->load_file(dump_dbc, error)) {
        std::cerr << "error: " << error.to_string() << "\n";
        return 1;
      }
      annotator = std::make_unique<traverse::drivers::vehicle::DbcFrameAnnotator>(*dbc);
      can_dump.annotator = annotator.get();
    }
    return traverse::drivers::can::run_can_dump(can_dump, g_stop, std::cout, std::cerr);
  }
  return 2;
}
