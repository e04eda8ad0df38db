// `traverse eval`'s figures (sim/runner/eval_command.hpp, eval_stats.hpp): the t quantiles and
// intervals against a statistics table, a worker's result file read back, and the summary of
// known courses with their ratios worked out by hand.
#include "sim/runner/eval_command.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "sim/runner/eval_stats.hpp"

namespace traverse::runner {
namespace {

TEST(EvalStats, StudentTQuantilesMatchTheTable) {
  EXPECT_DOUBLE_EQ(student_t_975(1), 12.706);
  EXPECT_DOUBLE_EQ(student_t_975(9), 2.262);
  EXPECT_DOUBLE_EQ(student_t_975(30), 2.042);
  // Beyond the table the series: t(0.975) for 40, 49, 60 and 120 degrees of freedom.
  EXPECT_NEAR(student_t_975(40), 2.021, 0.001);
  EXPECT_NEAR(student_t_975(49), 2.010, 0.001);
  EXPECT_NEAR(student_t_975(60), 2.000, 0.001);
  EXPECT_NEAR(student_t_975(120), 1.980, 0.001);
}

TEST(EvalStats, IntervalOfKnownValues) {
  // 1, 2, 3, 4, 5: mean 3, sample sd sqrt(2.5), t(4) 2.776: half-width 2.776 * 1.5811 / 2.2361.
  const MeanInterval m = mean_interval({1.0, 2.0, 3.0, 4.0, 5.0});
  EXPECT_EQ(m.n, 5u);
  EXPECT_DOUBLE_EQ(m.mean, 3.0);
  EXPECT_NEAR(m.high - m.mean, 2.776 * std::sqrt(2.5) / std::sqrt(5.0), 1e-9);
  EXPECT_NEAR(m.mean - m.low, m.high - m.mean, 1e-12);
  const MeanInterval one = mean_interval({0.8});
  EXPECT_DOUBLE_EQ(one.low, 0.8);  // one course: no interval
  EXPECT_DOUBLE_EQ(one.high, 0.8);
  EXPECT_EQ(mean_interval({}).n, 0u);
}

EvalCourse course(const char* name, std::uint64_t seed, double floor, double r1, double r2,
                  double r3, double base, bool r3_ok = true) {
  EvalCourse c;
  c.name = name;
  c.drawn = "pocket";
  c.seed = seed;
  c.floor_time_s = floor;
  c.time_limit_s = 240.0;
  c.learning = {{r1, true, 0}, {r2, true, 1}, {r3, r3_ok, 2}};
  c.baseline = {base, true, 0};
  return c;
}

TEST(EvalCourseText, AWorkersResultReadsBackEqual) {
  const EvalCourse c = course("pocket-10000", 10000, 75.25, 120.5, 99.0, 240.0, 110.0, false);
  EvalCourse back;
  std::string error;
  ASSERT_TRUE(parse_eval_course(eval_course_text(c), "r.txt", back, error)) << error;
  EXPECT_EQ(back.name, "pocket-10000");
  EXPECT_EQ(back.seed, 10000u);
  EXPECT_DOUBLE_EQ(back.floor_time_s, 75.25);
  ASSERT_EQ(back.learning.size(), 3u);
  EXPECT_DOUBLE_EQ(back.learning[0].time_s, 120.5);
  EXPECT_FALSE(back.learning[2].success);
  EXPECT_EQ(back.learning[2].bumps, 2u);
  EXPECT_DOUBLE_EQ(back.baseline.time_s, 110.0);
}

TEST(EvalCourseText, DamagedResultsAreRefusedWithTheLine) {
  EvalCourse out;
  std::string error;
  EXPECT_FALSE(parse_eval_course("course a\nrun 12 x 0\n", "r.txt", out, error));
  EXPECT_EQ(error, "r.txt:2: cannot read \"run 12 x 0\"");
  EXPECT_FALSE(parse_eval_course("course a\nrun nan 1 0\nbaseline 1 1 0\n", "r.txt", out, error));
  EXPECT_EQ(error, "r.txt:2: cannot read \"run nan 1 0\"");
  EXPECT_FALSE(parse_eval_course("course a\nrun 10 1 0\n", "r.txt", out, error));
  EXPECT_EQ(error, "r.txt: incomplete (course, runs and baseline are required)");
}

TEST(EvalSummary, TheFamilysRatiosAndFailuresFromKnownCourses) {
  EvalCommandOptions options;
  options.family = "pocket";
  options.from = 10000;
  options.count = 2;
  // Course a: run1/base 100/100 = 1.0, run3/base 80/100, run3/run1 0.8, run3/floor 80/64 = 1.25.
  // Course b: run1/base 120/100 = 1.2, run3 failed at the limit: 240/100, 240/120 = 2, 240/80 = 3.
  const std::vector<EvalCourse> courses = {
      course("a", 10000, 64.0, 100.0, 90.0, 80.0, 100.0),
      course("b", 10001, 80.0, 120.0, 100.0, 240.0, 100.0, false)};
  const std::string md = eval_summary_markdown(options, courses);
  // Means of the two: 1.1, 1.6, 1.4, 2.125; t(1) = 12.706 times sd / sqrt(2) = |a - b| / 2.
  EXPECT_NE(md.find("| run 1 / baseline | 1.100 | -0.171 .. 2.371 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| run 3 / baseline | 1.600 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| run 3 / run 1 | 1.400 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| run 3 / floor | 2.125 |"), std::string::npos) << md;
  EXPECT_NE(md.find("Failure rate: run 1 0.0 %, run 3 50.0 %, baseline 0.0 %."), std::string::npos)
      << md;
  EXPECT_NE(md.find("| b | pocket | 80.0 | 120.0 | 100.0 | 240.0 F | 100.0 | 1.20 | 2.40 | 2.00 | "
                    "3.00 |"),
            std::string::npos)
      << md;
  const std::string json = eval_summary_json(options, courses);
  EXPECT_NE(json.find("\"run3_over_run1\": {\"mean\": 1.4000"), std::string::npos) << json;
  EXPECT_NE(json.find("\"failed\": {\"run1\": 0, \"run3\": 1, \"baseline\": 0}"), std::string::npos)
      << json;
}

}  // namespace
}  // namespace traverse::runner
