// config/planner.toml as shipped, partial files keeping defaults, and mistakes reported with
// file, line and key.
#include "planning/cost_table/planner_config.hpp"

#include <gtest/gtest.h>

namespace traverse::planning::cost_table {
namespace {

TEST(PlannerConfig, ShippedFileLoads) {
  CostTableConfig c;
  rcs::ConfigError error;
  ASSERT_TRUE(
      load_planner_config(std::string(TRAVERSE_SOURCE_DIR) + "/config/planner.toml", c, error))
      << error.to_string();
  EXPECT_EQ(c.cost_scale, 50.0);
  EXPECT_EQ(c.unknown_cost, 100);
  EXPECT_EQ(c.blocked_cost, 200);
  EXPECT_EQ(c.near_blocked_cost, 0);  // off (docs/main-job.md, session 11)
  EXPECT_TRUE(c.unblock_if_no_path);  // on (docs/main-job.md, session 12)
  EXPECT_EQ(c.bias_radius_cells, 8);
  EXPECT_EQ(c.ahead_scale, 0.8);
  EXPECT_EQ(c.behind_scale, 1.5);
}

TEST(PlannerConfig, MissingKeysKeepDefaults) {
  CostTableConfig c;
  rcs::ConfigError error;
  ASSERT_TRUE(parse_planner_config("[heading_bias]\nahead_scale = 0.5\n", "p.toml", c, error))
      << error.to_string();
  EXPECT_EQ(c.ahead_scale, 0.5);
  EXPECT_EQ(c.cost_scale, CostTableConfig{}.cost_scale);
  EXPECT_EQ(c.behind_half_angle_deg, CostTableConfig{}.behind_half_angle_deg);
  EXPECT_FALSE(c.unblock_if_no_path);  // off unless the file asks

  ASSERT_TRUE(parse_planner_config("[cost_table]\nunblock_if_no_path = true\n", "p.toml", c, error))
      << error.to_string();
  EXPECT_TRUE(c.unblock_if_no_path);
}

TEST(PlannerConfig, MistakesNameFileLineAndKey) {
  CostTableConfig c;
  c.cost_scale = 77.0;
  rcs::ConfigError error;
  EXPECT_FALSE(parse_planner_config("[cost_table]\ncost_scale = 40\nunknown_cost = 254\n", "p.toml",
                                    c, error));
  EXPECT_EQ(error.file, "p.toml");
  EXPECT_EQ(error.line, 3);
  EXPECT_EQ(error.key, "unknown_cost");
  EXPECT_EQ(c.cost_scale, 77.0);  // untouched on a mistake

  EXPECT_FALSE(parse_planner_config("[cost_table]\nnear_blocked_cost = 251\n", "p.toml", c, error));
  EXPECT_EQ(error.line, 2);
  EXPECT_EQ(error.key, "near_blocked_cost");

  EXPECT_FALSE(parse_planner_config("[cost_table]\nunblock_if_no_path = 1\n", "p.toml", c, error));
  EXPECT_EQ(error.line, 2);
  EXPECT_EQ(error.key, "unblock_if_no_path");

  EXPECT_FALSE(parse_planner_config("[heading_bias]\n\nahead_scale = 1.5\n", "p.toml", c, error));
  EXPECT_EQ(error.line, 3);
  EXPECT_EQ(error.key, "ahead_scale");

  EXPECT_FALSE(parse_planner_config("[heading_bias]\nradius = 3\n", "p.toml", c, error));
  EXPECT_EQ(error.line, 2);
  EXPECT_NE(error.to_string().find("p.toml:2:"), std::string::npos) << error.to_string();

  EXPECT_FALSE(parse_planner_config("[cost_table\n", "p.toml", c, error));
  EXPECT_EQ(error.line, 1);

  EXPECT_FALSE(load_planner_config("/nonexistent/planner.toml", c, error));
  EXPECT_EQ(error.line, 0);
}

}  // namespace
}  // namespace traverse::planning::cost_table
