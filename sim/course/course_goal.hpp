// A course's goal as the mission's goal file holds it (docs/supervisor.md "Goal file"): the
// lockstep runner and traverse-sim both hand the controller the course's goal this way, as an
// operator hands a robot its goal on the field.
#pragma once

#include <string>

#include "planning/mission/goal_file.hpp"
#include "sim/course/course.hpp"

namespace traverse::sim {

planning::supervisor::MissionGoal mission_goal_of(const Course& course);

// How near the goal a run must end to count as reaching it: the goal radius plus three sigma of
// the course's simulated GPS error, since the controller can only know where the goal is through
// its GPS. The lockstep runner's verdict and traverse-sim's summary both use it.
double goal_tolerance_m(const Course& course);

// Writes the course's goal to `path` (exact numbers, %.17g); false with `error` naming the file.
bool write_course_goal(const Course& course, const std::string& writer, const std::string& path,
                       std::string& error);

}  // namespace traverse::sim
