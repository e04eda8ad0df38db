#include "planning/follower/side_clearance.hpp"

#include <algorithm>
#include <cmath>

namespace traverse::planning::follower {

namespace {

double scan(const mapping::CostGridView& grid, double x, double y, double nx, double ny,
            double half_width, mapping::Cost obstacle_cost, double max_range_m) {
  const double step = grid.cell_size_m * 0.5;
  for (double d = 0.0; d <= max_range_m; d += step) {
    const mapping::Cost c = grid.at_point(x + nx * (half_width + d), y + ny * (half_width + d));
    if (c >= obstacle_cost && c != mapping::kCostUnknown)
      return d;
  }
  return max_range_m;
}

}  // namespace

SideClearance side_clearance(const mapping::CostGridView& grid, const mapping::Pose2d& vehicle,
                             const VehicleShape& shape, mapping::Cost obstacle_cost,
                             double max_range_m) {
  SideClearance out{max_range_m, max_range_m};
  if (!(grid.cell_size_m > 0.0))
    return out;
  const double c = std::cos(vehicle.yaw), s = std::sin(vehicle.yaw);
  const double half_width = shape.width_m * 0.5;
  for (const double along : {-0.5, 0.0, 0.5}) {
    const double x = vehicle.x + c * along * shape.length_m;
    const double y = vehicle.y + s * along * shape.length_m;
    // Left is the heading turned +90 degrees.
    out.left_m =
        std::min(out.left_m, scan(grid, x, y, -s, c, half_width, obstacle_cost, max_range_m));
    out.right_m =
        std::min(out.right_m, scan(grid, x, y, s, -c, half_width, obstacle_cost, max_range_m));
  }
  return out;
}

}  // namespace traverse::planning::follower
