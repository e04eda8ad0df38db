// A course's floor for the run reports (issue: closed loop): the shortest path from the start to
// the goal circle that keeps the vehicle's body clear of every solid object and steep slope of
// the true world, and the time it takes at the vehicle's top speed. No controller, however much
// it has learnt, drives a course faster, so "run time / floor" says how much is left to gain and
// the suite's floor against the baseline says how low the speed-up can go (paper section 7:
// LAGR's 2x goal against its baseline).
//
// The search is the BG2 planner's own A* (planning/astar) on the true world at 0.2 m
// (coarser for worlds over 200 m), every clear cell cost 1, then the grid path pulled straight
// wherever the straight line stays clear: a path the vehicle's centre could follow, within about
// 1 % of the shortest one, except that a gap the body fits by less than a cell may be missed.
// Tall grass, mud and slopes below the lethal one count as clear at top speed, so the floor is
// optimistic there. It is the floor to the true goal circle: the supervisor judges the goal by
// GPS, so a bias can end a run a metre or two short of it. Report code: allocates (about 40 MB
// for the search).
#pragma once

#include <array>
#include <vector>

#include "planning/astar/grid_astar.hpp"
#include "sim/course/course.hpp"
#include "sim/world/world.hpp"

namespace traverse::runner {

struct CourseFloor {
  // The search's outcome: kFound, or why there is no clear path to the goal circle.
  planning::astar::PlanStatus status = planning::astar::PlanStatus::kBadGrid;
  bool found() const { return status == planning::astar::PlanStatus::kFound; }
  double path_m = 0.0;                      // from the start to the goal circle
  double time_s = 0.0;                      // path_m at top speed
  std::vector<std::array<double, 2>> path;  // course frame, start first, ends at the goal
};

// `clearance_m`: the vehicle's body radius (its centre keeps this far from every object).
CourseFloor course_floor(const sim::World& world, const sim::Course& course, double clearance_m,
                         double top_speed_mps);

}  // namespace traverse::runner
