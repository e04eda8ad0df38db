// The follower's goal: the first major turning point of the waypoint list (paper section 5: the
// edge of the 40 m map may fall on the wrong side of an obstacle in WM1, so the first major turn
// is used instead; DESIGN.md section 7). Cycle path: no allocation.
#pragma once

#include <cstddef>
#include <span>

#include "mapping/pose_estimation/frame_transform.hpp"

namespace traverse::planning::follower {

struct GoalConfig {
  double lookahead_m = 8.0;         // never further from the vehicle than this
  double turn_threshold_rad = 0.5;  // "major": A* turns are 0.8 or 1.6 rad (paper section 5)
  // Turns nearer than this do not count: a goal point under the vehicle's nose sends it into
  // sharp arcs that overshoot, and the footprint check keeps near corners safe anyway.
  double min_distance_m = 2.5;
};

struct GoalPoint {
  bool valid = false;
  mapping::Point2d point;
  std::size_t index = 0;       // into the waypoint list
  bool turning_point = false;  // false: the furthest waypoint within the lookahead (or the last)
};

// Starts from the waypoint nearest the vehicle and walks forward, adding up the heading changes
// between successive legs; the first waypoint at which the sum exceeds the threshold is the goal.
// Before that, the walk stops at the last waypoint within the lookahead. Legs ending nearer the
// vehicle than min_distance_m only set the reference heading; their turns are not counted.
GoalPoint select_goal(std::span<const mapping::Point2d> waypoints, mapping::Point2d vehicle,
                      const GoalConfig& config);

}  // namespace traverse::planning::follower
