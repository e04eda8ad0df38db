// Goal selection: the first major turning point, or the furthest waypoint within the lookahead.
#include "planning/follower/goal_point.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace traverse::planning::follower {
namespace {

using mapping::Point2d;

std::vector<Point2d> line(Point2d from, double dx, double dy, int n) {
  std::vector<Point2d> v;
  for (int i = 0; i < n; ++i)
    v.push_back({from.x + dx * i, from.y + dy * i});
  return v;
}

TEST(GoalPoint, StraightPathStopsAtTheLookahead) {
  const auto w = line({0, 0}, 0.5, 0, 40);  // 0 .. 19.5 m
  const GoalPoint g = select_goal(w, {0.1, 0.0}, {});
  ASSERT_TRUE(g.valid);
  EXPECT_FALSE(g.turning_point);
  EXPECT_EQ(g.index, 16u);  // x = 8.0, 7.9 m from the vehicle; 8.5 is beyond 8
  EXPECT_DOUBLE_EQ(g.point.x, 8.0);
}

TEST(GoalPoint, FirstMajorTurn) {
  // East 3 m, then a 90-degree turn north: the corner is the goal.
  auto w = line({0, 0}, 0.5, 0, 7);
  for (int i = 1; i <= 6; ++i)
    w.push_back({3.0, 0.5 * i});
  const GoalPoint g = select_goal(w, {0, 0}, {});
  ASSERT_TRUE(g.valid);
  EXPECT_TRUE(g.turning_point);
  EXPECT_EQ(g.index, 6u);
  EXPECT_DOUBLE_EQ(g.point.x, 3.0);
  EXPECT_DOUBLE_EQ(g.point.y, 0.0);
}

TEST(GoalPoint, SmallTurnsAddUpToAMajorOne) {
  // Three 0.2 rad turns: 0.4 does not count, 0.6 does, at the third corner.
  std::vector<Point2d> w{{0, 0}};
  double heading = 0.0;
  for (int leg = 0; leg < 4; ++leg) {
    for (int i = 0; i < 2; ++i)
      w.push_back({w.back().x + 0.5 * std::cos(heading), w.back().y + 0.5 * std::sin(heading)});
    heading += 0.2;
  }
  GoalConfig config;
  config.min_distance_m = 0.0;  // the corners are 1, 2 and 3 m out: count them all
  const GoalPoint g = select_goal(w, {0, 0}, config);
  ASSERT_TRUE(g.turning_point);
  EXPECT_EQ(g.index, 6u);
}

TEST(GoalPoint, TurnsUnderTheNoseDoNotCount) {
  // A grid path's 45-degree jog 1 m ahead, then straight: the jog is nearer than min_distance_m,
  // so the goal is the lookahead point beyond it, not the jog's corner.
  std::vector<Point2d> w{{0, 0}, {0.5, 0}, {1.0, 0.5}};
  for (int i = 1; i <= 16; ++i)
    w.push_back({1.0 + 0.5 * i, 0.5});
  GoalConfig config;
  const GoalPoint g = select_goal(w, {0, 0}, config);
  ASSERT_TRUE(g.valid);
  EXPECT_FALSE(g.turning_point);
  EXPECT_DOUBLE_EQ(g.point.x, 7.5);  // the last waypoint within 8 m ((8, 0.5) is 8.02 m away)
  // With every turn counted (the old behaviour) the corner under the nose is the goal.
  config.min_distance_m = 0.0;
  const GoalPoint near = select_goal(w, {0, 0}, config);
  EXPECT_TRUE(near.turning_point);
  EXPECT_EQ(near.index, 1u);
  // A turn beyond min_distance_m still stops the walk (FirstMajorTurn has it at 3 m).
  config.min_distance_m = 3.5;
  auto corner = line({0, 0}, 0.5, 0, 9);  // east 4 m, then north
  for (int i = 1; i <= 6; ++i)
    corner.push_back({4.0, 0.5 * i});
  const GoalPoint far = select_goal(corner, {0, 0}, config);
  EXPECT_TRUE(far.turning_point);
  EXPECT_DOUBLE_EQ(far.point.x, 4.0);
  EXPECT_DOUBLE_EQ(far.point.y, 0.0);
}

TEST(GoalPoint, StartsFromTheNearestWaypointAndHandlesShortLists) {
  const auto w = line({0, 0}, 0.5, 0, 10);  // ends at 4.5, well inside the lookahead
  const GoalPoint g = select_goal(w, {3.0, 0.2}, {});
  EXPECT_EQ(g.index, 9u);
  EXPECT_FALSE(g.turning_point);
  EXPECT_FALSE(select_goal({}, {0, 0}, {}).valid);
  const std::vector<Point2d> one{{2, 2}};
  EXPECT_EQ(select_goal(one, {0, 0}, {}).index, 0u);
}

}  // namespace
}  // namespace traverse::planning::follower
