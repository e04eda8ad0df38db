#include "sim/course/course_goal.hpp"

#include <cmath>

namespace traverse::sim {

planning::supervisor::MissionGoal mission_goal_of(const Course& course) {
  planning::supervisor::MissionGoal g;
  g.utm_zone = course.goal.zone;
  g.north = course.goal.north;
  g.easting_m = course.goal.easting;
  g.northing_m = course.goal.northing;
  g.tolerance_m = course.goal_radius_m;
  g.time_limit_s = course.time_limit_s;
  return g;
}

double goal_tolerance_m(const Course& course) {
  return course.goal_radius_m + 3.0 * std::hypot(course.gps.bias_m, course.gps.noise_m);
}

bool write_course_goal(const Course& course, const std::string& writer, const std::string& path,
                       std::string& error) {
  return planning::supervisor::save_goal_file(
      mission_goal_of(course), "The goal of course '" + course.name + "', written by " + writer,
      path, error);
}

}  // namespace traverse::sim
