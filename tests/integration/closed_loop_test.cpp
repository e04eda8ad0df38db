// The whole system in closed loop (issue: closed loop; DESIGN.md sections 8 and 10: whole-system
// tests run short simulated courses in lockstep): the controller board drives the simulator's
// smoke course to the goal at reduced image size with no allocation after start-up, saves what
// the next run starts from, and repeats bit for bit with the same seed.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "firmware_like/rcs/saved_file.hpp"
#include "firmware_like/rcs/wire.hpp"
#include "mapping/cells/map_cell.hpp"
#include "perception/terrain_learning/terrain_learner.hpp"
#include "sim/course/course.hpp"
#include "sim/runner/closed_loop.hpp"
#include "sim/runner/run_command.hpp"
#include "sim/runner/run_report.hpp"
#include "tests/support/read_text.hpp"
#include "tests/support/temp_dir.hpp"

namespace traverse::runner {
namespace {

namespace fs = std::filesystem;

TEST(RunVerdict, TheSupervisorsGoalIsCheckedAgainstTheTruth) {
  using planning::supervisor::MissionState;
  // Goal radius 2 m, GPS error sigma 0.5 m: the truth may be up to 3.5 m off.
  RunVerdict v = judge_run(false, true, MissionState::kSucceeded, 3.4, 3.5);
  EXPECT_TRUE(v.success);
  EXPECT_STREQ(v.end_reason, "goal");
  // The controller stopped at what it took for the goal, 20 m away (a runaway pose).
  v = judge_run(false, true, MissionState::kSucceeded, 20.0, 3.5);
  EXPECT_FALSE(v.success);
  EXPECT_STREQ(v.end_reason, "false goal");
  v = judge_run(false, true, MissionState::kFailedStuck, 1.0, 3.5);
  EXPECT_FALSE(v.success);
  EXPECT_STREQ(v.end_reason, "stuck");
  EXPECT_STREQ(judge_run(false, true, MissionState::kFailedTimeout, 9.0, 3.5).end_reason,
               "time limit");
  EXPECT_STREQ(judge_run(false, false, MissionState::kFailedTimeout, 9.0, 3.5).end_reason,
               "no verdict");
  EXPECT_STREQ(judge_run(true, true, MissionState::kFailedTimeout, 9.0, 3.5).end_reason,
               "interrupted");
}
const std::string kConfig = std::string(TRAVERSE_SOURCE_DIR) + "/config";

ClosedLoopOptions smoke_options(const traverse::test::TempDir& dir) {
  ClosedLoopOptions o;
  o.config_dir = kConfig;
  o.course = "smoke";
  o.learning.state_dir = (dir.path() / "state").string();
  o.picture_dir = dir.path().string();
  o.image_width = 128;
  o.image_height = 96;
  return o;
}

TEST(ClosedLoop, SmokeCourseReachesTheGoalAndSavesWhatTheNextRunNeeds) {
  traverse::test::TempDir dir;
  RunResult result;
  std::string error;
  ASSERT_TRUE(run_closed_loop(smoke_options(dir), result, error)) << error;
  EXPECT_TRUE(result.success) << result.end_reason << ", " << result.final_distance_to_goal_m
                              << " m from the goal";
  EXPECT_EQ(result.end_reason, "goal");
  // The same run, to the bit, as recorded (since the planner's path is pulled taut, path.taut
  // in config/planner.toml: a change of what the controller computes, so a new value).
  EXPECT_EQ(result.sim_hash, 0xef73cb76caa3b6bcull);
  EXPECT_LT(result.time_s, 60.0);
  // 20 m as the crow flies: the driven distance is at least that and not absurdly more.
  EXPECT_GE(result.distance_m, 18.0);
  EXPECT_LT(result.distance_m, 60.0);
  EXPECT_EQ(result.allocations_after_start, 0u);
  // What start-up took: at least WM1's and WM2's 200 x 200 maps; the whole controller about
  // 19 MiB at this image size.
  EXPECT_GT(result.controller_memory_bytes, 2u * 200u * 200u * sizeof(mapping::cells::MapCell));
  EXPECT_LT(result.controller_memory_bytes, 256u << 20);
  EXPECT_GT(result.sp1_frames, 2u * 5u * 10u);  // both eyes at 5 Hz for over 10 s
  // The floor: the tree and the bush stand clear of the straight line by more than the body's
  // radius, so it is the 20 m less the goal's 1.5 m radius, at 1.3 m/s; no run beats it.
  EXPECT_NEAR(result.floor_path_m, 18.5, 0.01);
  EXPECT_NEAR(result.floor_time_s, 18.5 / 1.3, 0.01);
  EXPECT_GE(result.time_s, result.floor_time_s);
  // What run 2 starts from: the supervisor had WM2 and the planner save at the goal, and the
  // board saved both eyes' colour models.
  for (const char* file :
       {"wm2_memory.trvs", "route.trvs", "color_models_left.trvs", "color_models_right.trvs"})
    EXPECT_TRUE(fs::exists(dir.path() / "state" / file)) << file;
  for (const char* file : {"run1_wm1.png", "run1_wm2.png", "run1_truth.png"})
    EXPECT_GT(fs::file_size(dir.path() / file), 1000u) << file;

  CourseReport report;
  report.course = "smoke";
  report.runs.push_back(result);
  const std::string json = report_json(report);
  EXPECT_NE(json.find("\"success\": true"), std::string::npos) << json;
  EXPECT_NE(json.find("\"allocations_after_start\": 0"), std::string::npos) << json;
  EXPECT_NE(
      json.find("\"controller_memory_bytes\": " + std::to_string(result.controller_memory_bytes)),
      std::string::npos)
      << json;
  EXPECT_NE(json.find("\"floor_path_m\": 18.50"), std::string::npos) << json;
}

// Issue 29 item 2: nothing learnt is lost without a word. A damaged map memory is refused and
// named at start-up, an older build's colour models are set aside and named; saves that cannot be
// written (the targets are folders) are named after the run; both reach the run's warnings and
// report.json, and the run goes on.
TEST(ClosedLoop, RefusedLoadsAndFailedSavesAreEachReportedByFileAndReason) {
  traverse::test::TempDir dir;
  const fs::path state = dir.path() / "state";
  {
    RunResult first;
    std::string error;
    ASSERT_TRUE(run_closed_loop(smoke_options(dir), first, error)) << error;
    EXPECT_TRUE(first.warnings.empty()) << first.warnings.front();
  }
  // Damage the map, make the left eye's models an older build's (payload version 0), and put
  // folders where the route and the right eye's models are saved.
  {
    std::fstream f(state / "wm2_memory.trvs", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(100);
    f.write("damaged", 7);
  }
  const fs::path models = state / "color_models_left.trvs";
  std::string older = traverse::test::read_text(models.string());
  const auto header = rcs::make_header(
      rcs::SavedKind::kColourModels, 0,
      rcs::load_le32(reinterpret_cast<const std::byte*>(&older[rcs::kSavedOffsetPayloadLength])),
      rcs::load_le32(reinterpret_cast<const std::byte*>(&older[rcs::kSavedOffsetPayloadCrc])));
  older.replace(0, header.size(), reinterpret_cast<const char*>(header.data()), header.size());
  std::ofstream(models, std::ios::binary) << older;
  for (const char* file : {"route.trvs", "color_models_right.trvs"}) {
    fs::remove(state / file);
    fs::create_directory(state / file);
  }
  RunResult second;
  std::string error;
  ASSERT_TRUE(run_closed_loop(smoke_options(dir), second, error)) << error;
  EXPECT_TRUE(second.success) << second.end_reason;
  std::string all;
  for (const std::string& w : second.warnings)
    all += w + "\n";
  const std::string s = state.string();
  for (const std::string& expected :
       {s + "/wm2_memory.trvs: payload checksum mismatch (the map memory starts empty)",
        s +
            "/color_models_left.trvs: colour models of another version (payload version 0; "
            "this build reads format 1, payload 1): set aside as " +
            s + "/color_models_left.trvs.format1-payload0, not loaded and never overwritten",
        s + "/route.trvs: cannot open (not a regular file) (planning without the remembered route)",
        "route not saved: " + s + "/route.trvs: save failed",
        s + "/color_models_right.trvs: save failed"})
    EXPECT_NE(all.find(expected), std::string::npos) << expected << " not in:\n" << all;
  // The map memory saved over the damaged one is good again.
  EXPECT_EQ(all.find("map memory not saved"), std::string::npos) << all;
  // The older models are kept as they were, beside this run's new ones.
  EXPECT_EQ(traverse::test::read_text(models.string() + ".format1-payload0"), older);
  EXPECT_TRUE(fs::is_regular_file(models));
  CourseReport report;
  report.course = "smoke";
  report.runs.push_back(second);
  const std::string json = report_json(report);
  EXPECT_NE(json.find("\"warnings\": [\n    \"run 1: " + s + "/"), std::string::npos) << json;
  EXPECT_NE(report_markdown(report).find("## Warnings"), std::string::npos);
}

// The vehicle waits idle for the operator's start: a start one supervisor cycle late (and later)
// must make the same kind of run. It did not while POSE ran only from the mission's start: its
// pose lagged the vehicle and the 19 s smoke run timed out.
TEST(ClosedLoop, AStartThatComesLateMakesTheSameKindOfRun) {
  for (const double delay_s : {1.01, 3.0}) {
    traverse::test::TempDir dir;
    ClosedLoopOptions options = smoke_options(dir);
    options.start_delay_s = delay_s;
    RunResult result;
    std::string error;
    ASSERT_TRUE(run_closed_loop(options, result, error)) << error;
    EXPECT_TRUE(result.success) << "start " << delay_s << " s late: " << result.end_reason;
    EXPECT_LT(result.time_s, 30.0) << "start " << delay_s << " s late";
    EXPECT_EQ(result.bumper_hits, 0u) << "start " << delay_s << " s late";
  }
}

TEST(ClosedLoop, WithTerrainLearningOnTheSmokeCourseStillReachesTheGoalAndSavesTheModels) {
  // SP2 is off as shipped (config/terrain_learning.toml): switch it on in a copy of config/.
  traverse::test::TempDir dir;
  const fs::path config = dir.path() / "config";
  fs::copy(kConfig, config, fs::copy_options::recursive);
  {
    std::ifstream in(config / "terrain_learning.toml");
    std::stringstream text;
    text << in.rdbuf();
    std::string toml = text.str();
    const std::size_t at = toml.find("\nenabled = false");
    ASSERT_NE(at, std::string::npos);
    toml.replace(at, 16, "\nenabled = true");
    std::ofstream(config / "terrain_learning.toml") << toml;
  }
  ClosedLoopOptions options = smoke_options(dir);
  options.config_dir = config.string();
  RunResult result;
  std::string error;
  ASSERT_TRUE(run_closed_loop(options, result, error)) << error;
  EXPECT_TRUE(result.success) << result.end_reason;
  EXPECT_EQ(result.allocations_after_start, 0u);
  const std::string models = (dir.path() / "state" / "terrain_models.trvs").string();
  perception::TerrainModelSet set;
  const rcs::SavedResult loaded = perception::load_terrain_models(models, set);
  ASSERT_TRUE(loaded.ok()) << loaded.what();
  EXPECT_GE(set.count, 1) << "the smoke course's ground is a model at least";
}

TEST(ClosedLoop, TheSameSeedGivesTheSameRunAndAnotherSeedDoesNot) {
  traverse::test::TempDir dir;
  ClosedLoopOptions options = smoke_options(dir);
  options.picture_dir.clear();
  options.max_sim_s = 12.0;
  RunResult first, second, other;
  std::string error;
  ASSERT_TRUE(run_closed_loop(options, first, error)) << error;
  fs::remove_all(options.learning.state_dir);
  ASSERT_TRUE(run_closed_loop(options, second, error)) << error;
  fs::remove_all(options.learning.state_dir);
  options.seed = 5;
  ASSERT_TRUE(run_closed_loop(options, other, error)) << error;
  EXPECT_EQ(first.sim_hash, second.sim_hash);
  ASSERT_EQ(first.trace.size(), second.trace.size());
  ASSERT_FALSE(first.trace.empty());
  EXPECT_EQ(first.trace.back().true_x, second.trace.back().true_x);
  EXPECT_EQ(first.trace.back().true_y, second.trace.back().true_y);
  EXPECT_EQ(first.distance_m, second.distance_m);
  EXPECT_GT(first.distance_m, 2.0);  // it did drive
  EXPECT_NE(first.sim_hash, other.sim_hash);
}

TEST(ClosedLoop, TheBoardReadsTheCoursesGoalFromTheGoalFileTheRunnerWrote) {
  traverse::test::TempDir dir;
  ClosedLoopOptions options = smoke_options(dir);
  options.max_sim_s = 1.0;
  RunResult result;
  std::string error;
  ASSERT_TRUE(run_closed_loop(options, result, error)) << error;
  EXPECT_EQ(result.goal_file, (dir.path() / "run1_goal.toml").string());
  ASSERT_TRUE(fs::exists(result.goal_file));
  sim::Course course;
  rcs::ConfigError config_error;
  ASSERT_TRUE(sim::load_course(kConfig + "/courses/smoke.toml", course, config_error))
      << config_error.to_string();
  // Bit for bit what the course holds: the planner gets the same numbers as without the file.
  EXPECT_EQ(result.goal.utm_zone, course.goal.zone);
  EXPECT_EQ(result.goal.north, course.goal.north);
  EXPECT_EQ(result.goal.easting_m, course.goal.easting);
  EXPECT_EQ(result.goal.northing_m, course.goal.northing);
  EXPECT_EQ(result.goal.tolerance_m, course.goal_radius_m);
  EXPECT_EQ(result.goal.time_limit_s, course.time_limit_s);
}

TEST(ClosedLoop, ABadGoalFileStopsTheBoardsStartUpNamingFileAndLine) {
  traverse::test::TempDir dir;
  const std::string goal = (dir.path() / "goal.toml").string();
  std::ofstream(goal) << "[goal]\nutm_zone = 17\nhemisphere = \"north\"\neasting = 12.5\n"
                         "northing = 4000000.0\n";
  ControllerOptions options;
  options.config_dir = kConfig;
  options.goal_file = goal;
  options.learning.state_dir = (dir.path() / "state").string();
  ControllerBoard board;
  std::string error;
  EXPECT_FALSE(board.init(options, VehicleLinks{}, error));
  EXPECT_NE(error.find(goal + ":4:"), std::string::npos) << error;
  EXPECT_NE(error.find("easting"), std::string::npos) << error;

  options.goal_file = (dir.path() / "absent.toml").string();
  ControllerBoard again;
  EXPECT_FALSE(again.init(options, VehicleLinks{}, error));
  EXPECT_NE(error.find("absent.toml"), std::string::npos) << error;
  options.goal_file.clear();
  ControllerBoard none;
  EXPECT_FALSE(none.init(options, VehicleLinks{}, error));
  EXPECT_NE(error.find("no goal file"), std::string::npos) << error;
}

TEST(ClosedLoop, AMissingCourseIsAnErrorNamingTheFile) {
  traverse::test::TempDir dir;
  ClosedLoopOptions options = smoke_options(dir);
  options.course = "no_such_course";
  RunResult result;
  std::string error;
  EXPECT_FALSE(run_closed_loop(options, result, error));
  EXPECT_NE(error.find("no_such_course.toml"), std::string::npos) << error;
}

TEST(ClosedLoop, AStopRequestEndsTheRunAtOnceAndSavesNothing) {
  traverse::test::TempDir dir;
  ClosedLoopOptions options = smoke_options(dir);
  options.picture_dir.clear();
  std::atomic<bool> stop{false};
  options.stop = &stop;
  // Ctrl-C arrives while the run drives (start-up alone takes longer than this).
  std::thread ctrl_c([&stop] {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    stop.store(true);
  });
  RunResult result;
  std::string error;
  const bool ran = run_closed_loop(options, result, error);
  ctrl_c.join();
  ASSERT_TRUE(ran) << error;
  EXPECT_TRUE(result.interrupted);
  EXPECT_FALSE(result.success);
  EXPECT_EQ(result.end_reason, "interrupted");
  EXPECT_LT(result.time_s, 30.0);
  // Half a run is not what the next run should start from.
  EXPECT_FALSE(fs::exists(dir.path() / "state" / "wm2_memory.trvs"));
}

TEST(ClosedLoop, TheMainJobStoppedReportsTheRunsSoFarAndExits130) {
  traverse::test::TempDir dir;
  std::atomic<bool> stop{true};  // already asked: run 1 ends at its first step
  RunCommandOptions options;
  options.course = "smoke";
  options.runs = 3;
  options.config = kConfig;
  options.out = dir.path().string();
  options.size = "128x96";
  options.quiet = true;
  options.stop = &stop;
  std::ostringstream out, err;
  EXPECT_EQ(run_run_command(options, out, err), 130) << out.str() << err.str();
  EXPECT_NE(out.str().find("interrupted"), std::string::npos) << out.str();
  std::ifstream json(dir.path() / "smoke" / "report.json");
  std::stringstream text;
  text << json.rdbuf();
  EXPECT_NE(text.str().find("\"end\": \"interrupted\""), std::string::npos) << text.str();
  EXPECT_EQ(text.str().find("\"run\": 2"), std::string::npos) << "runs 2 and 3 must not start";
}

TEST(ClosedLoop, TheMainJobOverTwoSeedsWritesEachSeedAndTheirMeans) {
  traverse::test::TempDir dir;
  RunCommandOptions options;
  options.course = "smoke";
  options.runs = 1;
  options.seeds = 2;
  options.seed = 4;
  options.config = kConfig;
  options.out = dir.path().string();
  options.size = "128x96";
  options.quiet = true;
  std::ostringstream out, err;
  EXPECT_EQ(run_run_command(options, out, err), 0) << out.str() << err.str();
  for (const char* file :
       {"seed-4/smoke/report.json", "seed-5/smoke/report.json", "seeds.md", "seeds.json"})
    EXPECT_TRUE(fs::exists(dir.path() / file)) << file;
  std::ifstream json(dir.path() / "seed-5" / "smoke" / "report.json");
  std::stringstream text;
  text << json.rdbuf();
  EXPECT_NE(text.str().find("\"seed\": 5"), std::string::npos) << text.str();
  EXPECT_NE(out.str().find("| smoke | 2 of 2 |"), std::string::npos) << out.str();
}

}  // namespace
}  // namespace traverse::runner
