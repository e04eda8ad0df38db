#include "sim/runner/closed_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>

#include "firmware_like/rcs/allocation_counter.hpp"
#include "mapping/pose/pose_node.hpp"
#include "mapping/wm1/wm1_node.hpp"
#include "mapping/wm2/wm2_node.hpp"
#include "perception/rectify/map_rectify_stage.hpp"
#include "planning/behaviours/behaviour_table.hpp"
#include "planning/bg1_follower/follower_node.hpp"
#include "planning/bg2_planner/planner_node.hpp"
#include "planning/bg2_supervisor/supervisor_node.hpp"
#include "sim/camera/calibration_writer.hpp"
#include "sim/course/course_goal.hpp"
#include "sim/rig/sim_rig.hpp"
#include "sim/runner/course_floor.hpp"
#include "sim/runner/run_pictures.hpp"
#include "sim/world/true_cost_export.hpp"

namespace traverse::runner {
namespace {

using planning::supervisor::MissionState;

constexpr rcs::Nanos kTraceInterval = 100 * rcs::kNanosPerMilli;
constexpr rcs::Nanos kAfterFinish = 2 * rcs::kNanosPerSecond;     // lets the saves finish
constexpr rcs::Nanos kSaveFlushWait = 30 * rcs::kNanosPerSecond;  // wall time, at the end
constexpr double kPastTimeLimit_s = 10.0;  // the supervisor times out first; this is a backstop
constexpr rcs::Nanos kStuckWindow = 5 * rcs::kNanosPerSecond;
constexpr double kStuckDistance_m = 0.25;

const char* end_reason_of(MissionState s) {
  switch (s) {
    case MissionState::kSucceeded:
      return "goal";
    case MissionState::kFailedTimeout:
      return "time limit";
    case MissionState::kFailedStuck:
      return "stuck";
    case MissionState::kFailedFault:
      return "fault";
    case MissionState::kStopped:
      return "stopped";
    default:
      return "time limit";
  }
}

}  // namespace

RunVerdict judge_run(bool interrupted, bool finished, MissionState state,
                     double true_distance_to_goal_m, double goal_tolerance_m) {
  RunVerdict v;
  v.success = state == MissionState::kSucceeded && true_distance_to_goal_m <= goal_tolerance_m;
  if (interrupted)
    v.end_reason = "interrupted";
  else if (!finished)
    v.end_reason = "no verdict";
  else if (state == MissionState::kSucceeded && !v.success)
    v.end_reason = "false goal";
  else
    v.end_reason = end_reason_of(state);
  return v;
}

namespace {

// The run's own folder: the pictures' when there are any, else the state folder's.
std::string run_folder(const ClosedLoopOptions& options) {
  if (!options.picture_dir.empty())
    return options.picture_dir;
  return options.learning.state_dir.empty() ? std::string(".") : options.learning.state_dir;
}

// WM1's and WM2's grids share the layout: row 0 at the southern edge.
template <class Grid>
CostPicture grid_picture(const Grid& grid, int size) {
  return CostPicture{grid.cells,       size, size, grid.origin_x_m, grid.origin_y_m,
                     grid.cell_size_m, true};
}

void write_pictures(const ClosedLoopOptions& options, const ControllerBoard& board,
                    const sim::SimRig& rig, const CourseFloor& floor, RunResult& result) {
  if (options.picture_dir.empty())
    return;
  const std::string prefix = options.picture_dir + "/run" + std::to_string(result.run) + "_";
  // The trace as CSV, for plots and for checking the pose estimate against the truth.
  if (std::FILE* csv = std::fopen((prefix + "trace.csv").c_str(), "w"); csv != nullptr) {
    std::fprintf(
        csv,
        "t_s,true_x,true_y,local_x,local_y,easting,northing,speed_mps,behaviour,"
        "arc_speed_mps,speed_factor,arc_mean_cost,arc_clearance_m,goal_point_m,goal_point_rad\n");
    for (const TraceSample& s : result.trace)
      std::fprintf(
          csv, "%.1f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%s,%.3f,%.3f,%.1f,%.2f,%.2f,%.3f\n", s.t_s,
          s.true_x, s.true_y, s.local_x, s.local_y, s.easting, s.northing, s.speed_mps,
          planning::behaviours::to_string(
              static_cast<planning::behaviours::Behaviour>(s.behaviour)),
          s.arc_speed_mps, s.speed_factor, s.arc_mean_cost, s.arc_clearance_m, s.goal_point_m,
          s.goal_point_rad);
    std::fclose(csv);
  }
  std::vector<std::array<double, 2>> local, global, truth, plan_local, plan_global;
  for (const TraceSample& s : result.trace) {
    local.push_back({s.local_x, s.local_y});
    if (s.easting != 0.0)
      global.push_back({s.easting, s.northing});
    truth.push_back({s.true_x, s.true_y});
  }
  for (const auto& p : result.last_plan)
    plan_local.push_back({p[0], p[1]});
  // The plan in UTM through the controller's own local-to-global transform.
  const msg::GlobalPose& g = board.pose().last_global();
  const double c = std::cos(g.transform_yaw_rad), s = std::sin(g.transform_yaw_rad);
  for (const auto& p : plan_local)
    plan_global.push_back(
        {g.transform_x_m + c * p[0] - s * p[1], g.transform_y_m + s * p[0] + c * p[1]});
  const std::array<std::uint8_t, 3> kDriven{200, 60, 0}, kPlanned{220, 0, 200}, kGoal{0, 0, 255},
      kStart{0, 0, 0};
  const sim::Course& course = rig.course();
  const std::string tag = options.course + " run " + std::to_string(result.run);

  const auto write_or_warn =
      [](const std::string& path, const CostPicture& map, std::span<const PicturePath> paths,
         std::span<const PictureMark> marks, const std::string& title, int scale) {
        std::string error;
        if (!write_cost_picture(path, map, paths, marks, title, scale, error))
          std::fprintf(stderr, "warning: %s\n", error.c_str());
      };
  const PicturePath wm1_paths[] = {{local, kDriven, 1}, {plan_local, kPlanned, 1}};
  write_or_warn(prefix + "wm1.png", grid_picture(board.wm1().last_grid(), msg::kLocalGridSize),
                wm1_paths, {}, "WM1 (local, 0.2 m) " + tag, 3);
  const PictureMark wm2_marks[] = {{course.goal.easting, course.goal.northing, kGoal}};
  const PicturePath wm2_paths[] = {{global, kDriven, 1}, {plan_global, kPlanned, 1}};
  write_or_warn(prefix + "wm2.png", grid_picture(board.wm2().last_grid(), msg::kPlannerGridSize),
                wm2_paths, wm2_marks, "WM2 (global, 0.6 m) " + tag, 3);

  const sim::CostRaster raster = sim::true_cost_raster(rig.world(), 0.2);
  const sim::GridGeometry& geometry = rig.world().geometry();
  const PictureMark truth_marks[] = {{course.goal_x, course.goal_y, kGoal},
                                     {course.start_x, course.start_y, kStart}};
  const PicturePath truth_paths[] = {{floor.path, kPlanned, 1}, {truth, kDriven, 2}};
  const CostPicture truth_map{
      raster.cells,   static_cast<int>(raster.cols),        static_cast<int>(raster.rows),
      geometry.x_min, geometry.y_max() + 0.5 * raster.cell, raster.cell,
      false};
  write_or_warn(prefix + "truth.png", truth_map, truth_paths, truth_marks,
                "true traversability " + tag, raster.cols < 400 ? 3 : 1);
}

}  // namespace

std::array<EyeGeometry, kEyes> eye_geometry_of(const sim::SimRig& rig) {
  std::array<EyeGeometry, kEyes> eyes;
  const sim::CameraRig& camera = rig.renderer().rig();
  for (std::size_t eye = 0; eye < kEyes; ++eye) {
    const sim::EyeMount& m = camera.config().eyes[eye];
    EyeGeometry& g = eyes[eye];
    g.width = camera.width();
    g.height = camera.height();
    g.camera = {camera.focal_px(), camera.cx(), camera.cy(), m.baseline_m};
    g.mount = {m.x_m, m.y_m, m.z_m, m.roll_rad, m.pitch_rad, m.yaw_rad};
  }
  return eyes;
}

bool run_closed_loop(const ClosedLoopOptions& options, RunResult& result, std::string& error) {
  const auto wall_start = std::chrono::steady_clock::now();
  result = RunResult{};
  result.run = options.run_number;

  auto rig = std::make_unique<sim::SimRig>();
  sim::SimRigOptions rig_options;
  rig_options.config_dir = options.config_dir;
  rig_options.course = options.course;
  rig_options.image_width = options.image_width;
  rig_options.image_height = options.image_height;
  rig_options.seed = options.seed;
  if (!rig->open(rig_options, error))
    return false;
  const sim::Course& course = rig->course();

  ControllerOptions controller;
  controller.config_dir = options.config_dir;
  controller.rate_groups = options.rate_groups;
  const std::string folder = run_folder(options);
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  controller.goal_file = folder + "/run" + std::to_string(options.run_number) + "_goal.toml";
  // The board reads its goal from a file, as on the vehicle; the file holds the course's numbers
  // exactly (save_goal_file), so the run is the same as with the numbers handed in.
  if (!sim::write_course_goal(course, "the lockstep runner", controller.goal_file, error))
    return false;
  result.goal_file = controller.goal_file;
  controller.learning = options.learning;
  controller.record = options.record;
  controller.record.wait_for_room = true;
  controller.record_after_every_group = true;
  if (!options.record.path.empty()) {
    // What `traverse replay` needs to build the same controller (docs/recording.md).
    std::string goal;
    if (std::FILE* f = std::fopen(controller.goal_file.c_str(), "r"); f != nullptr) {
      char buffer[4096];
      for (std::size_t n; (n = std::fread(buffer, 1, sizeof(buffer), f)) > 0;)
        goal.append(buffer, n);
      std::fclose(f);
    }
    const auto flag = [](bool b) { return std::string(b ? "true" : "false"); };
    controller.record.metadata = {
        {"recorder", "traverse run (lockstep)"},
        {"config_dir", std::filesystem::absolute(options.config_dir).string()},
        {"rate_groups", options.rate_groups.empty()
                            ? std::string()
                            : std::filesystem::absolute(options.rate_groups).string()},
        {"course", options.course},
        {"run", std::to_string(options.run_number)},
        {"seed", std::to_string(options.seed)},
        {"image_width", std::to_string(options.image_width)},
        {"image_height", std::to_string(options.image_height)},
        // As the board gets it (below): a course without stereo turns it off.
        {"stereo", flag(controller.learning.stereo && course.stereo)},
        {"colour", flag(controller.learning.colour)},
        {"terrain", flag(controller.learning.terrain)},
        {"goal_toml", goal},
        {"physics_step_ns", std::to_string(rig_options.physics_step)},
        // What replay needs to run SP1 on the recorded pairs (docs/recording.md): whether every
        // pair was written, and that the board passed them through unrectified (the simulator's
        // pinhole frames) rather than through a calibration the recording does not hold.
        {"pair_period_s", std::to_string(controller.record.pair_period_s)},
        {"image_period_s", std::to_string(controller.record.image_period_s)},
        {"rectify", options.rectify_on_board ? "calibration" : "pass-through"}};
    const std::array<EyeGeometry, kEyes> eyes = eye_geometry_of(*rig);
    for (std::size_t eye = 0; eye < kEyes; ++eye) {
      const EyeGeometry& g = eyes[eye];
      char text[512];
      std::snprintf(text, sizeof(text),
                    "%d %d %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g", g.width,
                    g.height, g.camera.focal_px, g.camera.cx, g.camera.cy, g.camera.baseline_m,
                    g.mount.x_m, g.mount.y_m, g.mount.z_m, g.mount.roll_rad, g.mount.pitch_rad,
                    g.mount.yaw_rad);
      controller.record.metadata.emplace_back("eye" + std::to_string(eye), text);
    }
  }
  controller.learning.stereo = options.learning.stereo && course.stereo;
  VehicleLinks links;
  links.can_fd = ::dup(rig->controller_links().can_fd);
  links.gps_fd = ::dup(rig->controller_links().gps_fd);
  links.imu_fd = ::dup(rig->controller_links().imu_fd);
  links.cameras = {&rig->frame_source(0), &rig->frame_source(1)};
  links.eyes = eye_geometry_of(*rig);
  // As on the vehicle: each eye's calibration file (the rig's truth) read by the board's own
  // reader and its maps applied every frame, instead of passing the pinhole images through.
  std::array<std::unique_ptr<perception::MapRectifyStage>, kEyes> rectify;
  for (std::size_t eye = 0; options.rectify_on_board && eye < kEyes; ++eye) {
    const std::string calibration = folder + "/eye" + std::to_string(eye) + ".yml";
    if (!sim::write_stereo_calibration(rig->renderer().rig(), eye, calibration, error))
      return false;
    rectify[eye] = std::make_unique<perception::MapRectifyStage>();
    perception::rectify::CalibrationError calibration_error;
    if (!rectify[eye]->open(calibration, calibration_error)) {
      error = calibration_error.to_string();
      return false;
    }
    links.rectify[eye] = rectify[eye].get();
  }
  const std::uint64_t heap_before_board = rcs::heap_bytes_in_use();
  auto board = std::make_unique<ControllerBoard>();
  if (!board->init(controller, links, error))
    return false;
  const std::uint64_t heap_after_board = rcs::heap_bytes_in_use();
  // What start-up refused, at once (the rest after the run).
  const std::vector<std::string> start_warnings = board->learning_warnings();
  for (const std::string& w : start_warnings)
    std::fprintf(stderr, "warning: %s\n", w.c_str());
  result.goal = board->supervisor().goal();
  result.controller_memory_bytes =
      heap_after_board > heap_before_board ? heap_after_board - heap_before_board : 0;

  const rcs::Nanos step = rig_options.physics_step;
  const double limit_s = course.time_limit_s + kPastTimeLimit_s;
  result.trace.reserve(static_cast<std::size_t>(limit_s * 1e9 / kTraceInterval) + 16);
  if (options.progress != nullptr) {
    std::fprintf(options.progress, "%s run %d: %s, goal %.1f m away, limit %.0f s\n",
                 options.course.c_str(), options.run_number, course.name.c_str(),
                 rig->distance_to_goal(), course.time_limit_s);
    std::fflush(options.progress);
  }

  const auto start_at =
      static_cast<rcs::Nanos>(std::llround(options.start_delay_s * rcs::kNanosPerSecond));
  board->start_lockstep(0, start_at <= 0);
  bool start_sent = start_at <= 0;
  const std::uint64_t allocations_before = rcs::control_allocation_count();
  const std::uint64_t helper_allocations_before = rcs::helper_allocation_count();
  rcs::Nanos now = 0;
  rcs::Nanos next_trace = 0;
  rcs::Nanos next_progress = 0;
  const rcs::Nanos progress_every =
      static_cast<rcs::Nanos>(options.progress_every_s * static_cast<double>(rcs::kNanosPerSecond));
  rcs::Nanos finished_at = -1;
  rcs::Nanos stuck_since = 0;
  double stuck_x = course.start_x, stuck_y = course.start_y;
  bool in_stuck_spell = false;
  for (;;) {
    rig->step(now);
    if (!start_sent && now >= start_at) {
      board->command_start();
      start_sent = true;
    }
    board->run_until(now + step);
    // A save handed to the board's saver thread (WM2's map, the planner's route) is finished
    // before the next physics step, so the cycle that sees it done depends on simulated time
    // alone, not on the machine: the run stays bit-for-bit repeatable, and `traverse replay`
    // (which waits the same way) sees the same node statuses. Nothing pending: one lock.
    board->flush_saves(kSaveFlushWait);
    now += step;
    const sim::VehicleState& truth = rig->truth();
    if (now >= next_trace) {
      next_trace += kTraceInterval;
      const ControllerSnapshot snap = board->snapshot();
      const msg::LocalPose& lp = board->pose().last_local();
      const msg::GlobalPose& gp = board->pose().last_global();
      TraceSample s;
      s.t_s = static_cast<float>(static_cast<double>(now) * 1e-9);
      s.true_x = static_cast<float>(truth.x);
      s.true_y = static_cast<float>(truth.y);
      s.local_x = static_cast<float>(lp.x_m);
      s.local_y = static_cast<float>(lp.y_m);
      s.easting = gp.valid ? gp.easting_m : 0.0;
      s.northing = gp.valid ? gp.northing_m : 0.0;
      s.speed_mps = static_cast<float>(truth.speed_mps);
      s.behaviour = snap.behaviour;
      s.arc_speed_mps = snap.arc_speed_mps;
      s.speed_factor = snap.speed_factor;
      s.arc_mean_cost = snap.arc_mean_cost;
      s.arc_clearance_m = snap.arc_clearance_m;
      s.goal_point_m = snap.goal_point_m;
      s.goal_point_rad = snap.goal_point_rad;
      if (result.trace.size() < result.trace.capacity())
        result.trace.push_back(s);
      const bool running = snap.mission_state == static_cast<std::uint8_t>(MissionState::kRunning);
      if (running && snap.behaviour < result.behaviour_cycles.size())
        ++result.behaviour_cycles[snap.behaviour];
      // Stuck spells: under kStuckDistance_m of movement over kStuckWindow while running.
      if (std::hypot(truth.x - stuck_x, truth.y - stuck_y) >= kStuckDistance_m || !running) {
        stuck_x = truth.x;
        stuck_y = truth.y;
        stuck_since = now;
        in_stuck_spell = false;
      } else if (!in_stuck_spell && now - stuck_since >= kStuckWindow) {
        ++result.stuck_events;
        in_stuck_spell = true;
      }
      if (options.progress != nullptr && now >= next_progress) {
        next_progress += progress_every;
        const bool why = snap.no_path_why[0] != '\0';
        std::fprintf(
            options.progress,
            "  t %6.1f s  to goal %6.1f m  speed %4.2f m/s  %-18s bumps %u  plan %s%s%s%s, "
            "follower %s\n",
            static_cast<double>(now) * 1e-9, rig->distance_to_goal(), truth.speed_mps,
            planning::behaviours::to_string(
                static_cast<planning::behaviours::Behaviour>(snap.behaviour)),
            truth.bumper_hits, snap.plan, why ? " (A* " : "", snap.no_path_why, why ? ")" : "",
            snap.follower);
        std::fflush(options.progress);
      }
    }
    if (finished_at < 0 && board->mission_finished())
      finished_at = now;
    if (finished_at >= 0 && now - finished_at >= kAfterFinish)
      break;
    if (options.stop != nullptr && options.stop->load(std::memory_order_relaxed)) {
      result.interrupted = true;
      break;
    }
    if (static_cast<double>(now) * 1e-9 > limit_s ||
        (options.max_sim_s > 0.0 && static_cast<double>(now) * 1e-9 >= options.max_sim_s))
      break;
  }
  result.allocations_after_start = rcs::control_allocation_count() - allocations_before;
  result.helper_allocations_after_start =
      rcs::helper_allocation_count() - helper_allocations_before;
  if (const record::Recorder* recorder = board->finish_recording()) {
    result.record_files = recorder->files();
    result.record_counts_file = recorder->write_counts_file();
    if (recorder->write_errors() > 0)
      std::fprintf(stderr, "warning: the recorder had %llu write errors\n",
                   static_cast<unsigned long long>(recorder->write_errors()));
  }

  const ControllerSnapshot snap = board->snapshot();
  const sim::VehicleState& truth = rig->truth();
  const auto state = static_cast<MissionState>(snap.mission_state);
  result.final_distance_to_goal_m = rig->distance_to_goal();
  const RunVerdict verdict =
      judge_run(result.interrupted, finished_at >= 0, state, result.final_distance_to_goal_m,
                sim::goal_tolerance_m(course));
  result.success = verdict.success;
  result.end_reason = verdict.end_reason;
  result.time_s = board->supervisor().elapsed_s();
  result.time_limit_s = course.time_limit_s;
  result.distance_m = truth.distance_m;
  result.mean_speed_mps = result.time_s > 0.0 ? result.distance_m / result.time_s : 0.0;
  result.bumper_hits = truth.bumper_hits;
  result.deadline_misses = snap.deadline_misses;
  result.sim_hash = rig->stream_hash();
  result.sp1_frames = snap.sp1_frames;
  result.timing = board->timing_summary();
  const rcs::Executive& executive = board->executive();
  for (std::size_t g = 0; g < executive.group_count(); ++g) {
    const rcs::RateGroupSpec& spec = executive.group_spec(g);
    for (std::size_t i = 0; i < executive.member_count(g); ++i) {
      const rcs::LatencyHistogram& h = executive.member_timing(g, i)->compute;
      NodeTiming t;
      t.node = executive.member(g, i)->name();
      t.group = spec.name;
      t.hz = 1e9 * static_cast<double>(spec.period_divisor) / static_cast<double>(spec.period);
      t.cycles = h.count();
      t.p50_us = static_cast<double>(h.percentile(50)) / 1e3;
      t.p99_us = static_cast<double>(h.percentile(99)) / 1e3;
      t.max_us = static_cast<double>(h.max()) / 1e3;
      t.mean_us = static_cast<double>(h.mean()) / 1e3;
      result.node_timing.push_back(t);
    }
  }
  const msg::WaypointList& plan = board->planner().last_published();
  for (std::uint16_t i = 0; i < plan.count; ++i)
    result.last_plan.push_back({plan.points[i].x_m, plan.points[i].y_m});

  // The goal's map and route are written by the board's saver thread: the next run reads them.
  const bool flushed = board->flush_saves(kSaveFlushWait);
  result.warnings = board->learning_warnings();
  if (!flushed)
    result.warnings.push_back("the map and route saves did not finish in " +
                              std::to_string(static_cast<int>(rcs::to_seconds(kSaveFlushWait))) +
                              " s: the next run may start without them");
  // A run cut short keeps what the last whole run saved: the next run starts from that.
  std::string save_error;
  if (!result.interrupted && !board->save_learned(save_error)) {
    for (std::size_t at = 0; at < save_error.size();) {
      const std::size_t end = std::min(save_error.find('\n', at), save_error.size());
      if (end > at)
        result.warnings.push_back(save_error.substr(at, end - at) + " (not saved)");
      at = end + 1;
    }
  }
  // What this run saved becomes the set the next one starts from, all of it or none.
  if (std::string commit_error; !result.interrupted && !board->commit_learned(commit_error))
    result.warnings.push_back(commit_error + " (the learnt files are not committed as a set)");
  for (const std::string& w : result.warnings)
    if (std::find(start_warnings.begin(), start_warnings.end(), w) == start_warnings.end())
      std::fprintf(stderr, "warning: %s\n", w.c_str());
  const sim::VehicleParams& vehicle = rig->vehicle_params();
  const CourseFloor floor =
      course_floor(rig->world(), course, vehicle.body_radius_m, vehicle.max_wheel_speed_mps);
  result.floor_path_m = floor.path_m;
  result.floor_time_s = floor.time_s;
  write_pictures(options, *board, *rig, floor, result);
  result.wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return true;
}

}  // namespace traverse::runner
