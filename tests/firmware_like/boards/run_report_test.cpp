// The main job's report arithmetic (docs/main-job.md): mean times with failed runs scored at the
// time limit, and the suite's ratio against the baseline as summary.md states it.
#include "firmware_like/boards/run_report.hpp"

#include <gtest/gtest.h>

namespace traverse::boards {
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
  const std::string md = summary_markdown({a, b});
  // (110 + 146.67) / (140 + 160) = 0.856
  EXPECT_NE(md.find("mean time is 0.86x the baseline's (2 courses"), std::string::npos) << md;
  EXPECT_NE(md.find("| a | 150.0 | 90.0 | 90.0 | yes | 0.60 | 140.0 | 110.0 | 0.79x |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| b | 60.0 (failed) | 100.0 | 100.0 | NO |"), std::string::npos) << md;
}

}  // namespace
}  // namespace traverse::boards
