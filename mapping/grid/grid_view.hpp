// A read-only view of a north-up cost raster, the form in which map grids cross module boundaries
// (WM1's local grid to the follower, WM2's grid to the planner; DESIGN.md sections 6 and 7).
//
// Orientation, the same everywhere in Traverse: x grows east (or along the odometry frame's x
// axis), y grows north (its y axis); column c covers x in [origin_x + c*cell, origin_x +
// (c+1)*cell), row r covers y likewise, row 0 is the southern edge. Cells are stored row-major.
#pragma once

#include <cmath>
#include <cstdint>

#include "mapping/cost/cost.hpp"

namespace traverse::mapping {

struct CostGridView {
  const Cost* cells = nullptr;
  int cols = 0;
  int rows = 0;
  double cell_size_m = 1.0;
  double origin_x = 0.0;  // x of the western edge of column 0
  double origin_y = 0.0;  // y of the southern edge of row 0

  bool contains(int col, int row) const { return col >= 0 && row >= 0 && col < cols && row < rows; }
  Cost at(int col, int row) const {
    return contains(col, row) ? cells[row * cols + col] : kCostUnknown;
  }
  int col_of(double x) const { return static_cast<int>(std::floor((x - origin_x) / cell_size_m)); }
  int row_of(double y) const { return static_cast<int>(std::floor((y - origin_y) / cell_size_m)); }
  // Cost of the cell under a point; unknown outside the grid.
  Cost at_point(double x, double y) const { return at(col_of(x), row_of(y)); }
  double center_x(int col) const { return origin_x + (col + 0.5) * cell_size_m; }
  double center_y(int row) const { return origin_y + (row + 0.5) * cell_size_m; }
};

}  // namespace traverse::mapping
