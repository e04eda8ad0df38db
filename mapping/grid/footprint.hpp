// The vehicle's footprint on a scrolling grid (paper sections 3.2 and 4: cells the vehicle drives
// over are learned traversable; DESIGN.md section 6): which cells lie under the rotated body at a
// pose, and a gate that lets a vehicle standing still vote only once. Shared by the WM nodes'
// contact votes and SP2's terrain experience. Header-only; no allocation.
#pragma once

#include <cmath>

#include "mapping/grid/scrolling_grid.hpp"

namespace traverse::mapping {

// The vehicle's body on the ground, centred on its pose.
struct Footprint {
  double length_m = 0.9;
  double width_m = 0.7;
  // The footprint votes again only once the vehicle has moved this far (0: every cycle).
  double min_travel_m = 0.0;
};

// Learning by experience needs the ground to have carried the vehicle: one standing still
// (pressed against a wall, waiting) votes once, not every cycle, or in WM2's 0.6 m cells its
// footprint wears away the obstacle it is touching and the next run's remembered wall has a gap.
class FootprintGate {
 public:
  bool should_vote(double x, double y, const Footprint& footprint) {
    if (voted_ && std::hypot(x - x_, y - y_) < footprint.min_travel_m)
      return false;
    voted_ = true;
    x_ = x;
    y_ = y;
    return true;
  }

 private:
  bool voted_ = false;
  double x_ = 0.0;
  double y_ = 0.0;
};

// The cells under a footprint at (x, y, yaw) lie inside this rectangle (the rotated footprint's
// bounding box, in world cells); empty when a corner is off the world.
template <class Cell, int kSize>
CellRect footprint_rect(const ScrollingGrid<Cell, kSize>& grid, const Footprint& footprint,
                        double x, double y, double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  const double hl = 0.5 * footprint.length_m, hw = 0.5 * footprint.width_m;
  const double ex = std::fabs(c) * hl + std::fabs(s) * hw;
  const double ey = std::fabs(s) * hl + std::fabs(c) * hw;
  int col0 = 0, row0 = 0, col1 = 0, row1 = 0;
  if (!grid.world_cell_of(x - ex, y - ey, col0, row0) ||
      !grid.world_cell_of(x + ex, y + ey, col1, row1)) {
    return {};
  }
  return {col0, row0, col1 + 1, row1 + 1};
}

// fn(col, row, Cell&) for every cell of the map whose centre lies under the footprint at
// (x, y, yaw); returns how many there were.
template <class Cell, int kSize, class Fn>
int for_each_cell_under(ScrollingGrid<Cell, kSize>& grid, const Footprint& footprint, double x,
                        double y, double yaw, Fn&& fn) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  const double hl = 0.5 * footprint.length_m, hw = 0.5 * footprint.width_m;
  int under = 0;
  grid.for_each_cell(footprint_rect(grid, footprint, x, y, yaw), [&](int col, int row, Cell& cell) {
    const double dx = grid.cell_center_x(col) - x;
    const double dy = grid.cell_center_y(row) - y;
    const double along = c * dx + s * dy, across = -s * dx + c * dy;
    if (std::fabs(along) <= hl && std::fabs(across) <= hw) {
      fn(col, row, cell);
      ++under;
    }
  });
  return under;
}

}  // namespace traverse::mapping
