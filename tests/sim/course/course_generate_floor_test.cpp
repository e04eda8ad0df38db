// Every generated course has a floor (sim/runner/course_generate.hpp; issue 30, item 1): two
// seeds of each family are drawn, their worlds built and the floor found, and the time limit
// follows from it. About a second a course in release, so the seeds are few.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "sim/runner/course_generate.hpp"
#include "sim/vehicle/vehicle_params.hpp"

namespace traverse::runner {
namespace {

TEST(CourseGenerateFloor, EveryFamilyHasAFloorAndATimeLimitFromIt) {
  const sim::VehicleParams vehicle;  // the simulator's vehicle: 0.35 m body, 1.3 m/s
  for (int i = 0; i < static_cast<int>(sim::CourseFamily::kCount); ++i) {
    const auto family = static_cast<sim::CourseFamily>(i);
    for (const std::uint64_t seed : {3u, 10001u}) {
      CheckedCourse checked;
      std::string error;
      ASSERT_TRUE(generate_course_with_floor(family, seed, vehicle, checked, error)) << error;
      const sim::GeneratedCourse& g = checked.generated;
      SCOPED_TRACE(g.course.name + ": " + g.course.description);
      ASSERT_TRUE(checked.floor.found());
      EXPECT_LT(g.attempt, kGenerateAttempts);
      // No clear path is shorter than the straight line to the goal circle.
      EXPECT_GE(checked.floor.path_m, g.goal_distance_m - g.course.goal_radius_m - 0.05);
      EXPECT_NEAR(checked.floor.time_s, checked.floor.path_m / vehicle.max_wheel_speed_mps, 1e-9);
      const double limit =
          std::max(kMinTimeLimit_s, 10.0 * std::ceil(3.0 * checked.floor.time_s / 10.0));
      EXPECT_EQ(g.course.time_limit_s, limit);
      // The text says the same time limit.
      sim::Course loaded;
      rcs::ConfigError config_error;
      ASSERT_TRUE(sim::parse_course(g.text, "checked.toml", loaded, config_error));
      EXPECT_EQ(loaded.time_limit_s, limit);
    }
  }
}

TEST(CourseGenerateFloor, AVehicleTooWideForEveryGapIsRefusedWithTheReason) {
  sim::VehicleParams wide;
  wide.body_radius_m = 6.0;  // a 12 m body: wider than the path's corridor through the brush
  CheckedCourse checked;
  std::string error;
  EXPECT_FALSE(generate_course_with_floor(sim::CourseFamily::kPath, 1, wide, checked, error));
  EXPECT_NE(error.find("family path seed 1: no clear path from the start to the goal in 8 draws"),
            std::string::npos)
      << error;
}

}  // namespace
}  // namespace traverse::runner
