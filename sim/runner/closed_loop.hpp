// One closed-loop run (DESIGN.md section 8; paper section 3, the LAGR test runs): the controller
// board and the simulator rig in lockstep on one virtual clock. Every physics step the rig moves
// the vehicle and writes what its sensors say onto the links (CAN, GPS, IMU, cameras); then the
// executive runs every controller cycle released before the next step. The run ends at the goal,
// on the time limit, or when the supervisor gives up (stuck, fault). It keeps a trace (true,
// local and global tracks, speed, behaviour) in memory sized at start-up, so the loop itself
// allocates nothing, which the run reports as counted.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "firmware_like/boards/controller_board.hpp"
#include "planning/mission/mission_supervisor.hpp"

namespace traverse::sim {
class SimRig;
}

namespace traverse::runner {

// The runner drives the controller board's image as it is: its types are used here by name.
using boards::ControllerBoard;
using boards::ControllerOptions;
using boards::ControllerSnapshot;
using boards::EyeGeometry;
using boards::kEyes;
using boards::LearningOptions;
using boards::VehicleLinks;

struct ClosedLoopOptions {
  std::string config_dir = "config";
  std::string rate_groups;  // "": config_dir/controller/rate_groups.toml (the lockstep table)
  // Rectify on the board as the vehicle image does (MapRectifyStage from each eye's calibration
  // file, written into the run folder) rather than passing the pinhole frames through: the
  // timing benchmark's choice, so SP1 pays for the remap it pays on the vehicle.
  bool rectify_on_board = false;
  // > 0: the operator's start comes this long after the board starts (as on the vehicle, which
  // waits idle for it); 0: at once.
  double start_delay_s = 0.0;
  std::string course;       // NAME (config/courses/NAME.toml) or a path
  std::string picture_dir;  // "": no pictures; else run<N>_{wm1,wm2,truth}.png go here
  // The course's goal is written as run<N>_goal.toml into picture_dir (or, without pictures,
  // learning.state_dir) and the board reads it from there, as it reads a goal file on the vehicle.
  int run_number = 1;
  int image_width = 256;
  int image_height = 192;
  std::uint32_t seed = 0;
  LearningOptions learning;       // learning.state_dir: the saved WM2 map, route and colour models
  std::FILE* progress = nullptr;  // a line every progress_every_s of simulated time; null: none
  double progress_every_s = 10.0;
  double max_sim_s = 0.0;  // > 0: stop after this much simulated time (tests)
  // Set (by Ctrl-C / SIGTERM) to end the run at the next physics step: end_reason
  // "interrupted", and nothing is saved for the next run. Null: never.
  const std::atomic<bool>* stop = nullptr;
  // record.path set: the controller records its channels into MCAP files (docs/recording.md),
  // losslessly (the lockstep loop waits for the writer), with the recorder's counts written
  // beside them as <stem>.counts.json.
  record::RecorderOptions record;
};

// One sample of the trace, taken every 100 ms of simulated time.
struct TraceSample {
  float t_s = 0.0f;
  float true_x = 0.0f, true_y = 0.0f;    // course frame (metres east and north of the origin)
  float local_x = 0.0f, local_y = 0.0f;  // the controller's odometry frame
  double easting = 0.0, northing = 0.0;  // the controller's global pose (UTM)
  float speed_mps = 0.0f;
  std::uint8_t behaviour = 0;
  float arc_speed_mps = 0.0f;  // the follower's last choice (ControllerSnapshot)
  float speed_factor = 1.0f;
  float arc_mean_cost = 0.0f;
  float arc_clearance_m = 0.0f;
  float goal_point_m = 0.0f;
  float goal_point_rad = 0.0f;
};

// One node's compute time per cycle over a run (thread CPU time in lockstep: what the node costs,
// without the simulator's rendering or other processes), from the executive's histograms.
struct NodeTiming {
  std::string node;
  std::string group;  // its rate group in the run's table
  double hz = 0.0;    // the group's rate
  std::uint64_t cycles = 0;
  double p50_us = 0.0, p99_us = 0.0, max_us = 0.0, mean_us = 0.0;
};

struct RunResult {
  int run = 0;
  bool success = false;
  std::string end_reason;     // "goal", "false goal", "time limit", "stuck", "fault", "no verdict",
                              // "interrupted"
  bool interrupted = false;   // stopped by ClosedLoopOptions::stop
  double time_s = 0.0;        // mission time (the supervisor's clock)
  double time_limit_s = 0.0;  // the course's
  double distance_m = 0.0;
  double mean_speed_mps = 0.0;
  double final_distance_to_goal_m = 0.0;
  std::uint32_t bumper_hits = 0;
  std::uint32_t stuck_events = 0;  // 5 s spells of moving under 0.25 m while the mission ran
  std::array<std::uint32_t, 6> behaviour_cycles{};  // 10 Hz samples spent in each behaviour
  std::uint32_t deadline_misses = 0;
  std::uint64_t allocations_after_start = 0;  // the control loop's (rcs::control_allocation_count)
  // The helper threads' (saver, recorder writer): reported, proven zero in their own tests.
  std::uint64_t helper_allocations_after_start = 0;
  // Heap the controller took at start-up (rcs::heap_bytes_in_use around ControllerBoard::init):
  // its maps, pools, buffers and local channels.
  std::uint64_t controller_memory_bytes = 0;
  // The course's floor (course_floor.hpp): the shortest clear path to the goal circle and its
  // time at top speed; 0 when there is none.
  double floor_path_m = 0.0;
  double floor_time_s = 0.0;
  std::uint64_t sim_hash = 0;  // SimRig::stream_hash: same seed and same controller, same value
  std::uint64_t sp1_frames = 0;
  double wall_s = 0.0;
  std::string timing;  // the board's per-node timing table
  // Learning refused or not saved (ControllerBoard::learning_warnings, the colour and terrain
  // saves, a save that did not finish), one line each naming the file: printed as they are
  // found and written to report.json (issue 29 item 2).
  std::vector<std::string> warnings;
  std::vector<NodeTiming> node_timing;
  std::vector<TraceSample> trace;
  std::vector<std::array<float, 2>> last_plan;  // the last waypoint list, local frame
  // The goal file the runner wrote, and the goal as the board's supervisor read it from there.
  std::string goal_file;
  planning::supervisor::MissionGoal goal;
  // With ClosedLoopOptions::record: the files written and the counts file.
  std::vector<std::string> record_files;
  std::string record_counts_file;
};

// Runs one run; false with `error` for a start-up failure (a config file, a course), never for
// a run that fails on the course.
bool run_closed_loop(const ClosedLoopOptions& options, RunResult& result, std::string& error);

// How a run ended. The supervisor judges by the controller's GPS, so its goal counts when the
// true position is within sim::goal_tolerance_m of the course (the goal radius plus three sigma
// of its simulated GPS error); a supervisor goal that the truth does not bear out ends as "false
// goal" (the pose or the GPS was wrong), not as "goal".
struct RunVerdict {
  bool success = false;
  const char* end_reason = "no verdict";
};
RunVerdict judge_run(bool interrupted, bool finished, planning::supervisor::MissionState state,
                     double true_distance_to_goal_m, double goal_tolerance_m);

// The eyes' geometry as the controller's calibration would give it, from the rig's config.
std::array<EyeGeometry, kEyes> eye_geometry_of(const sim::SimRig& rig);

}  // namespace traverse::runner
