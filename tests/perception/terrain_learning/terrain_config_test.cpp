// The SP2 config file: the shipped file loads with its documented values, keys left out keep the
// defaults, and each mistake names the file, line and key and changes nothing.
#include "perception/terrain_learning/terrain_config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace traverse::perception {
namespace {

TEST(TerrainConfig, ShippedFileLoads) {
  TerrainConfig c;
  c.params.min_points = 1;  // must be overwritten by the file
  rcs::ConfigError error;
  ASSERT_TRUE(load_terrain_config(
      std::string(TRAVERSE_SOURCE_DIR) + "/config/terrain_learning.toml", c, error))
      << error.to_string();
  EXPECT_FALSE(c.enabled);  // measured, off (docs/terrain-learning.md)
  EXPECT_EQ(c.params.min_points, 32);
  EXPECT_DOUBLE_EQ(c.params.purity, 0.95);
  EXPECT_NEAR(c.params.max_turn_rate_rad_s, 10.0 * M_PI / 180.0, 1e-12);
  EXPECT_FLOAT_EQ(c.params.match_distance, 1.0f);
  EXPECT_FLOAT_EQ(c.params.weights.colour, 1.0f);
  EXPECT_FLOAT_EQ(c.params.weights.texture, 0.25f);
  EXPECT_DOUBLE_EQ(c.params.footprint.length_m, 0.9);
  EXPECT_DOUBLE_EQ(c.params.footprint.min_travel_m, 0.3);
  EXPECT_DOUBLE_EQ(c.params.min_footprint_share, 0.25);
  EXPECT_FLOAT_EQ(c.params.bump_vote, 10.0f);
  EXPECT_FLOAT_EQ(c.params.experience_scale, 20.0f);
  EXPECT_FLOAT_EQ(c.params.max_trust, 0.8f);
  EXPECT_EQ(c.params.send_delta, 8);
  EXPECT_EQ(check_terrain_params(c.params), nullptr);
}

TEST(TerrainConfig, KeysLeftOutKeepTheDefaults) {
  TerrainConfig c;
  const TerrainConfig defaults;
  rcs::ConfigError error;
  ASSERT_TRUE(
      parse_terrain_config("enabled = false\n[experience]\nbump_vote = 4\n", "t.toml", c, error))
      << error.to_string();
  EXPECT_FALSE(c.enabled);
  EXPECT_FLOAT_EQ(c.params.bump_vote, 4.0f);
  EXPECT_FLOAT_EQ(c.params.drive_vote, defaults.params.drive_vote);
  EXPECT_EQ(c.params.min_points, defaults.params.min_points);
  ASSERT_TRUE(parse_terrain_config("", "empty.toml", c, error));
}

void expect_error(const char* text, const std::string& message) {
  TerrainConfig c;
  c.params.send_delta = 77;  // a marker that must survive the failed load
  rcs::ConfigError error;
  EXPECT_FALSE(parse_terrain_config(text, "t.toml", c, error)) << text;
  EXPECT_EQ(error.to_string(), message) << text;
  EXPECT_EQ(c.params.send_delta, 77);
}

TEST(TerrainConfig, MistakesNameFileLineAndKey) {
  expect_error("[cells]\nmin_points = 0\n",
               "t.toml:2:14: key 'min_points': must be in 1..255 (got 0)");
  expect_error("[cells]\npurity = 0.5\n",
               "t.toml:2:10: key 'purity': must be above 0.5 (a majority)");
  expect_error("[models]\nmatch_distance = -1\n",
               "t.toml:2:18: key 'match_distance': must be in 1e-06..10 (got -1)");
  expect_error("[experience]\nmax_trust = 1.5\n",
               "t.toml:2:13: key 'max_trust': must be in 0..1 (got 1.5)");
  expect_error("[output]\nsend_delta = 300\n",
               "t.toml:2:14: key 'send_delta': must be in 1..250 (got 300)");
  expect_error("[cells]\nmin_point = 3\n",
               "t.toml:2:1: key 'min_point': unknown key (allowed: min_points, purity, "
               "max_turn_rate_deg_s, min_speed_mps)");
  expect_error("enabled = 3\n", "t.toml:1:11: key 'enabled': must be true or false (got integer)");
}

TEST(TerrainConfig, MissingFileIsAnError) {
  TerrainConfig c;
  rcs::ConfigError error;
  EXPECT_FALSE(load_terrain_config("/no/such/terrain_learning.toml", c, error));
  EXPECT_NE(error.to_string().find("/no/such/terrain_learning.toml"), std::string::npos);
}

}  // namespace
}  // namespace traverse::perception
