// config/stereo.toml: the shipped file loads with its documented values, keys left out keep the
// defaults, and mistakes name the file, line, column and key and change nothing.
#include "perception/stereo/stereo_config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

namespace traverse::perception {
namespace {

TEST(StereoConfig, ShippedFileLoads) {
  StereoConfig config;
  rcs::ConfigError error;
  ASSERT_TRUE(
      load_stereo_config(std::string(TRAVERSE_SOURCE_DIR) + "/config/stereo.toml", config, error))
      << error.to_string();
  EXPECT_EQ(config.matcher.method, MatcherMethod::kBlock);  // the semi-global one is opt-in
  EXPECT_EQ(config.matcher.min_disparity, 0);
  EXPECT_EQ(config.matcher.num_disparities, 64);
  EXPECT_EQ(config.matcher.window_size, 9);
  EXPECT_EQ(config.matcher.prefilter_cap, 31);
  EXPECT_EQ(config.matcher.texture_threshold, 10);
  EXPECT_EQ(config.matcher.uniqueness_ratio, 15);
  EXPECT_EQ(config.matcher.lr_max_diff, 1);
  EXPECT_EQ(config.matcher.subpixel, SubpixelFit::kEquiangular);
  EXPECT_EQ(config.matcher.kernel, MatcherKernel::kVector);
  EXPECT_EQ(check_matcher_params(config.matcher), nullptr);
  EXPECT_DOUBLE_EQ(config.mount.x_m, 0.30);
  EXPECT_DOUBLE_EQ(config.mount.z_m, 0.95);
  EXPECT_NEAR(config.mount.pitch_rad, 15.0 * std::numbers::pi / 180.0, 1e-12);
  EXPECT_DOUBLE_EQ(config.max_range_m, 15.0);
  EXPECT_EQ(config.calibration, "stereo_calibration.yml");
}

TEST(StereoConfig, KeysLeftOutKeepTheDefaults) {
  StereoConfig config;
  rcs::ConfigError error;
  ASSERT_TRUE(parse_stereo_config(
      "[matcher]\nwindow_size = 11\nkernel = \"scalar\"\nsubpixel = \"parabola\"\n", "s.toml",
      config, error))
      << error.to_string();
  EXPECT_EQ(config.matcher.window_size, 11);
  EXPECT_EQ(config.matcher.kernel, MatcherKernel::kScalar);
  EXPECT_EQ(config.matcher.subpixel, SubpixelFit::kParabola);
  EXPECT_EQ(config.matcher.num_disparities, MatcherParams{}.num_disparities);
  EXPECT_EQ(config.matcher.method, MatcherMethod::kBlock);
  EXPECT_TRUE(config.calibration.empty());
  // The one line that switches SP1 to the semi-global matcher.
  ASSERT_TRUE(parse_stereo_config("[matcher]\nmethod = \"sgm\"\n", "s.toml", config, error))
      << error.to_string();
  EXPECT_EQ(config.matcher.method, MatcherMethod::kSemiGlobal);
  EXPECT_EQ(config.matcher.sgm_p2, MatcherParams{}.sgm_p2);
  ASSERT_TRUE(parse_stereo_config("", "empty.toml", config, error));
}

TEST(StereoConfig, MistakesNameFileLineAndKeyAndChangeNothing) {
  struct Case {
    const char* text;
    const char* message;
  };
  const Case cases[] = {
      {"[matcher]\nwindow = 9\n",
       "s.toml:2:1: key 'window': unknown key (allowed: method, min_disparity, num_disparities, "
       "window_size, prefilter_cap, texture_threshold, uniqueness_ratio, lr_max_diff, subpixel, "
       "kernel, sgm_p1, sgm_p2, sgm_p2_gradient, sgm_speckle_window, sgm_speckle_range, "
       "sgm_paths)"},
      {"[matcher]\nmethod = \"census\"\n", "s.toml:2:10: key 'method': must be one of"},
      {"[matcher]\nsgm_p1 = 20\nsgm_p2 = 10\n",
       "s.toml:3:10: key 'sgm_p2': must not be below sgm_p1"},
      {"[matcher]\nsgm_p2 = 116\n", "s.toml:2:10: key 'sgm_p2': must be in 1..115 (got 116)"},
      {"[matcher]\nsgm_paths = 4\n", "s.toml:2:13: key 'sgm_paths': must be 3 or 5"},
      {"[matcher]\nsgm_speckle_range = 17\n",
       "s.toml:2:21: key 'sgm_speckle_range': must be in 0..16 (got 17)"},
      {"[matcher]\nnum_disparities = 40\n",
       "s.toml:2:19: key 'num_disparities': must be a multiple of 16"},
      {"[matcher]\nnum_disparities = 512\n",
       "s.toml:2:19: key 'num_disparities': must be in 16..256 (got 512)"},
      {"[matcher]\nwindow_size = 10\n", "s.toml:2:15: key 'window_size': must be odd"},
      {"[matcher]\nprefilter_cap = 63\nwindow_size = 21\n", nullptr},  // largest costs fit 16 bits
      {"[matcher]\nprefilter_cap = 63\n\nwindow_size = 19\nuniqueness_ratio = 101\n",
       "s.toml:5:20: key 'uniqueness_ratio': must be in 0..100 (got 101)"},
      {"[matcher]\nkernel = \"simd\"\n", "s.toml:2:10: key 'kernel': must be one of"},
      {"[mount]\nx_m = 0.3\ny_m = 0.0\n", "s.toml:1:1: key 'z_m': missing required key"},
      {"[mount]\nx_m = 0.3\ny_m = 0.0\nz_m = 1.0\npitch_deg = 95\n",
       "s.toml:5:13: key 'pitch_deg': must be in -90..90 (got 95)"},
      {"[range]\nmax_m = \"far\"\n", "s.toml:2:9: key 'max_m': must be a number (got string)"},
      {"[calibration]\nfile = 3\n", "s.toml:2:8: key 'file': must be a string (got integer)"},
      {"matcher = 3\n", "s.toml:1:11: key 'matcher': must be a table (got integer)"},
  };
  for (const Case& c : cases) {
    StereoConfig config;
    config.matcher.window_size = 7;  // a marker that must survive a failed load
    rcs::ConfigError error;
    const bool ok = parse_stereo_config(c.text, "s.toml", config, error);
    if (c.message == nullptr) {
      EXPECT_TRUE(ok) << c.text << error.to_string();
      continue;
    }
    EXPECT_FALSE(ok) << c.text;
    EXPECT_EQ(error.to_string().rfind(c.message, 0), 0u) << error.to_string();
    EXPECT_EQ(config.matcher.window_size, 7);
  }
}

TEST(StereoConfig, MissingFileIsAnErrorAtLineZero) {
  StereoConfig config;
  rcs::ConfigError error;
  EXPECT_FALSE(load_stereo_config("/nonexistent/stereo.toml", config, error));
  EXPECT_EQ(error.line, 0);
  EXPECT_EQ(error.file, "/nonexistent/stereo.toml");
}

}  // namespace
}  // namespace traverse::perception
