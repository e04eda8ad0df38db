// The behaviours config file: the shipped file loads with its documented values, omitted keys
// keep defaults, and mistakes name the file, line and key and change nothing.
#include "planning/behaviours/behaviours_config.hpp"

#include <gtest/gtest.h>

#include <string>

namespace traverse::planning::behaviours {
namespace {

TEST(BehavioursConfig, ShippedFileLoads) {
  BehaviourConfig c;
  rcs::ConfigError error;
  ASSERT_TRUE(load_behaviours_config(std::string(TRAVERSE_SOURCE_DIR) + "/config/behaviours.toml",
                                     c, error))
      << error.to_string();
  EXPECT_DOUBLE_EQ(c.reverse.distance_m, 0.6);
  EXPECT_DOUBLE_EQ(c.reverse.wedged_s, 0.8);
  EXPECT_DOUBLE_EQ(c.reverse.escape_turn_rad_s, 0.6);
  EXPECT_EQ(c.slip.random_steps, 4);
  EXPECT_EQ(c.slip.seed, 20070901u);
  EXPECT_DOUBLE_EQ(c.hill.pitch_rad, 0.15);
  EXPECT_DOUBLE_EQ(c.aggressive.no_progress_s, 10.0);
  EXPECT_DOUBLE_EQ(c.corridor.exit_m, 0.8);
}

TEST(BehavioursConfig, OmittedKeysKeepDefaults) {
  BehaviourConfig c;
  rcs::ConfigError error;
  ASSERT_TRUE(parse_behaviours_config("[slipping]\nseed = 7\n", "b.toml", c, error))
      << error.to_string();
  EXPECT_EQ(c.slip.seed, 7u);
  EXPECT_DOUBLE_EQ(c.slip.detect_s, 0.5);
  EXPECT_DOUBLE_EQ(c.reverse.speed_mps, 0.4);
}

TEST(BehavioursConfig, MistakesNameFileLineAndKey) {
  struct Case {
    const char* text;
    int line;
    const char* key;
  };
  const Case cases[] = {
      {"[reverse_from_bumper]\nspeed_mps = -1\n", 2, "speed_mps"},
      {"[slipping]\n\nrandom_steps = 1.5\n", 3, "random_steps"},
      {"[slipping]\nseed = -3\n", 2, "seed"},
      {"[hill_climb]\npitch_rad = 0.1\nexit_pitch_rad = 0.2\n", 3, "exit_pitch_rad"},
      {"[narrow_corridor]\nenter_m = 0.9\nexit_m = 0.5\n", 3, "exit_m"},
      {"[aggressive]\nburst = 3\n", 2, "burst"},
      {"[hill]\n", 1, "hill"},
      {"x = [\n", 1, ""},
  };
  for (const Case& k : cases) {
    BehaviourConfig c;
    rcs::ConfigError error;
    EXPECT_FALSE(parse_behaviours_config(k.text, "bad.toml", c, error)) << k.text;
    EXPECT_EQ(error.file, "bad.toml");
    EXPECT_EQ(error.line, k.line) << k.text << " -> " << error.to_string();
    EXPECT_EQ(error.key, k.key) << k.text << " -> " << error.to_string();
    EXPECT_DOUBLE_EQ(c.reverse.speed_mps, 0.4);
  }
  BehaviourConfig c;
  rcs::ConfigError error;
  EXPECT_FALSE(load_behaviours_config("/nonexistent/behaviours.toml", c, error));
  EXPECT_NE(error.to_string().find("/nonexistent/behaviours.toml"), std::string::npos);
}

}  // namespace
}  // namespace traverse::planning::behaviours
