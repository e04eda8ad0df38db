// TautPath: the BG2 planner's any-angle post-pass (paper section 5; DESIGN.md section 7; issue 30
// item 3). An 8-connected A* path can only head in multiples of 45 degrees, so toward a goal at
// 22.5 degrees it runs straight, then diagonal: 8 % longer than the line, and the follower drives
// the bend. This pulls the path taut against the same step multipliers the search used: a run of
// path cells is replaced by the straight segment between its ends only when that segment touches
// no blocked cell (nor squeezes between two that meet at a corner) and its cost, the multiplier
// integrated along it, is no more than the cost of the cells it replaces, integrated the same
// way. So a shortcut never cuts through costlier ground than the path took, and the result costs
// no more than the A* path.
//
// The search itself is untouched: `traverse plan` and the Moving AI results stay exact, and the
// vehicle's planner node applies the pass when config/planner.toml's path.taut says so. No
// state beyond a few numbers: pull() works in place on the caller's path, allocates nothing and
// throws nothing.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "planning/astar/grid_astar.hpp"

namespace traverse::planning::astar {

struct TautResult {
  std::size_t points = 0;  // cells kept (start and goal among them)
  // Both integrated the same way (TautPath::line_cost along each leg), so they compare.
  double cost_before = 0.0;
  double cost_after = 0.0;
  std::uint32_t cells_visited = 0;  // by the line checks: the pass's work
};

class TautPath {
 public:
  // After a refused shortcut, this many further path cells are still tried as the segment's end
  // before the furthest accepted one is kept: on a map of uneven costs one cell the line clips
  // (and the grid path stepped round) must not end the segment for good.
  static constexpr int kDefaultPatience = 8;

  explicit TautPath(int patience = kDefaultPatience) : patience_(std::max(0, patience)) {}

  // The cost of the straight segment from the centre of a to the centre of b: the sum over the
  // cells it crosses of (length inside the cell) x multiplier, lengths in cells. +infinity when
  // it touches a blocked cell or one outside the grid, including passing exactly through the
  // corner of one (the search's no-corner-cutting rule). One straight or diagonal step costs
  // half its length times each of its two cells.
  static double line_cost(const StepCosts& grid, GridCell a, GridCell b,
                          std::uint32_t* cells_visited = nullptr) {
    constexpr double kInf = kBlocked;
    const int nx = std::abs(b.x - a.x);
    const int ny = std::abs(b.y - a.y);
    const int sx = b.x > a.x ? 1 : -1;
    const int sy = b.y > a.y ? 1 : -1;
    // Exact crossing order in integers: with the centres at half-integers, the segment crosses
    // the k-th column edge at t = (2k + 1) / (2 nx) and the m-th row edge at (2m + 1) / (2 ny).
    // In units of 1 / (2 max(nx, 1) max(ny, 1)) both are integers, and equal only where the
    // segment passes through a cell corner.
    const std::int64_t span = 2 * std::int64_t{std::max(nx, 1)} * std::max(ny, 1);
    constexpr std::int64_t kNever = INT64_MAX;
    const std::int64_t step_x = nx > 0 ? span / nx : kNever;
    const std::int64_t step_y = ny > 0 ? span / ny : kNever;
    std::int64_t next_x = nx > 0 ? step_x / 2 : kNever;
    std::int64_t next_y = ny > 0 ? step_y / 2 : kNever;
    std::uint32_t ignored = 0;
    std::uint32_t& visited = cells_visited != nullptr ? *cells_visited : ignored;
    int x = a.x;
    int y = a.y;
    float here = factor(grid, x, y);
    ++visited;
    if (!is_passable(here))
      return kInf;
    double sum = 0.0;  // in units of 1 / span of the segment's length
    std::int64_t t = 0;
    for (int left = nx + ny; left > 0;) {
      const std::int64_t t_next = std::min(next_x, next_y);
      sum += static_cast<double>(t_next - t) * here;
      t = t_next;
      if (next_x < next_y) {
        x += sx;
        next_x += step_x;
        --left;
      } else if (next_y < next_x) {
        y += sy;
        next_y += step_y;
        --left;
      } else {
        // Through a corner: the two cells beside it are touched at a point and must be open.
        if (!is_passable(factor(grid, x + sx, y)) || !is_passable(factor(grid, x, y + sy)))
          return kInf;
        x += sx;
        y += sy;
        next_x += step_x;
        next_y += step_y;
        left -= 2;
      }
      here = factor(grid, x, y);
      ++visited;
      if (!is_passable(here))
        return kInf;
    }
    sum += static_cast<double>(span - t) * here;
    const double length = std::hypot(static_cast<double>(nx), static_cast<double>(ny));
    return sum * length / static_cast<double>(span);
  }

  // Pulls `path` (start first, consecutive cells 8-neighbours, as GridAStar::search writes it)
  // taut in place: its first `points` cells become the kept corners, start and goal included.
  // Greedy from the start: each corner is the furthest path cell whose segment from the last
  // corner is accepted (tried in order until `patience` cells after a refusal). A path of two
  // cells or fewer is kept as it is.
  TautResult pull(const StepCosts& grid, std::span<GridCell> path) const {
    TautResult result;
    result.points = path.size();
    if (path.size() < 2 || grid.factors == nullptr)
      return result;
    std::size_t kept = 1;  // path[0] stays
    GridCell corner = path[0];
    std::size_t i = 0;  // the corner's index in the input
    while (i + 1 < path.size()) {
      // The replaced cells' cost, grown one step at a time, against the segment's.
      double replaced = 0.0;
      std::size_t best = i + 1;
      double best_replaced = 0.0;
      int misses = 0;
      for (std::size_t j = i + 1; j < path.size(); ++j) {
        replaced += line_cost(grid, path[j - 1], path[j], &result.cells_visited);
        if (j == i + 1) {
          best_replaced = replaced;
          continue;  // a single step is its own segment
        }
        const double segment = line_cost(grid, corner, path[j], &result.cells_visited);
        // A hair of slack: the two sums add the same products in another order.
        if (segment <= replaced * (1.0 + 1e-12)) {
          best = j;
          best_replaced = replaced;
          misses = 0;
        } else if (++misses > patience_) {
          break;
        }
      }
      result.cost_before += best_replaced;
      result.cost_after += line_cost(grid, corner, path[best]);
      corner = path[best];
      path[kept++] = corner;  // kept <= best: an input cell not yet read is never overwritten
      i = best;
    }
    result.points = kept;
    return result;
  }

 private:
  static float factor(const StepCosts& grid, int x, int y) {
    if (x < 0 || y < 0 || x >= grid.width || y >= grid.height)
      return kBlocked;
    return grid.factors[static_cast<std::size_t>(y) * static_cast<std::size_t>(grid.width) +
                        static_cast<std::size_t>(x)];
  }

  int patience_;
};

}  // namespace traverse::planning::astar
