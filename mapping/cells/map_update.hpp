// Inserting one sensor frame into a scrolling grid of map cells and fusing it (paper section 4:
// "Sensory information is inserted into these maps and fused with existing information over
// time"; DESIGN.md section 6). Cycle path: no allocation, no exceptions; bad points are counted
// and skipped, never trusted.
#pragma once

#include <cmath>
#include <cstdint>
#include <span>

#include "mapping/cells/fusion.hpp"
#include "mapping/grid/scrolling_grid.hpp"

namespace traverse::mapping::cells {

// One cost observation at a point of the map's frame (local for WM1, UTM for WM2: double, because
// UTM eastings need more than a float's 24 bits at 0.6 m cells).
struct CostPoint {
  double x = 0.0;
  double y = 0.0;
  Cost cost = kCostUnknown;
  Source source = Source::kStereo;
  bool withdraw = false;  // takes back the source's confidence instead of voting (cells::withdraw)
};

struct HeightPoint {
  double x = 0.0;
  double y = 0.0;
  float z = 0.0f;
  bool obstacle = false;
};

struct InsertStats {
  int inserted = 0;
  int outside = 0;   // not a number, or off the map
  int rejected = 0;  // a cost that carries no evidence, or an unknown source
  CellRect touched;  // bounding box of the inserted cells: what fuse_rect must revisit

  void touch(int col, int row) {
    if (touched.empty()) {
      touched = {col, row, col + 1, row + 1};
      return;
    }
    touched.col0 = col < touched.col0 ? col : touched.col0;
    touched.row0 = row < touched.row0 ? row : touched.row0;
    touched.col1 = col + 1 > touched.col1 ? col + 1 : touched.col1;
    touched.row1 = row + 1 > touched.row1 ? row + 1 : touched.row1;
  }
};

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

template <int kSize>
using CellGrid = ScrollingGrid<MapCell, kSize>;

template <int kSize>
InsertStats insert_cost_points(CellGrid<kSize>& grid, std::span<const CostPoint> points,
                               const FusionParams& params) {
  InsertStats stats;
  for (const CostPoint& p : points) {
    int col = 0, row = 0;
    MapCell* cell = grid.world_cell_of(p.x, p.y, col, row) ? grid.cell(col, row) : nullptr;
    if (cell == nullptr) {
      ++stats.outside;
    } else if (p.withdraw ? !withdraw(*cell, p.source, params)
                          : !observe(*cell, p.source, p.cost, params)) {
      ++stats.rejected;
    } else {
      ++stats.inserted;
      stats.touch(col, row);
    }
  }
  return stats;
}

template <int kSize>
InsertStats insert_height_points(CellGrid<kSize>& grid, std::span<const HeightPoint> points,
                                 const FusionParams& params) {
  InsertStats stats;
  for (const HeightPoint& p : points) {
    int col = 0, row = 0;
    MapCell* cell = grid.world_cell_of(p.x, p.y, col, row) ? grid.cell(col, row) : nullptr;
    if (cell == nullptr) {
      ++stats.outside;
    } else if (!std::isfinite(p.z)) {
      ++stats.rejected;
    } else {
      add_height(*cell, p.z, p.obstacle, params);
      ++stats.inserted;
      stats.touch(col, row);
    }
  }
  return stats;
}

// The cells under a footprint at (x, y, yaw) lie inside this rectangle (the rotated footprint's
// bounding box, in world cells); empty when a corner is off the world.
template <int kSize>
CellRect footprint_rect(const CellGrid<kSize>& grid, const Footprint& footprint, double x, double y,
                        double yaw) {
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

// Learning by experience: every cell whose centre lies under the footprint at (x, y, yaw) gets a
// free vote from contact. Returns the number of cells voted for.
template <int kSize>
int drive_over(CellGrid<kSize>& grid, const Footprint& footprint, double x, double y, double yaw,
               const FusionParams& params) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  const double hl = 0.5 * footprint.length_m, hw = 0.5 * footprint.width_m;
  int voted = 0;
  grid.for_each_cell(footprint_rect(grid, footprint, x, y, yaw),
                     [&](int col, int row, MapCell& cell) {
                       const double dx = grid.cell_center_x(col) - x;
                       const double dy = grid.cell_center_y(row) - y;
                       const double along = c * dx + s * dy, across = -s * dx + c * dy;
                       if (std::fabs(along) <= hl && std::fabs(across) <= hw) {
                         driven_over(cell, params);
                         ++voted;
                       }
                     });
  return voted;
}

// Recomputes and stores the fused cost of every cell of `rect` inside the map.
template <int kSize>
void fuse_rect(CellGrid<kSize>& grid, CellRect rect, const FusionParams& params) {
  grid.for_each_block(rect, [&](const GridBlock<MapCell>& b) {
    for (int i = 0; i < b.rows; ++i) {
      MapCell* p = b.row(i);
      for (int j = 0; j < b.cols; ++j)
        p[j].fused = fuse_cell(p[j], params);
    }
  });
}

template <int kSize>
void fuse_grid(CellGrid<kSize>& grid, const FusionParams& params) {
  fuse_rect(grid, grid.window(), params);
}

// The projection for ScrollingGrid::write_raster.
inline Cost fused_cost(const MapCell& cell) {
  return cell.fused;
}

}  // namespace traverse::mapping::cells
