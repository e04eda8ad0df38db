// The comms interface's config file: the shipped file loads with its documented values, keys left
// out keep the defaults, and mistakes name the file, line and key and change nothing.
#include "planning/comms/comms_config.hpp"

#include <gtest/gtest.h>

#include <string>

namespace traverse::planning::comms {
namespace {

TEST(CommsConfig, ShippedFileLoads) {
  CommsConfig config;
  rcs::ConfigError error;
  ASSERT_TRUE(
      load_comms_config(std::string(TRAVERSE_SOURCE_DIR) + "/config/comms.toml", config, error))
      << error.to_string();
  EXPECT_DOUBLE_EQ(config.limits.max_speed_mps, 1.3);
  EXPECT_DOUBLE_EQ(config.limits.max_accel_mps2, 1.0);
  EXPECT_DOUBLE_EQ(config.limits.max_decel_mps2, 2.0);
  EXPECT_DOUBLE_EQ(config.limits.max_jerk_mps3, 10.0);
  EXPECT_DOUBLE_EQ(config.limits.wheel_track_m, 0.5);
  EXPECT_EQ(config.command_timeout, 100 * rcs::kNanosPerMilli);
  EXPECT_EQ(config.status_timeout, 100 * rcs::kNanosPerMilli);
}

TEST(CommsConfig, KeysLeftOutKeepTheDefaults) {
  CommsConfig config;
  const CommsConfig defaults;
  rcs::ConfigError error;
  ASSERT_TRUE(parse_comms_config("[timeouts]\ncommand_ms = 250\n", "c.toml", config, error))
      << error.to_string();
  EXPECT_EQ(config.command_timeout, 250 * rcs::kNanosPerMilli);
  EXPECT_EQ(config.status_timeout, defaults.status_timeout);
  EXPECT_DOUBLE_EQ(config.limits.max_speed_mps, defaults.limits.max_speed_mps);
  ASSERT_TRUE(parse_comms_config("", "empty.toml", config, error));
}

TEST(CommsConfig, MistakesNameFileLineAndKeyAndChangeNothing) {
  struct Case {
    const char* text;
    const char* message;
  };
  const Case cases[] = {
      {"[limits]\nmax_speed = 1.0\n", "c.toml:2:1: key 'max_speed': unknown key"},
      {"[limits]\nmax_accel_mps2 = \"fast\"\n",
       "c.toml:2:18: key 'max_accel_mps2': must be a number"},
      {"[limits]\nwheel_track_m = 0.0\n", "c.toml:2:17: key 'wheel_track_m': must be in"},
      {"[timeouts]\ncommand_ms = 10\n", "c.toml:2:14: key 'command_ms': must be in 40..10000"},
      {"[timeouts]\nstatus_ms = 0.5\n", "c.toml:2:13: key 'status_ms': must be an integer"},
      {"speed = 1\n", "c.toml:1:1: key 'speed': unknown key"},
  };
  for (const Case& c : cases) {
    CommsConfig config;
    config.limits.max_speed_mps = 0.7;  // a marker that must survive the failed load
    rcs::ConfigError error;
    EXPECT_FALSE(parse_comms_config(c.text, "c.toml", config, error)) << c.text;
    EXPECT_EQ(error.to_string().rfind(c.message, 0), 0u) << error.to_string();
    EXPECT_DOUBLE_EQ(config.limits.max_speed_mps, 0.7);
  }
}

TEST(CommsConfig, MissingFileIsAnErrorAtLineZero) {
  CommsConfig config;
  rcs::ConfigError error;
  EXPECT_FALSE(load_comms_config("/nonexistent/comms.toml", config, error));
  EXPECT_EQ(error.line, 0);
  EXPECT_EQ(error.file, "/nonexistent/comms.toml");
}

}  // namespace
}  // namespace traverse::planning::comms
