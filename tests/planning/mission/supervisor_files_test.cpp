// The goal file and config/supervisor.toml: valid files load, mistakes name the file, line and
// key and change nothing, a missing or damaged goal file is an error, never a crash.
#include <gtest/gtest.h>

#include <string>

#include "planning/mission/goal_file.hpp"
#include "planning/mission/supervisor_config.hpp"
#include "tests/support/temp_dir.hpp"

namespace traverse::planning::supervisor {
namespace {

constexpr const char* kGoodGoal =
    "# course 3\n"
    "[goal]\n"
    "utm_zone = 17\n"
    "hemisphere = \"south\"\n"
    "easting = 585123.5\n"
    "northing = 4501234.25\n"
    "tolerance_m = 3\n"
    "time_limit_s = 180\n";

TEST(GoalFile, LoadsFromDisk) {
  test::TempDir dir;
  const std::string path = dir.write("goal.toml", kGoodGoal);
  MissionGoal g;
  rcs::ConfigError error;
  ASSERT_TRUE(load_goal_file(path, g, error)) << error.to_string();
  EXPECT_EQ(g.utm_zone, 17);
  EXPECT_FALSE(g.north);
  EXPECT_DOUBLE_EQ(g.easting_m, 585123.5);
  EXPECT_DOUBLE_EQ(g.northing_m, 4501234.25);
  EXPECT_DOUBLE_EQ(g.tolerance_m, 3.0);
  EXPECT_DOUBLE_EQ(g.time_limit_s, 180.0);
}

// What the lockstep runner relies on: a saved goal reads back as the same doubles, bit for bit,
// even those with no short decimal form.
TEST(GoalFile, SavedGoalReadsBackBitForBit) {
  test::TempDir dir;
  const std::string path = (dir.path() / "saved.toml").string();
  MissionGoal goal;
  goal.utm_zone = 33;
  goal.north = false;
  goal.easting_m = 308020.0 + 0.1 + 1.0 / 3.0;
  goal.northing_m = 4333500.000000001;
  goal.tolerance_m = 0.1 * 3.0;  // 0.30000000000000004
  goal.time_limit_s = 240.0;
  std::string error;
  ASSERT_TRUE(save_goal_file(goal, "test goal", path, error)) << error;
  MissionGoal back;
  rcs::ConfigError config_error;
  ASSERT_TRUE(load_goal_file(path, back, config_error)) << config_error.to_string();
  EXPECT_EQ(back.utm_zone, 33);
  EXPECT_FALSE(back.north);
  EXPECT_EQ(back.easting_m, goal.easting_m);
  EXPECT_EQ(back.northing_m, goal.northing_m);
  EXPECT_EQ(back.tolerance_m, goal.tolerance_m);
  EXPECT_EQ(back.time_limit_s, goal.time_limit_s);

  EXPECT_FALSE(save_goal_file(goal, "", (dir.path() / "no" / "such.toml").string(), error));
  EXPECT_NE(error.find("such.toml: cannot write"), std::string::npos) << error;
}

TEST(GoalFile, OptionalKeysDefault) {
  MissionGoal g;
  rcs::ConfigError error;
  ASSERT_TRUE(parse_goal_file(
      "[goal]\nutm_zone = 1\nhemisphere = \"north\"\neasting = 500000\nnorthing = 0\n", "g.toml", g,
      error))
      << error.to_string();
  EXPECT_DOUBLE_EQ(g.tolerance_m, 2.0);
  EXPECT_DOUBLE_EQ(g.time_limit_s, 240.0);
}

TEST(GoalFile, MistakesNameFileLineAndKey) {
  struct Case {
    const char* text;
    int line;
    const char* key;
  };
  const Case cases[] = {
      // northing missing: reported at the table.
      {"[goal]\nutm_zone = 17\nhemisphere = \"north\"\neasting = 585000\n", 1, "northing"},
      {"[goal]\nutm_zone = 61\nhemisphere = \"north\"\neasting = 585000\nnorthing = 1\n", 2,
       "utm_zone"},
      {"[goal]\nutm_zone = 17\nhemisphere = \"up\"\neasting = 585000\nnorthing = 1\n", 3,
       "hemisphere"},
      {"[goal]\nutm_zone = 17\nhemisphere = \"north\"\neasting = 5\nnorthing = 1\n", 4, "easting"},
      {"[goal]\nutm_zone = 17\nhemisphere = \"north\"\neasting = 585000\nnorthing = 1\n"
       "tolerance_m = -1\n",
       6, "tolerance_m"},
      {"[goal]\nutm_zone = 17\nhemisphere = \"north\"\neasting = 585000\nnorthing = 1\nspeed = 1\n",
       6, "speed"},
      {"[gaol]\n", 1, "gaol"},
      {"", 0, "goal"},
  };
  for (const Case& k : cases) {
    MissionGoal g;
    rcs::ConfigError error;
    EXPECT_FALSE(parse_goal_file(k.text, "goal.toml", g, error)) << k.text;
    EXPECT_EQ(error.file, "goal.toml");
    EXPECT_EQ(error.key, k.key) << k.text << " -> " << error.to_string();
    if (k.line > 0) {
      EXPECT_EQ(error.line, k.line) << k.text << " -> " << error.to_string();
    }
    EXPECT_EQ(g.utm_zone, 0);  // untouched
  }
}

TEST(GoalFile, MissingOrDamagedFileIsAnError) {
  test::TempDir dir;
  MissionGoal g;
  rcs::ConfigError error;
  EXPECT_FALSE(load_goal_file((dir.path() / "none.toml").string(), g, error));
  EXPECT_EQ(error.line, 0);
  EXPECT_NE(error.to_string().find("none.toml"), std::string::npos);
  // Cut off mid-value, and binary garbage.
  const std::string cut = dir.write("cut.toml", std::string(kGoodGoal).substr(0, 60));
  EXPECT_FALSE(load_goal_file(cut, g, error));
  EXPECT_NE(error.to_string().find("cut.toml"), std::string::npos);
  const std::string junk = dir.write("junk.toml", std::string("\x00\xff\xfe[goal", 8));
  EXPECT_FALSE(load_goal_file(junk, g, error));
  EXPECT_NE(error.to_string().find("junk.toml"), std::string::npos);
  EXPECT_EQ(g.utm_zone, 0);
}

TEST(SupervisorConfigFile, ShippedFileLoads) {
  SupervisorConfig c;
  rcs::ConfigError error;
  ASSERT_TRUE(load_supervisor_config(std::string(TRAVERSE_SOURCE_DIR) + "/config/supervisor.toml",
                                     c, error))
      << error.to_string();
  EXPECT_DOUBLE_EQ(c.stuck_window_s, 60.0);
  EXPECT_DOUBLE_EQ(c.stuck_min_progress_m, 2.0);
  EXPECT_DOUBLE_EQ(c.gps_stale_s, 2.0);
  EXPECT_FALSE(c.clear_maps_at_start);
  EXPECT_FALSE(c.save_maps_on_failure);
}

TEST(SupervisorConfigFile, MistakesNameFileLineAndKey) {
  SupervisorConfig c;
  rcs::ConfigError error;
  EXPECT_FALSE(parse_supervisor_config("[stuck]\n\nwindow_s = 0\n", "s.toml", c, error));
  EXPECT_EQ(error.line, 3);
  EXPECT_EQ(error.key, "window_s");
  EXPECT_FALSE(parse_supervisor_config("[maps]\nsave_on_failure = 1\n", "s.toml", c, error));
  EXPECT_EQ(error.line, 2);
  EXPECT_EQ(error.key, "save_on_failure");
  EXPECT_DOUBLE_EQ(c.stuck_window_s, 60.0);
  ASSERT_TRUE(parse_supervisor_config("[health]\ngps_stale_s = 5\n", "s.toml", c, error));
  EXPECT_DOUBLE_EQ(c.gps_stale_s, 5.0);
  EXPECT_DOUBLE_EQ(c.module_stale_s, 2.0);
}

}  // namespace
}  // namespace traverse::planning::supervisor
