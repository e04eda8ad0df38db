// The course's goal as the controller is handed it, and how near a run must end to have reached
// it (sim/course/course_goal.hpp): the one rule the lockstep runner and traverse-sim both judge by.
#include "sim/course/course_goal.hpp"

#include <gtest/gtest.h>

namespace traverse::sim {
namespace {

TEST(CourseGoal, ToleranceIsTheRadiusPlusThreeSigmaOfTheGpsError) {
  Course course;
  course.goal_radius_m = 2.0;
  course.gps.bias_m = 1.0;
  course.gps.noise_m = 0.3;
  // sigma = hypot(1.0, 0.3) = 1.0440307 m: the controller's goal may be that far off the truth.
  EXPECT_NEAR(goal_tolerance_m(course), 2.0 + 3.0 * 1.0440307, 1e-6);
  course.gps.bias_m = 0.0;
  course.gps.noise_m = 0.0;
  EXPECT_DOUBLE_EQ(goal_tolerance_m(course), 2.0);  // a perfect GPS: the radius alone
}

TEST(CourseGoal, TheMissionGoalIsTheCoursesGoal) {
  Course course;
  course.goal.zone = 17;
  course.goal.north = true;
  course.goal.easting = 500123.25;
  course.goal.northing = 4412345.5;
  course.goal_radius_m = 2.5;
  course.time_limit_s = 240.0;
  const planning::supervisor::MissionGoal g = mission_goal_of(course);
  EXPECT_EQ(g.utm_zone, 17);
  EXPECT_TRUE(g.north);
  EXPECT_DOUBLE_EQ(g.easting_m, 500123.25);
  EXPECT_DOUBLE_EQ(g.northing_m, 4412345.5);
  EXPECT_DOUBLE_EQ(g.tolerance_m, 2.5);
  EXPECT_DOUBLE_EQ(g.time_limit_s, 240.0);
}

}  // namespace
}  // namespace traverse::sim
