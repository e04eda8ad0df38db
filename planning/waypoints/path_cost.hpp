// The price of driving along a polyline on a cost grid, used by the BG2 waypoint generator to
// choose between the A* path and the remembered route (paper section 5; DESIGN.md section 7).
// Cycle path: no allocation, no exceptions.
#pragma once

#include <span>

#include "mapping/grid/grid_view.hpp"
#include "mapping/pose_estimation/frame_transform.hpp"

namespace traverse::planning::waypoints {

struct PathCostParams {
  double length_weight = 1.0;   // price per metre of free ground, so shorter wins among equals
  double unknown_cost = 100.0;  // cell value charged for unknown cells (and cells off the grid)
  double step_fraction = 0.5;   // samples every step_fraction * cell size along the line
};

struct PathCost {
  double cost = 0.0;  // integral of (length_weight + cell cost) ds
  double length_m = 0.0;
  int lethal_samples = 0;  // > 0: the line crosses a lethal cell
  int unknown_samples = 0;
  bool blocked() const { return lethal_samples > 0; }
};

// Each segment is cut into equal pieces no longer than the step; a piece is priced at the cell
// under its midpoint. An empty or one-point line costs nothing.
PathCost path_cost(const mapping::CostGridView& grid, std::span<const mapping::Point2d> path,
                   const PathCostParams& params);

// Distance from `p` to the nearest point of the polyline (a single point when it has one; a
// large value when it is empty).
double distance_to_polyline(mapping::Point2d p, std::span<const mapping::Point2d> path);

}  // namespace traverse::planning::waypoints
