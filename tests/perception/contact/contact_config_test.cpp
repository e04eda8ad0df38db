// config/contact.toml: the shipped file loads with its documented values (degrees become
// radians), keys left out keep the defaults, and mistakes name the file, line, column and key and
// change nothing.
#include "perception/contact/contact_config.hpp"

#include <gtest/gtest.h>

#include <numbers>
#include <string>

namespace traverse::perception {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

TEST(ContactConfig, ShippedFileLoads) {
  ContactParams p;
  rcs::ConfigError error;
  ASSERT_TRUE(
      load_contact_config(std::string(TRAVERSE_SOURCE_DIR) + "/config/contact.toml", p, error))
      << error.to_string();
  EXPECT_DOUBLE_EQ(p.front_x_m, 0.5);
  EXPECT_DOUBLE_EQ(p.rear_x_m, -0.5);
  EXPECT_DOUBLE_EQ(p.width_m, 0.7);
  EXPECT_DOUBLE_EQ(p.bumper_width_m, 0.6);
  EXPECT_DOUBLE_EQ(p.bumper_depth_m, 0.2);
  EXPECT_EQ(p.infrared_cost, 250);
  EXPECT_DOUBLE_EQ(p.infrared_left.y_m, 0.2);
  EXPECT_NEAR(p.infrared_left.yaw_rad, 15.0 * kDeg, 1e-12);
  EXPECT_NEAR(p.infrared_right.yaw_rad, -15.0 * kDeg, 1e-12);
  EXPECT_DOUBLE_EQ(p.infrared_right.max_range_m, 1.5);
  EXPECT_DOUBLE_EQ(p.slip_on_ratio, 0.5);
  EXPECT_DOUBLE_EQ(p.slip_off_ratio, 0.3);
  EXPECT_EQ(p.slip_cost, 150);
  EXPECT_DOUBLE_EQ(p.current_on_a, 8.0);
  EXPECT_DOUBLE_EQ(p.resist_off_speed_mps, 0.3);
  EXPECT_NEAR(p.hill_pitch_rad, 10.0 * kDeg, 1e-12);
  EXPECT_EQ(p.push_cost, 200);
  EXPECT_EQ(check_contact_params(p), nullptr);
}

TEST(ContactConfig, KeysLeftOutKeepTheDefaults) {
  ContactParams p;
  rcs::ConfigError error;
  ASSERT_TRUE(parse_contact_config("[slip]\ncost = 90\n", "c.toml", p, error)) << error.to_string();
  EXPECT_EQ(p.slip_cost, 90);
  EXPECT_DOUBLE_EQ(p.slip_on_ratio, ContactParams{}.slip_on_ratio);
  EXPECT_DOUBLE_EQ(p.front_x_m, ContactParams{}.front_x_m);
  ASSERT_TRUE(parse_contact_config("", "empty.toml", p, error));
}

TEST(ContactConfig, MistakesNameFileLineAndKeyAndChangeNothing) {
  struct Case {
    const char* text;
    const char* message;
  };
  const Case cases[] = {
      {"[footprint]\nfront_x_m = 0.5\nrear_x_m = -0.5\n",
       "c.toml:1:1: key 'width_m': missing required key"},
      {"[footprint]\nfront_x_m = -0.5\nrear_x_m = 0.5\nwidth_m = 0.7\n",
       "c.toml:2:13: key 'front_x_m': must be ahead of rear_x_m"},
      {"[bumper]\ndepth_m = 3\n", "c.toml:2:11: key 'depth_m': must be in 0.05..2 (got 3)"},
      {"[infrared]\ncost = 251\n", "c.toml:2:8: key 'cost': must be in 0..250 (got 251)"},
      {"[infrared.left]\nx_m = 0.5\ny_m = 0.2\n",
       "c.toml:1:1: key 'yaw_deg': missing required key"},
      {"[infrared.right]\nx_m = 0.5\ny_m = -0.2\nyaw_deg = 0\nmin_range_m = 1\nmax_range_m = 0.5\n",
       "c.toml:6:15: key 'max_range_m': must be above min_range_m"},
      {"[infrared.middle]\nx_m = 0.5\n",
       "c.toml:1:11: key 'middle': unknown key (allowed: cost, left, right)"},
      {"[slip]\non_ratio = 0.3\noff_ratio = 0.3\n",
       "c.toml:3:13: key 'off_ratio': must be below on_ratio"},
      {"[resistance]\ncurrent_on_a = 5\n",
       "c.toml:1:1: key 'current_off_a': must be below current_on_a"},
      {"[resistance]\non_speed_mps = 0.5\n",
       "c.toml:2:16: key 'on_speed_mps': must be below off_speed_mps"},
      {"[resistance]\nhill_pitch_deg = true\n",
       "c.toml:2:18: key 'hill_pitch_deg': must be a number (got boolean)"},
      {"[ir]\n",
       "c.toml:1:2: key 'ir': unknown key (allowed: footprint, bumper, infrared, slip, "
       "resistance)"},
  };
  for (const Case& c : cases) {
    ContactParams p;
    p.slip_cost = 7;  // a marker that must survive a failed load
    rcs::ConfigError error;
    EXPECT_FALSE(parse_contact_config(c.text, "c.toml", p, error)) << c.text;
    EXPECT_EQ(error.to_string(), c.message) << c.text;
    EXPECT_EQ(p.slip_cost, 7) << c.text;
  }
}

}  // namespace
}  // namespace traverse::perception
