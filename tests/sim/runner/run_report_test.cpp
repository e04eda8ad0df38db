// The main job's report arithmetic (docs/main-job.md): mean times with failed runs scored at the
// time limit, and the suite's ratio against the baseline as summary.md states it.
#include "sim/runner/run_report.hpp"

#include <gtest/gtest.h>

namespace traverse::runner {
namespace {

RunResult run(int number, bool success, double time_s) {
  RunResult r;
  r.run = number;
  r.success = success;
  r.end_reason = success ? "goal" : "stuck";
  r.time_s = time_s;
  r.time_limit_s = 240.0;
  return r;
}

TEST(RunReport, AFailedRunScoresTheTimeLimit) {
  EXPECT_DOUBLE_EQ(mean_time_s({run(1, true, 100.0), run(2, true, 80.0)}), 90.0);
  // Stuck after 100 s: it counts as 240 s, not as a fast run.
  EXPECT_DOUBLE_EQ(mean_time_s({run(1, false, 100.0), run(2, true, 80.0)}), 160.0);
  // Past the limit (the runner allows a little over): its own time.
  EXPECT_DOUBLE_EQ(mean_time_s({run(1, false, 250.0)}), 250.0);
  EXPECT_DOUBLE_EQ(mean_time_s({}), 0.0);
}

TEST(RunReport, SummaryStatesTheSuiteRatioOverCourseMeans) {
  CourseReport a;
  a.course = "a";
  a.runs = {run(1, true, 150.0), run(2, true, 90.0), run(3, true, 90.0)};  // mean 110
  a.baseline_runs = {run(1, true, 140.0)};
  CourseReport b;
  b.course = "b";
  b.runs = {run(1, false, 60.0), run(2, true, 100.0), run(3, true, 100.0)};  // (240 + 200) / 3
  b.baseline_runs = {run(1, true, 160.0)};
  for (RunResult& r : a.runs)
    r.floor_time_s = 80.0;
  for (RunResult& r : b.runs)
    r.floor_time_s = 70.0;
  const std::string md = summary_markdown({a, b});
  // (110 + 146.67) / (140 + 160) = 0.856
  EXPECT_NE(md.find("mean time is 0.86x the baseline's (2 courses"), std::string::npos) << md;
  EXPECT_NE(md.find("| a | 150.0 | 90.0 | 90.0 | yes | 0.60 | 140.0 | 110.0 | 0.79x | 80.0 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| b | 60.0 (failed) | 100.0 | 100.0 | NO |"), std::string::npos) << md;
  // Every run at the floor: (80 + 70) / 300.
  EXPECT_NE(md.find("is 0.50x the baseline's mean"), std::string::npos) << md;
  const std::string json = summary_json({a, b});
  EXPECT_NE(json.find("\"baseline_mean_time_s\": 140.00, \"floor_time_s\": 80.00}"),
            std::string::npos)
      << json;
  EXPECT_NE(json.find("\"ratio_to_baseline\": 0.856, \"floor_ratio_to_baseline\": 0.500}"),
            std::string::npos)
      << json;
}

TEST(RunReport, ACourseWithoutAFloorIsLeftOutOfTheFloorRatio) {
  CourseReport a;
  a.course = "a";
  a.runs = {run(1, true, 100.0)};
  a.runs[0].floor_time_s = 50.0;
  a.baseline_runs = {run(1, true, 200.0)};
  CourseReport walled;  // its goal cannot be reached: floor 0
  walled.course = "walled";
  walled.runs = {run(1, false, 240.0)};
  walled.baseline_runs = {run(1, false, 240.0)};
  const std::string md = summary_markdown({a, walled});
  EXPECT_NE(md.find("| 240.0 | 240.0 | 1.00x | - |"), std::string::npos) << md;
  EXPECT_NE(md.find("is 0.25x the baseline's mean"), std::string::npos) << md;  // 50 / 200
}

TEST(RunReport, SeedsAverageEachCourseAndStateTheRatioPerSeedAndOverAll) {
  // Course a: seed 0 mean 100 (baseline 200), seed 1 mean 140 (run 1 failed: (240 + 90 + 90) / 3,
  // baseline 200). Course b: 80 and 120 against 100 and 100.
  auto course = [](const char* name, std::vector<RunResult> runs, double base) {
    CourseReport c;
    c.course = name;
    c.runs = std::move(runs);
    c.baseline_runs = {run(1, true, base)};
    return c;
  };
  SeedReports s0, s1;
  s0.seed = 0;
  // The floor: at seed 0 a 60 s and b 50 s (110 / 300), at seed 1 a 90 s and b 60 s (150 / 300).
  s0.courses = {course("a", {run(1, true, 120.0), run(2, true, 90.0), run(3, true, 90.0)}, 200.0),
                course("b", {run(1, true, 80.0)}, 100.0)};
  s1.seed = 1;
  s1.courses = {course("a", {run(1, false, 50.0), run(2, true, 90.0), run(3, true, 90.0)}, 200.0),
                course("b", {run(1, true, 120.0)}, 100.0)};
  const auto set_floors = [](SeedReports& seed, double a_floor, double b_floor) {
    for (CourseReport& c : seed.courses)
      for (RunResult& r : c.runs)
        r.floor_time_s = c.course == "a" ? a_floor : b_floor;
  };
  set_floors(s0, 60.0, 50.0);
  set_floors(s1, 90.0, 60.0);
  const std::string md = seeds_markdown({s0, s1});
  EXPECT_NE(md.find("# Over 2 seeds"), std::string::npos) << md;
  // a: (100 + 140) / 2 = 120 over 200; run 1 reached the goal on seed 0 only.
  EXPECT_NE(md.find("| a | 1 of 2 | 120.0 | 100.0 .. 140.0 | 200.0 | 0.60x |"), std::string::npos)
      << md;
  EXPECT_NE(md.find("| b | 2 of 2 | 100.0 | 80.0 .. 120.0 | 100.0 | 1.00x |"), std::string::npos)
      << md;
  // Seed 0: 180 / 300 = 0.60; seed 1: 260 / 300 = 0.87; together 440 / 600 = 0.73.
  EXPECT_NE(md.find("mean time is 0.73x the baseline's; seed by seed: 0: 0.60x 1: 0.87x."),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("would be 0.43x; seed by seed: 0: 0.37x 1: 0.50x."), std::string::npos) << md;
  const std::string json = seeds_json({s0, s1});
  EXPECT_NE(json.find("\"seeds\": [0, 1]"), std::string::npos) << json;
  EXPECT_NE(json.find("\"ratio_to_baseline\": [0.600, 0.867], \"floor_ratio_to_baseline\": [0.367, "
                      "0.500], \"ratio_over_seeds\": 0.733, \"floor_ratio_over_seeds\": 0.433}"),
            std::string::npos)
      << json;
  EXPECT_NE(json.find("\"course\": \"a\", \"mean_time_s\": 120.00, \"min_seed_mean_s\": 100.00, "
                      "\"max_seed_mean_s\": 140.00, \"baseline_mean_time_s\": 200.00, "
                      "\"run1_reached\": 1"),
            std::string::npos)
      << json;
}

}  // namespace
}  // namespace traverse::runner
