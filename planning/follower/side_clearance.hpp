// How close obstacles are on each side of the vehicle, from the WM1 local grid: the input of the
// NARROW_CORRIDOR behaviour (paper section 5; DESIGN.md section 7). Cycle path: no allocation.
#pragma once

#include "mapping/grid/grid_view.hpp"
#include "mapping/pose_estimation/frame_transform.hpp"
#include "planning/follower/follower.hpp"

namespace traverse::planning::follower {

struct SideClearance {
  double left_m = 0.0;   // gap between the vehicle's left side and the nearest obstacle cell
  double right_m = 0.0;  // capped at max_range_m
};

// Scans sideways from the front, middle and back of the footprint, in half-cell steps, for cells
// at or above `obstacle_cost` (unknown does not count) and keeps the smallest gap on each side.
SideClearance side_clearance(const mapping::CostGridView& grid, const mapping::Pose2d& vehicle,
                             const VehicleShape& shape, mapping::Cost obstacle_cost,
                             double max_range_m);

}  // namespace traverse::planning::follower
