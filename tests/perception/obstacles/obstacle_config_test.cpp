// config/obstacles.toml: the shipped file loads with its documented values, keys left out keep
// the defaults, and mistakes name the file, line, column and key and change nothing.
#include "perception/obstacles/obstacle_config.hpp"

#include <gtest/gtest.h>

#include <string>

namespace traverse::perception {
namespace {

TEST(ObstacleConfig, ShippedFileLoads) {
  ObstacleConfig config;
  rcs::ConfigError error;
  ASSERT_TRUE(load_obstacle_config(std::string(TRAVERSE_SOURCE_DIR) + "/config/obstacles.toml",
                                   config, error))
      << error.to_string();
  EXPECT_DOUBLE_EQ(config.labeler.contact_x_m, 0.25);
  EXPECT_DOUBLE_EQ(config.labeler.max_ground_slope, 0.5);
  EXPECT_DOUBLE_EQ(config.labeler.short_obstacle_height_m, 0.05);
  EXPECT_DOUBLE_EQ(config.labeler.min_run_m, 0.01);
  EXPECT_DOUBLE_EQ(config.labeler.disparity_sigma_px, 0.0);
  EXPECT_DOUBLE_EQ(config.labeler.noise_sigmas, 2.5);
  EXPECT_DOUBLE_EQ(config.labeler.tolerance_per_m, 0.01);
  // The camera comes from the calibration at start-up, never from this file.
  EXPECT_DOUBLE_EQ(config.labeler.camera.focal_px, 0.0);
  EXPECT_DOUBLE_EQ(config.labeler.cover_height_m, 1.5);
  EXPECT_DOUBLE_EQ(config.negative.cell_size_m, 0.1);
  EXPECT_DOUBLE_EQ(config.negative.min_x_m, 1.5);  // measured in closed loop (docs/main-job.md)
  EXPECT_DOUBLE_EQ(config.negative.max_x_m, 6.0);
  EXPECT_DOUBLE_EQ(config.negative.fill_m, 0.0);  // its false borders persist (docs/main-job.md)
  EXPECT_TRUE(config.negative.fill_low);          // the bottom seen instead (docs/obstacles.md)
  EXPECT_TRUE(config.negative.lateral);           // ditches alongside (docs/obstacles.md)
  EXPECT_DOUBLE_EQ(config.negative.shadow_height_m, 0.3);
  EXPECT_DOUBLE_EQ(config.negative.depth_m, 0.3);
  EXPECT_DOUBLE_EQ(config.negative.min_hole_m, 1.0);
  EXPECT_DOUBLE_EQ(config.cells.cell_size_m, 0.2);
  EXPECT_EQ(config.cells.min_points, 2);
  EXPECT_EQ(config.cells.negative_cost, 250);
  EXPECT_TRUE(config.cells.withdraw_negative);
  EXPECT_TRUE(config.cells.holes_override_stereo);
  EXPECT_EQ(check_obstacle_params(config.labeler), nullptr);
  EXPECT_EQ(check_negative_obstacle_params(config.negative), nullptr);
  EXPECT_EQ(check_cost_cell_params(config.cells), nullptr);
}

TEST(ObstacleConfig, KeysLeftOutKeepTheDefaults) {
  ObstacleConfig config;
  rcs::ConfigError error;
  ASSERT_TRUE(parse_obstacle_config("[labeler]\ncover_height_m = 2\n[cells]\nnegative_cost = 200\n",
                                    "o.toml", config, error))
      << error.to_string();
  EXPECT_DOUBLE_EQ(config.labeler.cover_height_m, 2.0);
  EXPECT_EQ(config.cells.negative_cost, 200);
  EXPECT_DOUBLE_EQ(config.labeler.max_ground_slope, ObstacleParams{}.max_ground_slope);
  EXPECT_DOUBLE_EQ(config.negative.depth_m, NegativeObstacleParams{}.depth_m);
  ASSERT_TRUE(parse_obstacle_config("", "empty.toml", config, error));
}

TEST(ObstacleConfig, MistakesNameFileLineAndKeyAndChangeNothing) {
  struct Case {
    const char* text;
    const char* message;
  };
  const Case cases[] = {
      {"[labeler]\nslope = 0.5\n",
       "o.toml:2:1: key 'slope': unknown key (allowed: contact_x_m, contact_z_m, max_ground_slope, "
       "min_run_m, ground_tolerance_m, disparity_sigma_px, noise_sigmas, tolerance_per_m, "
       "short_obstacle_height_m, cover_height_m)"},
      {"[labeler]\ndisparity_sigma_px = 5\n",
       "o.toml:2:22: key 'disparity_sigma_px': must be in 0..4 (got 5)"},
      {"[labeler]\nmax_ground_slope = 0\n",
       "o.toml:2:20: key 'max_ground_slope': must be in 0.01..10 (got 0)"},
      {"[labeler]\ncover_height_m = 0.2\nshort_obstacle_height_m = 0.3\n",
       "o.toml:2:18: key 'cover_height_m': must be above short_obstacle_height_m"},
      {"[labeler]\nground_tolerance_m = 0.1\n",
       "o.toml:1:1: key 'short_obstacle_height_m': must be at least ground_tolerance_m"},
      {"[negative]\nmin_x_m = 3.0\nmax_x_m = 2.0\n",
       "o.toml:3:11: key 'max_x_m': must be above min_x_m"},
      {"[negative]\nmin_points = 0\n", "o.toml:2:14: key 'min_points': must be in 1..1000 (got 0)"},
      {"[negative]\nshadow_height_m = -1\n",
       "o.toml:2:19: key 'shadow_height_m': must be in 0..10 (got -1)"},
      {"[cells]\nholes_override_stereo = 1\n",
       "o.toml:2:25: key 'holes_override_stereo': must be true or false (got integer)"},
      {"[negative]\ncell_size_m = 0.01\nhalf_width_m = 30\n",
       "o.toml:2:15: key 'cell_size_m': the window has too many cells (at most 4000 a side and "
       "1000000 in all)"},
      {"[cells]\nnegative_cost = 255\n",
       "o.toml:2:17: key 'negative_cost': must be in 0..250 (got 255)"},
      {"[cells]\ncell_size_m = \"fine\"\n",
       "o.toml:2:15: key 'cell_size_m': must be a number (got string)"},
      {"cells = 3\n", "o.toml:1:9: key 'cells': must be a table (got integer)"},
      {"[stereo]\n", "o.toml:1:2: key 'stereo': unknown key (allowed: labeler, negative, cells)"},
  };
  for (const Case& c : cases) {
    ObstacleConfig config;
    config.labeler.min_run_m = 0.123;  // a marker that must survive a failed load
    rcs::ConfigError error;
    EXPECT_FALSE(parse_obstacle_config(c.text, "o.toml", config, error)) << c.text;
    EXPECT_EQ(error.to_string(), c.message) << c.text;
    EXPECT_DOUBLE_EQ(config.labeler.min_run_m, 0.123) << c.text;
  }
}

TEST(ObstacleConfig, MissingFileIsAnErrorAtLineZero) {
  ObstacleConfig config;
  rcs::ConfigError error;
  EXPECT_FALSE(load_obstacle_config("/nonexistent/obstacles.toml", config, error));
  EXPECT_EQ(error.line, 0);
  EXPECT_EQ(error.file, "/nonexistent/obstacles.toml");
}

}  // namespace
}  // namespace traverse::perception
