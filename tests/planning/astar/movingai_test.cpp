// The planner against the Moving AI benchmark's published optimal lengths: every problem of
// arena and den312d within 1e-3, and the loaders' refusal of damaged files (file and line).
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "planning/astar/grid_astar.hpp"
#include "planning/astar/movingai.hpp"
#include "tests/support/temp_dir.hpp"

namespace traverse::planning::astar {
namespace {

const std::string kFixtures = std::string(TRAVERSE_SOURCE_DIR) + "/tests/fixtures/movingai/";

void run_all(const std::string& name, std::size_t expected_problems) {
  MovingAiMap map;
  std::vector<MovingAiProblem> problems;
  LoadError error;
  ASSERT_TRUE(load_movingai_map(kFixtures + name + ".map", map, error)) << error.to_string();
  ASSERT_TRUE(load_movingai_scen(kFixtures + name + ".map.scen", map, problems, error))
      << error.to_string();
  ASSERT_EQ(problems.size(), expected_problems);
  auto planner = std::make_unique<GridAStar<128, 128>>();
  std::vector<GridCell> path(GridAStar<128, 128>::kCells);
  const StepCosts costs{map.factors.data(), map.width, map.height, 1.0f};
  for (std::size_t i = 0; i < problems.size(); ++i) {
    const MovingAiProblem& p = problems[i];
    const PlanResult r = planner->search(costs, {p.start_x, p.start_y}, {p.goal_x, p.goal_y}, path);
    ASSERT_EQ(r.status, PlanStatus::kFound) << name << " problem " << i;
    EXPECT_NEAR(r.cost, p.optimal_length, 1e-3) << name << " problem " << i;
    EXPECT_EQ(path[0], (GridCell{p.start_x, p.start_y}));
    EXPECT_EQ(path[r.path_cells - 1], (GridCell{p.goal_x, p.goal_y}));
  }
}

TEST(MovingAi, ArenaEveryPublishedLength) {
  run_all("arena", 160);
}

TEST(MovingAi, Den312dEveryPublishedLength) {
  run_all("den312d", 320);  // the file ends with an empty line
}

TEST(MovingAi, MapLoaderKnowsTheFormat) {
  MovingAiMap map;
  LoadError error;
  ASSERT_TRUE(
      parse_movingai_map("type octile\nheight 2\nwidth 3\nmap\n.@G\nTO.\n", "m", map, error))
      << error.to_string();
  EXPECT_EQ(map.width, 3);
  EXPECT_EQ(map.height, 2);
  const std::vector<float> expected = {1.0f, kBlocked, 1.0f, kBlocked, kBlocked, 1.0f};
  EXPECT_EQ(map.factors, expected);
}

TEST(MovingAi, DamagedFilesNameFileAndLine) {
  MovingAiMap map;
  LoadError error;
  EXPECT_FALSE(
      parse_movingai_map("type octile\nheight 2\nwidth 3\nmap\n...\n..\n", "a.map", map, error));
  EXPECT_EQ(error.to_string(), "a.map:6: row has 2 characters, expected 3");
  EXPECT_FALSE(
      parse_movingai_map("type octile\nheight 2\nwidth 3\nmap\n...\n.x.\n", "a.map", map, error));
  EXPECT_EQ(error.to_string(), "a.map:6: unknown terrain character 'x' in column 2");
  EXPECT_FALSE(parse_movingai_map("type octile\nheight two\nwidth 3\nmap\n", "a.map", map, error));
  EXPECT_EQ(error.line, 2);
  EXPECT_FALSE(
      parse_movingai_map("type octile\nheight 3\nwidth 3\nmap\n...\n", "a.map", map, error));
  EXPECT_EQ(error.to_string(), "a.map:6: expected 3 map rows, found 1");
  EXPECT_FALSE(load_movingai_map("/nonexistent/x.map", map, error));
  EXPECT_EQ(error.to_string(),
            "/nonexistent/x.map:0: cannot open file (No such file or directory)");

  ASSERT_TRUE(
      parse_movingai_map("type octile\nheight 2\nwidth 3\nmap\n.@.\n...\n", "a.map", map, error));
  std::vector<MovingAiProblem> problems;
  EXPECT_TRUE(parse_movingai_scen("version 1\n0\ta.map\t3\t2\t0\t0\t2\t0\t2.82843\n", "s", map,
                                  problems, error))
      << error.to_string();
  ASSERT_EQ(problems.size(), 1U);
  EXPECT_DOUBLE_EQ(problems[0].optimal_length, 2.82843);
  EXPECT_FALSE(parse_movingai_scen("version 1\n0\ta.map\t3\t2\t0\t0\t2\t0\n", "s.scen", map,
                                   problems, error));
  EXPECT_EQ(error.to_string(), "s.scen:2: expected 9 tab-separated fields, found 8");
  EXPECT_FALSE(parse_movingai_scen("version 1\n0\ta.map\t3\t2\t0\t0\t1\t0\t2\n", "s.scen", map,
                                   problems, error));
  EXPECT_EQ(error.to_string(), "s.scen:2: goal is outside the map or blocked");
  EXPECT_FALSE(parse_movingai_scen("version 1\n\n0\ta.map\t4\t2\t0\t0\t2\t0\t2\n", "s.scen", map,
                                   problems, error));
  EXPECT_EQ(error.line, 3);
  EXPECT_FALSE(
      parse_movingai_scen("0\ta.map\t3\t2\t0\t0\t2\t0\t2\n", "s.scen", map, problems, error));
  EXPECT_EQ(error.to_string(), "s.scen:1: expected 'version 1'");
  // Nothing half-loaded: the earlier good result is still there.
  EXPECT_EQ(problems.size(), 1U);
}

// Found by fuzz_movingai's rules: from_chars reads "inf" and "nan", and an infinite optimal length
// passed the ">= 0" check.
TEST(MovingAi, OptimalLengthMustBeFinite) {
  MovingAiMap map;
  LoadError error;
  ASSERT_TRUE(
      parse_movingai_map("type octile\nheight 2\nwidth 3\nmap\n.@.\n...\n", "a.map", map, error));
  std::vector<MovingAiProblem> problems;
  for (const char* length : {"inf", "infinity", "-inf", "nan", "1e999"}) {
    EXPECT_FALSE(
        parse_movingai_scen(std::string("version 1\n0\ta.map\t3\t2\t0\t0\t2\t0\t") + length + "\n",
                            "s.scen", map, problems, error))
        << length;
    EXPECT_EQ(error.to_string(), "s.scen:2: optimal length must be a finite number >= 0") << length;
  }
  EXPECT_TRUE(problems.empty());
}

}  // namespace
}  // namespace traverse::planning::astar
