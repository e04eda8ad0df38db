// BG2 waypoint generator (paper section 5; DESIGN.md section 7): takes the A* path and/or the
// remembered route (both global), keeps whichever costs less on the current WM2 map, resamples it
// to waypoints about 0.6 m apart and converts them to the local frame for the follower.
// generate() is a cycle path: fixed-capacity output, no allocation, no exceptions.
#pragma once

#include <cstddef>
#include <span>

#include "firmware_like/msg/capacities.hpp"
#include "firmware_like/rcs/static_vector.hpp"
#include "mapping/grid/grid_view.hpp"
#include "mapping/pose_estimation/frame_transform.hpp"
#include "planning/waypoints/path_cost.hpp"

namespace traverse::planning::waypoints {

// 512 x 0.6 m is 307 m: more than any path across the 120 m WM2 map.
constexpr std::size_t kMaxWaypoints = msg::kMaxWaypoints;

using WaypointList = rcs::StaticVector<mapping::Point2d, kMaxWaypoints>;

enum class PathSource : unsigned char { kNone = 0, kPlanner = 1, kRoute = 2 };
const char* to_string(PathSource source);

struct WaypointConfig {
  double spacing_m = 0.6;
  // The route's cost is multiplied by this before the comparison: below 1 favours the route that
  // once reached the goal over a fresh plan of about the same cost.
  double route_preference = 0.9;
  PathCostParams cost;
};

struct WaypointResult {
  PathSource source = PathSource::kNone;
  PathCost planner_cost;   // zero when no planner path was given
  PathCost route_cost;     // of the trimmed route, from the vehicle on
  bool truncated = false;  // the path was longer than kMaxWaypoints * spacing
  WaypointList global;     // the chosen path resampled, global frame
  WaypointList local;      // the same points in the local frame
};

// Points every `spacing` metres of arc length from path[0], plus the last point when it is not
// already one. False when `out` filled up before the end (it then holds the first points).
bool resample(std::span<const mapping::Point2d> path, double spacing, WaypointList& out);

class WaypointGenerator {
 public:
  explicit WaypointGenerator(const WaypointConfig& config = {}) : config_(config) {}

  // `planner_path` starts at the vehicle (A* cell centres); `route` is a remembered route to the
  // goal, joined from the vehicle to its nearest point. Either may be empty. A blocked candidate
  // (through a lethal cell) loses to one that is not; both blocked: the planner path is kept.
  // `out` is filled in place (it is large; keep one and reuse it).
  void generate(const mapping::CostGridView& grid, std::span<const mapping::Point2d> planner_path,
                std::span<const mapping::Point2d> route, mapping::Point2d vehicle_global,
                const mapping::FrameTransform& local_to_global, WaypointResult& out);

  const WaypointConfig& config() const { return config_; }

 private:
  WaypointConfig config_;
  WaypointList scratch_;  // the route joined to the vehicle
};

}  // namespace traverse::planning::waypoints
