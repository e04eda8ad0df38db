// The course floor (sim/runner/course_floor.hpp) on flat worlds whose shortest clear
// path follows from geometry by hand: open ground, a fence to go round, a goal walled off.
#include "sim/runner/course_floor.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "sim/world/world_builder.hpp"

namespace traverse::runner {
namespace {

constexpr double kClearance = 0.35;
constexpr double kTopSpeed = 1.3;

// Flat 40 m x 20 m, start (-15, 0), goal (15, 0) with a 2 m radius.
sim::Course flat_course() {
  sim::Course course;
  course.world.x_min = -20.0;
  course.world.y_min = -10.0;
  course.world.width = 40.0;
  course.world.depth = 20.0;
  course.world.cell = 0.1;
  course.world.seed = 3;
  course.world.roughness_m = 0.0;
  course.world.hill_amplitude_m = 0.0;
  course.start_x = -15.0;
  course.goal_x = 15.0;
  course.goal_radius_m = 2.0;
  return course;
}

sim::Feature fence(double x0, double y0, double x1, double y1) {
  sim::Feature f;
  f.kind = sim::FeatureKind::kFence;
  f.x0 = x0;
  f.y0 = y0;
  f.x1 = x1;
  f.y1 = y1;
  f.height = 1.0;
  return f;
}

CourseFloor floor_of(const sim::Course& course) {
  sim::World world;
  sim::build_world(course.world, world);
  return course_floor(world, course, kClearance, kTopSpeed);
}

TEST(CourseFloor, OpenGroundIsTheStraightLineToTheGoalCircle) {
  const CourseFloor floor = floor_of(flat_course());
  ASSERT_TRUE(floor.found());
  // 30 m between start and goal, the last 2 m inside the goal circle.
  EXPECT_NEAR(floor.path_m, 28.0, 0.01);
  EXPECT_NEAR(floor.time_s, 28.0 / kTopSpeed, 0.01);
  ASSERT_EQ(floor.path.size(), 2u);  // pulled straight: start and the point on the circle
  EXPECT_NEAR(floor.path.back()[0], 13.0, 0.01);
}

TEST(CourseFloor, AFenceIsPassedRoundItsEndWithTheBodyClear) {
  sim::Course course = flat_course();
  course.world.features.push_back(fence(0.0, -5.0, 0.0, 10.0));  // to the north edge
  const CourseFloor floor = floor_of(course);
  ASSERT_TRUE(floor.found());
  // Round the south end: the centre passes at least the clearance below (0, -5), so the path is
  // at least 2 * hypot(15, 5.35) - 2 = 29.85 m; the grid and its pulling add little.
  EXPECT_GT(floor.path_m, 29.84);
  EXPECT_LT(floor.path_m, 29.85 * 1.01);
  double y_at_fence = 0.0;  // where the path crosses the fence's line
  for (std::size_t i = 0; i + 1 < floor.path.size(); ++i)
    if (floor.path[i][0] <= 0.0 && floor.path[i + 1][0] >= 0.0) {
      const double t = -floor.path[i][0] / (floor.path[i + 1][0] - floor.path[i][0]);
      y_at_fence = floor.path[i][1] + t * (floor.path[i + 1][1] - floor.path[i][1]);
    }
  EXPECT_LT(y_at_fence, -5.0 - kClearance + 0.01);
}

sim::Feature bush(double x, double y, double radius) {
  sim::Feature f;
  f.kind = sim::FeatureKind::kBush;
  f.x = x;
  f.y = y;
  f.radius = radius;
  f.height = 1.5;
  return f;
}

TEST(CourseFloor, WhatStandsInTheGoalCircleOrTouchesTheStartDoesNotBlockIt) {
  sim::Course course = flat_course();
  // A bush on the goal: the run ends on entering the circle, 1.4 m before the bush.
  course.world.features.push_back(bush(15.0, 0.0, 0.6));
  // A bush just behind the start, closer to it than the body's clearance, not on the way.
  course.world.features.push_back(bush(-15.5, 0.0, 0.2));
  const CourseFloor floor = floor_of(course);
  ASSERT_TRUE(floor.found()) << planning::astar::to_string(floor.status);
  EXPECT_NEAR(floor.path_m, 28.0, 0.05);
}

TEST(CourseFloor, AGoalWalledOffHasNoFloor) {
  sim::Course course = flat_course();
  for (const auto& side : {fence(10.0, -5.0, 10.0, 5.0), fence(10.0, 5.0, 19.5, 5.0),
                           fence(10.0, -5.0, 19.5, -5.0), fence(19.5, -5.0, 19.5, 5.0)})
    course.world.features.push_back(side);
  const CourseFloor floor = floor_of(course);
  EXPECT_FALSE(floor.found());
  EXPECT_EQ(floor.status, planning::astar::PlanStatus::kUnreachable);
  EXPECT_EQ(floor.time_s, 0.0);
}

}  // namespace
}  // namespace traverse::runner
