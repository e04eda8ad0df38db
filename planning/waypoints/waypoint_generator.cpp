#include "planning/waypoints/waypoint_generator.hpp"

#include <algorithm>
#include <cmath>

namespace traverse::planning::waypoints {

const char* to_string(PathSource source) {
  switch (source) {
    case PathSource::kNone:
      return "none";
    case PathSource::kPlanner:
      return "planner";
    case PathSource::kRoute:
      return "route";
  }
  return "?";
}

bool resample(std::span<const mapping::Point2d> path, double spacing, WaypointList& out) {
  out.clear();
  if (path.empty())
    return true;
  if (!out.push_back(path[0]))
    return false;
  double next = spacing;  // arc length of the next point to emit
  double travelled = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const mapping::Point2d a = path[i - 1];
    const mapping::Point2d b = path[i];
    const double length = std::hypot(b.x - a.x, b.y - a.y);
    // The tolerance keeps 0.6 + 0.6 + ... rounding from skipping a point that lies on a vertex.
    while (length > 0.0 && next <= travelled + length + 1e-9) {
      const double t = std::min(1.0, (next - travelled) / length);
      if (!out.push_back({a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)}))
        return false;
      next += spacing;
    }
    travelled += length;
  }
  const mapping::Point2d last = path.back();
  const mapping::Point2d have = out.back();
  if (std::hypot(last.x - have.x, last.y - have.y) > 1e-6)
    return out.push_back(last);
  return true;
}

void WaypointGenerator::generate(const mapping::CostGridView& grid,
                                 std::span<const mapping::Point2d> planner_path,
                                 std::span<const mapping::Point2d> route,
                                 mapping::Point2d vehicle_global,
                                 const mapping::FrameTransform& local_to_global,
                                 WaypointResult& out) {
  out.source = PathSource::kNone;
  out.planner_cost = {};
  out.route_cost = {};
  out.truncated = false;
  out.global.clear();
  out.local.clear();

  // The route from its point nearest the vehicle on, with the vehicle in front.
  scratch_.clear();
  if (!route.empty()) {
    std::size_t nearest = 0;
    double best = 1e300;
    for (std::size_t i = 0; i < route.size(); ++i) {
      const double d = std::hypot(route[i].x - vehicle_global.x, route[i].y - vehicle_global.y);
      if (d < best) {
        best = d;
        nearest = i;
      }
    }
    scratch_.push_back(vehicle_global);
    for (std::size_t i = nearest; i < route.size() && !scratch_.full(); ++i)
      scratch_.push_back(route[i]);
  }
  const std::span<const mapping::Point2d> joined(scratch_.data(), scratch_.size());

  const bool have_planner = planner_path.size() >= 2;
  const bool have_route = joined.size() >= 2;
  if (have_planner)
    out.planner_cost = path_cost(grid, planner_path, config_.cost);
  if (have_route)
    out.route_cost = path_cost(grid, joined, config_.cost);

  if (have_planner && have_route) {
    if (out.planner_cost.blocked() != out.route_cost.blocked()) {
      out.source = out.route_cost.blocked() ? PathSource::kPlanner : PathSource::kRoute;
    } else if (out.planner_cost.blocked()) {
      out.source = PathSource::kPlanner;
    } else {
      out.source = out.route_cost.cost * config_.route_preference <= out.planner_cost.cost
                       ? PathSource::kRoute
                       : PathSource::kPlanner;
    }
  } else if (have_planner) {
    out.source = PathSource::kPlanner;
  } else if (have_route) {
    out.source = PathSource::kRoute;
  } else {
    return;
  }

  out.truncated = !resample(out.source == PathSource::kRoute ? joined : planner_path,
                            config_.spacing_m, out.global);
  for (const mapping::Point2d& g : out.global)
    out.local.push_back(local_to_global.to_local(g));
}

}  // namespace traverse::planning::waypoints
