// Inserting one CostCellBatch from a sensory-processing module into a WM grid, shared by WM1 and
// WM2 (paper section 4: "Sensory information is inserted into these maps and fused with existing
// information over time"; DESIGN.md section 6). The batch's points are moved into the map's frame
// by a FrameTransform (identity for WM1), converted in fixed chunks and handed to
// insert_cost_points / insert_height_points. Cycle path: no allocation, no exceptions.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "firmware_like/msg/map_messages.hpp"
#include "mapping/cells/map_update.hpp"
#include "mapping/pose_estimation/frame_transform.hpp"

namespace traverse::mapping::wm {

struct BatchStats {
  int cost_inserted = 0;
  int height_inserted = 0;
  int outside = 0;   // not a number, or off the map
  int rejected = 0;  // unknown source, or a cost carrying no evidence
  CellRect touched;
};

inline void merge_rect(CellRect& into, const CellRect& r) {
  if (r.empty())
    return;
  if (into.empty()) {
    into = r;
    return;
  }
  into.col0 = r.col0 < into.col0 ? r.col0 : into.col0;
  into.row0 = r.row0 < into.row0 ? r.row0 : into.row0;
  into.col1 = r.col1 > into.col1 ? r.col1 : into.col1;
  into.row1 = r.row1 > into.row1 ? r.row1 : into.row1;
}

// msg::CostSource and cells::Source share their order; anything else is refused.
inline bool source_of(msg::CostSource s, cells::Source& out) {
  const auto v = static_cast<std::uint8_t>(s);
  if (v >= cells::kSourceCount)
    return false;
  out = static_cast<cells::Source>(v);
  return true;
}

// Keeps, per map cell, the highest cost one batch gives it (a withdrawal only when nothing else).
// In WM2's 0.6 m cells a 0.2 m obstacle cell from SP1 would otherwise be out-voted by the ground
// cells beside it, and a wall the cameras saw would be planned through (DESIGN.md section 6: WM2 is
// the coarse map). Used for the obstacle sources only (stereo, negative obstacles, contact); colour
// and terrain costs are fused as they come. Open addressing over more than twice the batch
// capacity; no allocation.
class CellMaxMerge {
 public:
  static constexpr std::size_t kSlots = 4096;
  static_assert(kSlots >= 2 * msg::kCostCellBatchCapacity);

  void clear() {
    for (std::size_t i = 0; i < count_; ++i)
      slot_point_[used_[i]] = 0;
    count_ = 0;
  }
  // Cells are world cells (ScrollingGrid::world_cell_of), so the key never wraps with a scroll.
  void add(int col, int row, const cells::CostPoint& p) {
    const auto key = (static_cast<std::uint64_t>(static_cast<std::uint32_t>(col)) << 32) |
                     static_cast<std::uint32_t>(row);
    std::size_t slot = static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> 52) & (kSlots - 1);
    while (slot_point_[slot] != 0 && keys_[slot] != key)
      slot = (slot + 1) & (kSlots - 1);
    if (slot_point_[slot] == 0) {
      if (count_ >= points_.size())
        return;
      keys_[slot] = key;
      used_[count_] = static_cast<std::uint16_t>(slot);
      points_[count_] = p;
      slot_point_[slot] = static_cast<std::uint16_t>(++count_);
      return;
    }
    // The strongest claim on the coarse cell wins, then the higher cost: an obstacle report
    // (a border seen in one SP1 cell of a WM2 cell is not taken back by the ground seen in the
    // others), then a withdrawal (stereo's ground left out over a hole in one SP1 cell is not
    // voted back free by the ground beside it), then free ground.
    cells::CostPoint& kept = points_[slot_point_[slot] - 1];
    if (rank(p) > rank(kept) || (rank(p) == rank(kept) && p.cost > kept.cost))
      kept = p;
  }
  std::span<const cells::CostPoint> points() const { return {points_.data(), count_}; }

 private:
  static int rank(const cells::CostPoint& p) {
    return p.withdraw ? 1 : (p.cost >= kObstacleClassCost ? 2 : 0);
  }

  std::array<std::uint16_t, kSlots> slot_point_{};  // 1 + index into points_, 0 when empty
  std::array<std::uint64_t, kSlots> keys_{};
  std::array<std::uint16_t, msg::kCostCellBatchCapacity> used_{};
  std::array<cells::CostPoint, msg::kCostCellBatchCapacity> points_{};
  std::size_t count_ = 0;
};

