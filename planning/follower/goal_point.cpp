#include "planning/follower/goal_point.hpp"

#include <cmath>

namespace traverse::planning::follower {

GoalPoint select_goal(std::span<const mapping::Point2d> waypoints, mapping::Point2d vehicle,
                      const GoalConfig& config) {
  GoalPoint goal;
  if (waypoints.empty())
    return goal;
  std::size_t start = 0;
  double best = 1e300;
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    const double d = std::hypot(waypoints[i].x - vehicle.x, waypoints[i].y - vehicle.y);
    if (d < best) {
      best = d;
      start = i;
    }
  }
  goal.valid = true;
  goal.index = start;
  goal.point = waypoints[start];
  double accumulated = 0.0;
  bool have_heading = false;
  double previous_heading = 0.0;
  for (std::size_t i = start + 1; i < waypoints.size(); ++i) {
    const mapping::Point2d a = waypoints[i - 1];
    const mapping::Point2d b = waypoints[i];
    const double distance = std::hypot(b.x - vehicle.x, b.y - vehicle.y);
    if (distance > config.lookahead_m)
      break;
    if (a.x == b.x && a.y == b.y)
      continue;
    const double heading = std::atan2(b.y - a.y, b.x - a.x);
    if (have_heading && distance >= config.min_distance_m) {
      accumulated += std::remainder(heading - previous_heading, 2.0 * M_PI);
      if (std::abs(accumulated) > config.turn_threshold_rad) {
        goal.turning_point = true;  // the turn happens at a, the start of this leg
        return goal;
      }
    }
    have_heading = true;
    previous_heading = heading;
    goal.index = i;
    goal.point = b;
  }
  return goal;
}

}  // namespace traverse::planning::follower
