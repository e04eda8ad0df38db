// The follower's config file: the shipped file loads with its documented values, omitted keys
// keep defaults, and mistakes name the file, line and key and change nothing.
#include "planning/follower/follower_config.hpp"

#include <gtest/gtest.h>

#include <string>

namespace traverse::planning::follower {
namespace {

TEST(FollowerConfig, ShippedFileLoads) {
  FollowerConfig c;
  rcs::ConfigError error;
  ASSERT_TRUE(
      load_follower_config(std::string(TRAVERSE_SOURCE_DIR) + "/config/follower.toml", c, error))
      << error.to_string();
  EXPECT_DOUBLE_EQ(c.vehicle.width_m, 0.8);
  EXPECT_EQ(c.normal.curvature_count, 15);
  EXPECT_EQ(c.corridor.curvature_count, 21);
  EXPECT_DOUBLE_EQ(c.corridor.max_speed_mps, 0.5);
  EXPECT_EQ(c.scoring.clearance_cost, 220);
  EXPECT_FALSE(c.scoring.reject_unknown);
  EXPECT_EQ(c.scoring.progress_stop_cost, 220);     // measured in closed loop (docs/main-job.md)
  EXPECT_DOUBLE_EQ(c.speed.min_speed_factor, 0.5);  // tuned in closed loop (docs/main-job.md)
  EXPECT_DOUBLE_EQ(c.speed.slow_clearance_m, 0.0);  // measured, not clearly better: off
  EXPECT_DOUBLE_EQ(c.scoring.speed_weight, 2.0);
  EXPECT_DOUBLE_EQ(c.goal.lookahead_m, 8.0);
  EXPECT_TRUE(Follower(c).ok());
}

TEST(FollowerConfig, OmittedKeysKeepDefaults) {
  FollowerConfig c;
  rcs::ConfigError error;
  ASSERT_TRUE(parse_follower_config("[vehicle]\nwidth_m = 0.7\n", "f.toml", c, error))
      << error.to_string();
  EXPECT_DOUBLE_EQ(c.vehicle.width_m, 0.7);
  EXPECT_DOUBLE_EQ(c.vehicle.length_m, 1.0);
  EXPECT_EQ(c.normal.speed_count, 3);
}

TEST(FollowerConfig, MistakesNameFileLineAndKey) {
  struct Case {
    const char* text;
    int line;
    const char* key;
  };
  const Case cases[] = {
      {"[vehicle]\nwidth_m = 9\n", 2, "width_m"},
      {"[trajectories]\n\ncurvature_count = 10\n", 3, "curvature_count"},
      {"[trajectories]\ncurvature_count = 41\nspeed_count = 3\n", 3, "speed_count"},
      {"[speed]\nslow_cost_start = 100\nslow_cost_full = 50\n", 3, "slow_cost_full"},
      {"[scoring]\nclearance_cost = 300\n", 2, "clearance_cost"},
      {"[scoring]\nprogress_stop_cost = 251\n", 2, "progress_stop_cost"},  // lethal rejects
      {"[speed]\n\nslow_clearance_m = -0.5\n", 3, "slow_clearance_m"},
      {"[speed]\nslow_clearance_m = 1.5\n", 2, "slow_clearance_m"},  // above clearance_radius_m
      {"[goal]\nlookahed_m = 3\n", 2, "lookahed_m"},
      {"[vehicle\n", 1, ""},
  };
  for (const Case& k : cases) {
    FollowerConfig c;
    rcs::ConfigError error;
    EXPECT_FALSE(parse_follower_config(k.text, "bad.toml", c, error)) << k.text;
    EXPECT_EQ(error.file, "bad.toml");
    EXPECT_EQ(error.line, k.line) << k.text << " -> " << error.to_string();
    EXPECT_EQ(error.key, k.key) << k.text << " -> " << error.to_string();
    EXPECT_DOUBLE_EQ(c.vehicle.width_m, 0.8);  // untouched
  }
  FollowerConfig c;
  rcs::ConfigError error;
  EXPECT_FALSE(load_follower_config("/nonexistent/follower.toml", c, error));
  EXPECT_EQ(error.line, 0);
  EXPECT_NE(error.to_string().find("/nonexistent/follower.toml"), std::string::npos);
}

}  // namespace
}  // namespace traverse::planning::follower