constexpr bool is_obstacle_source(cells::Source s) {
  return s == cells::Source::kStereo || s == cells::Source::kNegativeObstacle ||
         s == cells::Source::kContact;
}

// Points per chunk: the batch is converted piecewise so the scratch stays small on the stack.
inline constexpr std::size_t kInsertChunk = 128;

// `to_map` takes a batch point into the map's frame. A count above the capacity is clamped (a
// damaged message is never read past its end) and the excess counted as rejected. With `merge`,
// an obstacle source's costs reach each cell once per batch, as the highest (CellMaxMerge).
template <int kSize, class ToMap>
BatchStats insert_batch(cells::CellGrid<kSize>& grid, const msg::CostCellBatch& batch,
                        ToMap&& to_map, Cost height_obstacle_cost,
                        const cells::FusionParams& params, CellMaxMerge* merge = nullptr) {
  BatchStats stats;
  std::size_t count = batch.count;
  if (count > msg::kCostCellBatchCapacity) {
    stats.rejected += static_cast<int>(count - msg::kCostCellBatchCapacity);
    count = msg::kCostCellBatchCapacity;
  }
  cells::Source source = cells::Source::kStereo;
  if (!source_of(batch.source, source)) {
    stats.rejected += static_cast<int>(count);
    return stats;
  }
  const bool merging = merge != nullptr && is_obstacle_source(source);
  if (merging)
    merge->clear();
  std::array<cells::CostPoint, kInsertChunk> costs;
  std::array<cells::HeightPoint, kInsertChunk> heights;
  for (std::size_t start = 0; start < count; start += kInsertChunk) {
    const std::size_t n = count - start < kInsertChunk ? count - start : kInsertChunk;
    std::size_t h = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const msg::CostCell& c = batch.cells[start + i];
      const Point2d p = to_map(Point2d{c.x_m, c.y_m});
      costs[i] = cells::CostPoint{p.x, p.y, c.cost, source, c.withdraw != 0};
      if (c.evidence > 0 && c.height_m != 0.0f) {
        const bool obstacle = c.cost >= height_obstacle_cost && c.cost != kCostUnknown;
        heights[h++] = cells::HeightPoint{p.x, p.y, c.height_m, obstacle};
      }
    }
    cells::InsertStats ci;
    if (merging) {
      for (std::size_t i = 0; i < n; ++i) {
        int col = 0, row = 0;
        if (costs[i].cost == kCostUnknown)
          ++ci.rejected;  // carries no evidence
        else if (!grid.world_cell_of(costs[i].x, costs[i].y, col, row))
          ++ci.outside;
        else
          merge->add(col, row, costs[i]);
      }
    } else {
      ci = cells::insert_cost_points(grid, std::span<const cells::CostPoint>(costs.data(), n),
                                     params);
    }
    const cells::InsertStats hi = cells::insert_height_points(
        grid, std::span<const cells::HeightPoint>(heights.data(), h), params);
    stats.cost_inserted += ci.inserted;
    stats.height_inserted += hi.inserted;
    stats.outside += ci.outside;
    stats.rejected += ci.rejected + hi.rejected;
    merge_rect(stats.touched, ci.touched);
    merge_rect(stats.touched, hi.touched);
  }
  if (merging) {
    const cells::InsertStats ci = cells::insert_cost_points(grid, merge->points(), params);
    stats.cost_inserted += ci.inserted;
    stats.outside += ci.outside;
    stats.rejected += ci.rejected;
    merge_rect(stats.touched, ci.touched);
  }
  return stats;
}

// The cells drive_over votes for lie inside cells::footprint_rect (mapping/cells/map_update.hpp).
using cells::footprint_rect;

// Recomputes the fused cost of every cell of `rect`; true when any of them changed.
template <int kSize>
bool fuse_changed(cells::CellGrid<kSize>& grid, CellRect rect, const cells::FusionParams& params) {
  bool changed = false;
  grid.for_each_block(rect, [&](const GridBlock<cells::MapCell>& b) {
    for (int i = 0; i < b.rows; ++i) {
      cells::MapCell* p = b.row(i);
      for (int j = 0; j < b.cols; ++j) {
        const Cost fused = cells::fuse_cell(p[j], params);
        changed = changed || fused != p[j].fused;
        p[j].fused = fused;
      }
    }
  });
  return changed;
}

}  // namespace traverse::mapping::wm
