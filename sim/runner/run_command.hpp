// `traverse run`: the main job (issue: closed loop; DESIGN.md section 8). Runs the controller and
// the simulator in lockstep on a course N times, runs 2..N starting from what the run before
// saved (WM2 map, route, colour models), with progress on the way, and writes report.json,
// report.md and the pictures per course into OUT/<the course's name>/ (never a path taken from
// the command line); --suite runs every LAGR-like course with the learning
// controller and the baseline and writes one summary. Host builds only (the simulator).
#pragma once

#include <atomic>
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "sim/runner/run_report.hpp"

namespace traverse::runner {

struct RunCommandOptions {
  std::string course = "trap";
  int runs = 3;
  bool fresh = false;
  bool no_stereo = false;
  bool baseline = false;
  bool suite = false;
  std::string out = "runs";
  std::string config = "config";
  std::string size = "256x192";  // rendered image size per camera
  std::uint32_t seed = 0;  // added to the sensors' noise seeds only; the world stays the course's
  // Set: replaces the course's [world] seed (terrain, patches, scatter, texture): the course as
  // run is written to OUT/<name>/course.toml and driven from there.
  bool world_seed_set = false;
  std::uint32_t world_seed = 0;
  int seeds = 1;  // > 1: seeds seed .. seed + seeds - 1, each into OUT/seed-S, then OUT/seeds.md
  bool quiet = false;
  // --record FILE.mcap: each run's channels into FILE.mcap (one run) or FILE_run<N>.mcap
  // (FILE_baseline_run<N>.mcap for the baseline), docs/recording.md.
  std::string record;
  std::string record_compression = "zstd";
  // --record-pair-period S: SP1's raw camera pairs at most one per S seconds (RecorderOptions::
  // pair_period_s; 0, the default: every pair, so that `traverse replay` runs SP1 again).
  double record_pair_period_s = 0.0;
  const std::atomic<bool>* stop = nullptr;  // set: end the current run, report what ran, exit 130
};

// 0 when every run reached the goal, 3 when a run did not, 130 when stopped, 1 on a start-up
// error.
int run_run_command(const RunCommandOptions& options, std::ostream& out, std::ostream& err);

// "WxH" within 64x48 .. 2048x2048 (--size).
bool parse_image_size(const std::string& text, int& width, int& height);

// One course: options.runs runs of the learning controller (or of the baseline with
// options.baseline), each from what the run before saved, and with `with_baseline` one baseline
// run beside them (the suite's unit, and `traverse eval`'s); report.json and report.md into
// `course_dir`. `report.course` names the course in the lines printed. False with `error` on a
// start-up failure, never for a run that fails on the course.
bool run_course_report(const RunCommandOptions& options, const std::string& course_file,
                       const std::string& course_dir, int width, int height, bool with_baseline,
                       CourseReport& report, std::ostream& out, std::string& error);
// The last run of `runs` was cut short by RunCommandOptions::stop.
bool interrupted(const std::vector<RunResult>& runs);

}  // namespace traverse::runner
