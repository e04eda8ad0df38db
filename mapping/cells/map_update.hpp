// Inserting one sensor frame into a scrolling grid of map cells and fusing it (paper section 4:
// "Sensory information is inserted into these maps and fused with existing information over
// time"; DESIGN.md section 6). Cycle path: no allocation, no exceptions; bad points are counted
// and skipped, never trusted.
#pragma once

#include <cmath>
#include <cstdint>
#include <span>

#include "mapping/cells/fusion.hpp"
#include "mapping/grid/footprint.hpp"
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

using mapping::Footprint;
using mapping::FootprintGate;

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

using mapping::footprint_rect;

// Learning by experience: every cell whose centre lies under the footprint at (x, y, yaw) gets a
// free vote from contact. Returns the number of cells voted for.
template <int kSize>
int drive_over(CellGrid<kSize>& grid, const Footprint& footprint, double x, double y, double yaw,
               const FusionParams& params) {
  return for_each_cell_under(grid, footprint, x, y, yaw,
                             [&](int, int, MapCell& cell) { driven_over(cell, params); });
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
