// POSE's config file: the shipped file loads with its documented values, keys left out keep the
// defaults, and each mistake names the file, line and key and changes nothing.
#include "mapping/pose_estimation/pose_config.hpp"

#include <gtest/gtest.h>

#include <string>

#include "tests/support/temp_dir.hpp"

namespace traverse::mapping {
namespace {

TEST(PoseConfig, ShippedFileLoads) {
  PoseConfig config;
  rcs::ConfigError error;
  ASSERT_TRUE(
      load_pose_config(std::string(TRAVERSE_SOURCE_DIR) + "/config/pose.toml", config, error))
      << error.to_string();
  EXPECT_DOUBLE_EQ(config.local.wheel_track_m, 0.5);
  EXPECT_DOUBLE_EQ(config.local.ticks_per_metre, 2000.0);
  EXPECT_DOUBLE_EQ(config.local.gyro_yaw_rate_noise_rad_s, 0.01);
  EXPECT_TRUE(config.local.gravity_compensation);
  EXPECT_TRUE(config.local.bound_slip_speed);
  EXPECT_DOUBLE_EQ(config.local.pitch_time_constant_s, 1.0);
  EXPECT_DOUBLE_EQ(config.local.pitch_gate_rad, 0.15);
  EXPECT_DOUBLE_EQ(config.local.slip.yaw_rate_threshold_rad_s, 0.15);
  EXPECT_EQ(config.local.slip.detect_cycles, 3);
  EXPECT_EQ(config.local.slip.clear_cycles, 10);
  EXPECT_DOUBLE_EQ(config.local.slip.encoder_noise_inflation, 100.0);
  EXPECT_EQ(config.global.utm_zone, 0);
  EXPECT_DOUBLE_EQ(config.global.position_gate_chi2, 13.82);
  EXPECT_DOUBLE_EQ(config.global.course_gate_chi2, 10.83);
  EXPECT_EQ(config.global.max_consecutive_rejections, 25);
  EXPECT_DOUBLE_EQ(config.global.heading_init_distance_m, 5.0);
}

TEST(PoseConfig, KeysLeftOutKeepTheDefaults) {
  PoseConfig config;
  const PoseConfig defaults;
  rcs::ConfigError error;
  ASSERT_TRUE(parse_pose_config("[global]\nutm_zone = 18\nhemisphere = \"south\"\n", "p.toml",
                                config, error))
      << error.to_string();
  EXPECT_EQ(config.global.utm_zone, 18);
  EXPECT_FALSE(config.global.north);
  EXPECT_DOUBLE_EQ(config.global.gps_sigma_m, defaults.global.gps_sigma_m);
  EXPECT_DOUBLE_EQ(config.local.wheel_track_m, defaults.local.wheel_track_m);
  ASSERT_TRUE(parse_pose_config("", "empty.toml", config, error));
}

TEST(PoseConfig, MissingFileIsAnErrorAtLineZero) {
  test::TempDir dir;
  PoseConfig config;
  rcs::ConfigError error;
  const std::string path = (dir.path() / "absent.toml").string();
  EXPECT_FALSE(load_pose_config(path, config, error));
  EXPECT_EQ(error.file, path);
  EXPECT_EQ(error.line, 0);
}

TEST(PoseConfig, DamagedFileIsASyntaxErrorWithItsLine) {
  test::TempDir dir;
  const std::string path = dir.write("pose.toml", "[local]\nwheel_track_m = 0.5\n[slip\n");
  PoseConfig config;
  rcs::ConfigError error;
  EXPECT_FALSE(load_pose_config(path, config, error));
  EXPECT_EQ(error.file, path);
  EXPECT_EQ(error.line, 3);
}

struct Mistake {
  const char* text;
  const char* message;  // the whole message
};

class PoseConfigMistake : public ::testing::TestWithParam<Mistake> {};

TEST_P(PoseConfigMistake, NamesFileLineAndKeyAndChangesNothing) {
  PoseConfig config;
  config.local.wheel_track_m = 0.7;  // a marker that must survive the failed load
  config.global.gps_sigma_m = 3.0;
  rcs::ConfigError error;
  EXPECT_FALSE(parse_pose_config(GetParam().text, "p.toml", config, error));
  EXPECT_EQ(error.to_string(), GetParam().message);
  EXPECT_DOUBLE_EQ(config.local.wheel_track_m, 0.7);
  EXPECT_DOUBLE_EQ(config.global.gps_sigma_m, 3.0);
}

INSTANTIATE_TEST_SUITE_P(
    Each, PoseConfigMistake,
    ::testing::Values(
        Mistake{"[local]\nwheel_track = 0.5\n",
                "p.toml:2:1: key 'wheel_track': unknown key (allowed: wheel_track_m, "
                "ticks_per_metre, max_dt_s, accel_noise_mps2, yaw_accel_noise_rad_s2, "
                "encoder_speed_noise_mps, encoder_yaw_rate_noise_rad_s, "
                "gyro_yaw_rate_noise_rad_s, accel_speed_noise_mps, accel_speed_time_constant_s, "
                "gravity_compensation, bound_slip_speed, pitch_time_constant_s, pitch_gate_rad)"},
        Mistake{"[local]\nwheel_track_m = 0.0\n",
                "p.toml:2:17: key 'wheel_track_m': must be in 0.05..5 (got 0)"},
        Mistake{"[local]\ngyro_yaw_rate_noise_rad_s = \"low\"\n",
                "p.toml:2:29: key 'gyro_yaw_rate_noise_rad_s': must be a number (got string)"},
        Mistake{"[local]\nencoder_speed_noise_mps = 0\n",
                "p.toml:2:27: key 'encoder_speed_noise_mps': must be in 1e-05..10 (got 0)"},
        Mistake{"[slip]\ndetect_cycles = 0\n",
                "p.toml:2:17: key 'detect_cycles': must be in 1..1000 (got 0)"},
        Mistake{"[slip]\nclear_cycles = 2.5\n",
                "p.toml:2:16: key 'clear_cycles': must be an integer (got floating-point number)"},
        Mistake{"[slip]\nencoder_noise_inflation = 0.5\n",
                "p.toml:2:27: key 'encoder_noise_inflation': must be in 1..1e+06 (got 0.5)"},
        Mistake{"[global]\nutm_zone = 61\n",
                "p.toml:2:12: key 'utm_zone': must be in 0..60 (got 61)"},
        Mistake{"[global]\nutm_zone = 18\nhemisphere = \"up\"\n",
                "p.toml:3:14: key 'hemisphere': must be one of \"north\", \"south\" (got \"up\")"},
        Mistake{"[global]\nhemisphere = \"south\"\n",
                "p.toml:2:14: key 'hemisphere': needs utm_zone (with utm_zone = 0 the first "
                "fix decides)"},
        Mistake{"[global]\nposition_gate_chi2 = -1\n",
                "p.toml:2:22: key 'position_gate_chi2': must be in 0.1..1000 (got -1)"},
        Mistake{"[global]\nmax_consecutive_rejections = 0\n",
                "p.toml:2:30: key 'max_consecutive_rejections': must be in 1..10000 (got 0)"},
        Mistake{"global = 3\n", "p.toml:1:10: key 'global': must be a table (got integer)"},
        Mistake{"[gps]\nsigma = 1\n",
                "p.toml:1:2: key 'gps': unknown key (allowed: local, slip, global)"}));

}  // namespace
}  // namespace traverse::mapping
