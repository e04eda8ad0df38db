// The preset trajectories: counts, speeds and curvatures as configured, and arc poses that match
// the circle geometry worked by hand.
#include "planning/follower/trajectory_set.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace traverse::planning::follower {
namespace {

TEST(TrajectorySet, CountsSpeedsAndCurvatures) {
  TrajectorySetConfig c;  // 15 curvatures x 3 speeds + 2 turns
  TrajectorySet set;
  ASSERT_TRUE(build_trajectories(c, set));
  ASSERT_EQ(set.size(), 47u);
  EXPECT_DOUBLE_EQ(set[0].speed_mps, 0.4);
  EXPECT_DOUBLE_EQ(set[0].curvature, -2.0);
  EXPECT_DOUBLE_EQ(set[7].curvature, 0.0);
  // Quadratic spacing: 2 x (1/7)^2, 2 x (2/7)^2, ...
  EXPECT_NEAR(set[8].curvature, 2.0 / 49.0, 1e-15);
  EXPECT_NEAR(set[9].curvature, 8.0 / 49.0, 1e-15);
  EXPECT_NEAR(set[6].curvature, -2.0 / 49.0, 1e-15);
  EXPECT_DOUBLE_EQ(set[44].speed_mps, 1.2);
  EXPECT_DOUBLE_EQ(set[44].curvature, 2.0);
  EXPECT_DOUBLE_EQ(set[44].turn_rate_rad_s, 2.4);
  EXPECT_DOUBLE_EQ(set[45].speed_mps, 0.0);
  EXPECT_DOUBLE_EQ(set[45].turn_rate_rad_s, 0.8);
  EXPECT_DOUBLE_EQ(set[46].turn_rate_rad_s, -0.8);
}

TEST(TrajectorySet, ArcGeometry) {
  TrajectorySetConfig c;
  TrajectorySet set;
  ASSERT_TRUE(build_trajectories(c, set));
  // Straight at 1.2 m/s: 1.2 x 2.5 = 3 m long, poses evenly along x.
  const Trajectory& straight = set[37];
  ASSERT_DOUBLE_EQ(straight.curvature, 0.0);
  EXPECT_DOUBLE_EQ(straight.length_m, 3.0);
  EXPECT_NEAR(straight.poses[kPosesPerTrajectory - 1].x, 3.0, 1e-12);
  EXPECT_NEAR(straight.poses[5].x, 1.0, 1e-12);
  // Curvature 2 at 0.4 m/s: the 2 m minimum is capped at a half turn (pi/2 m), ending at (0, 1),
  // the far side of a 0.5 m circle.
  const Trajectory& left = set[14];
  ASSERT_DOUBLE_EQ(left.curvature, 2.0);
  EXPECT_NEAR(left.length_m, M_PI / 2.0, 1e-12);
  const mapping::Pose2d end = left.poses[kPosesPerTrajectory - 1];
  EXPECT_NEAR(end.x, 0.0, 1e-12);
  EXPECT_NEAR(end.y, 1.0, 1e-12);
  EXPECT_NEAR(end.yaw, M_PI, 1e-12);
  // Curvature 18/49 at 0.4 m/s: min length 2 m; end at (sin(2k) / k, (1 - cos(2k)) / k).
  const Trajectory& gentle = set[10];
  const double k = 18.0 / 49.0;
  ASSERT_NEAR(gentle.curvature, k, 1e-15);
  EXPECT_DOUBLE_EQ(gentle.length_m, 2.0);
  EXPECT_NEAR(gentle.poses[kPosesPerTrajectory - 1].x, std::sin(2 * k) / k, 1e-12);
  EXPECT_NEAR(gentle.poses[kPosesPerTrajectory - 1].y, (1.0 - std::cos(2 * k)) / k, 1e-12);
  EXPECT_NEAR(gentle.poses[kPosesPerTrajectory - 1].yaw, 2 * k, 1e-12);
}

TEST(TrajectorySet, RefusesBadConfigs) {
  TrajectorySet set;
  TrajectorySetConfig c;
  c.curvature_count = 10;  // even: no straight ahead
  EXPECT_FALSE(build_trajectories(c, set));
  c.curvature_count = 47;
  c.speed_count = 3;  // 141 + 2 > kMaxTrajectories
  EXPECT_FALSE(build_trajectories(c, set));
  EXPECT_TRUE(set.empty());
  c.curvature_count = 1;
  c.speed_count = 1;
  c.turn_in_place_rad_s = 0.0;
  ASSERT_TRUE(build_trajectories(c, set));
  EXPECT_EQ(set.size(), 1u);
}

}  // namespace
}  // namespace traverse::planning::follower
