// The any-angle must-show of issue 30 in closed loop: on an empty field with the goal 100 m away
// at 22.5 degrees, the baseline controller (stereo obstacles only, nothing remembered) as shipped
// drives within 1.03x of the course floor's length and 1.10x of its time. Before the planner's
// path was pulled taut (config/planner.toml path.taut) the run took 88 s and 103.7 m against a
// floor of 75.5 s and 98.1 m: 8-connected A*'s straight-then-diagonal path. The same run with the
// pass turned off must still show that, or this test could not tell the two apart.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "sim/runner/closed_loop.hpp"
#include "tests/support/temp_dir.hpp"

namespace traverse::runner {
namespace {

const std::string kSource = TRAVERSE_SOURCE_DIR;

// One baseline run at the default 256x192, seed 0, from `config_dir`.
RunResult baseline_run(const std::string& config_dir, const traverse::test::TempDir& dir) {
  ClosedLoopOptions o;
  o.config_dir = config_dir;
  o.course = kSource + "/tests/planning/courses/empty_field_22deg.toml";
  o.learning.colour = false;
  o.learning.terrain = false;
  o.learning.state_dir = (dir.path() / "state").string();
  RunResult result;
  std::string error;
  EXPECT_TRUE(run_closed_loop(o, result, error)) << error;
  return result;
}

TEST(AnyAngleField, TheBaselineDrivesTheFloorsLineAt22Point5Degrees) {
  const traverse::test::TempDir dir;
  const RunResult r = baseline_run(kSource + "/config", dir);
  ASSERT_TRUE(r.success) << r.end_reason;
  ASSERT_GT(r.floor_path_m, 97.0);  // the straight line to the 2 m goal circle
  EXPECT_LT(r.floor_path_m, 98.5);
  EXPECT_LE(r.distance_m / r.floor_path_m, 1.03) << r.distance_m << " m";
  EXPECT_LE(r.time_s / r.floor_time_s, 1.10) << r.time_s << " s";
  EXPECT_EQ(r.bumper_hits, 0u);
  EXPECT_EQ(r.allocations_after_start, 0u);
}

TEST(AnyAngleField, WithoutTheTautPassTheGridPathIsDrivenLonger) {
  const traverse::test::TempDir dir;
  // The shipped config with only path.taut turned off.
  const std::filesystem::path config = dir.path() / "config";
  std::filesystem::copy(kSource + "/config", config, std::filesystem::copy_options::recursive);
  std::string text;
  {
    std::ifstream in(config / "planner.toml");
    ASSERT_TRUE(in);
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  const std::size_t at = text.find("taut = true");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 11, "taut = false");
  {
    std::ofstream out(config / "planner.toml", std::ios::trunc);
    out << text;
    ASSERT_TRUE(out);
  }
  const RunResult r = baseline_run(config.string(), dir);
  ASSERT_TRUE(r.success) << r.end_reason;
  EXPECT_GT(r.distance_m / r.floor_path_m, 1.03) << r.distance_m << " m";
  EXPECT_GT(r.time_s / r.floor_time_s, 1.10) << r.time_s << " s";
}

}  // namespace
}  // namespace traverse::runner
