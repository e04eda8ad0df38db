// TautPath: the BG2 planner's any-angle post-pass (paper section 5; DESIGN.md section 7; issue 30
// item 3). An 8-connected A* path can only head in multiples of 45 degrees, so toward a goal at
// 22.5 degrees it runs straight, then diagonal: 8 % longer than the line, and the follower drives
// the bend. This pulls the path taut against the same step multipliers the search used: a run of
// path cells is replaced by the straight segment between its ends only when that segment keeps
// half a cell from every blocked cell (as the grid path's steps do) and its cost, the multiplier
// integrated along it, is no more than the cost of the cells it replaces, integrated the same
// way; then a corner is dropped wherever the segment past it costs no more than its two legs. So
// a shortcut never cuts through costlier ground than the path took, and the result costs no more
// than the A* path.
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
  // (and the grid path stepped round) must not end the segment for good. 64 cells (38 m of WM2):
  // on the 22.5 degree field, with 8 and no drop_corners() 70 % of the plans kept a corner, with
  // 64 and drop_corners() 30 %. The work per corner is bounded by (cells accepted + patience) x
  // segment length.
  static constexpr int kDefaultPatience = 64;

  // `drop` false leaves every corner of the greedy pass (for comparison).
  explicit TautPath(int patience = kDefaultPatience, bool drop = true)
      : patience_(std::max(0, patience)), drop_(drop) {}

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

  // True when the straight segment between the centres of a and b keeps at least half a cell
  // from every blocked cell, as a grid path does (a step between centres passes a blocked
  // neighbour half a cell away). A shortcut that merely misses a blocked cell could graze its
  // corner: on the smoke course a run started 3 s late then bumped a tree. Worked on the dual
  // grid whose squares have the cell centres as corners: a square is near a blocked cell when
  // one of its four corner cells is blocked, and the segment may not pass through the inside of
  // such a square (nor run along the edge between two of them). Cells off the grid count as
  // open here: line_cost() already keeps the segment on it.
  static bool clear_of_blocked(const StepCosts& grid, GridCell a, GridCell b,
                               std::uint32_t* cells_visited = nullptr) {
    std::uint32_t ignored = 0;
    std::uint32_t& visited = cells_visited != nullptr ? *cells_visited : ignored;
    const int nx = std::abs(b.x - a.x);
    const int ny = std::abs(b.y - a.y);
    const int sx = b.x > a.x ? 1 : -1;
    const int sy = b.y > a.y ? 1 : -1;
    if (nx == 0 && ny == 0)
      return true;
    if (nx == 0 || ny == 0) {
      // Along a dual edge: refused only where the squares on both sides are near a blocked cell.
      for (int k = 0; k < nx + ny; ++k) {
        visited += 2;
        if (nx > 0) {
          const int i = sx > 0 ? a.x + k : a.x - k - 1;
          if (near_blocked(grid, i, a.y - 1) && near_blocked(grid, i, a.y))
            return false;
        } else {
          const int j = sy > 0 ? a.y + k : a.y - k - 1;
          if (near_blocked(grid, a.x - 1, j) && near_blocked(grid, a.x, j))
            return false;
        }
      }
      return true;
    }
    // From one dual corner to another: the squares crossed, in the same integer order as
    // line_cost (units of 1 / (nx ny)); through a dual corner the segment only touches the two
    // squares beside it, as a diagonal grid step does.
    const std::int64_t span = std::int64_t{nx} * ny;
    std::int64_t next_x = ny;
    std::int64_t next_y = nx;
    int i = sx > 0 ? a.x : a.x - 1;
    int j = sy > 0 ? a.y : a.y - 1;
    for (;;) {
      ++visited;
      if (near_blocked(grid, i, j))
        return false;
      const std::int64_t t = std::min(next_x, next_y);
      if (t >= span)
        return true;
      if (next_x == t) {
        i += sx;
        next_x += ny;
      }
      if (next_y == t) {
        j += sy;
        next_y += nx;
      }
    }
  }

  // Pulls `path` (start first, consecutive cells 8-neighbours, as GridAStar::search writes it)
  // taut in place: its first `points` cells become the kept corners, start and goal included.
  // First greedy from the start: each corner is the furthest path cell whose segment from the
  // last corner is accepted (tried in order until `patience` cells after a refusal). Those
  // corners lie on the grid path, which on open ground bends away from the line (straight, then
  // diagonal), so a refusal (a costlier cell the line clips) leaves the corner off to that side.
  // Then drop_corners(). A path of two cells or fewer is kept as it is.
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
        const double segment = clear_of_blocked(grid, corner, path[j], &result.cells_visited)
                                   ? line_cost(grid, corner, path[j], &result.cells_visited)
                                   : kBlocked;
        if (accepted(segment, replaced)) {
          best = j;
          best_replaced = replaced;
          misses = 0;
        } else if (++misses > patience_) {
          break;
        }
      }
      result.cost_before += best_replaced;
      corner = path[best];
      path[kept++] = corner;  // kept <= best: an input cell not yet read is never overwritten
      i = best;
    }
    result.points = drop_ ? drop_corners(grid, path.first(kept), result.cells_visited) : kept;
    for (std::size_t k = 1; k < result.points; ++k)
      result.cost_after += line_cost(grid, path[k - 1], path[k]);
    return result;
  }

  // Drops inner corners of a polyline of cell centres in place (start and goal stay): a corner
  // goes when the segment past it costs no more than its two legs. The greedy pass leaves such
  // corners where it gave up on a run of refusals (`patience`) before the line cleared again.
  // Sweeps until nothing changes, at most kMaxSweeps; returns the corners left.
  static std::size_t drop_corners(const StepCosts& grid, std::span<GridCell> corners,
                                  std::uint32_t& cells_visited) {
    std::size_t n = corners.size();
    bool changed = true;
    for (int sweep = 0; changed && sweep < kMaxSweeps && n > 2; ++sweep) {
      changed = false;
      for (std::size_t k = 1; k + 1 < n;) {
        const double legs = line_cost(grid, corners[k - 1], corners[k], &cells_visited) +
                            line_cost(grid, corners[k], corners[k + 1], &cells_visited);
        if (!clear_of_blocked(grid, corners[k - 1], corners[k + 1], &cells_visited) ||
            !accepted(line_cost(grid, corners[k - 1], corners[k + 1], &cells_visited), legs)) {
          ++k;
          continue;
        }
        for (std::size_t m = k; m + 1 < n; ++m)
          corners[m] = corners[m + 1];
        --n;
        changed = true;  // and the next corner is now at k
      }
    }
    return n;
  }

  static constexpr int kMaxSweeps = 8;

 private:
  // A hair of slack: equal costs summed in another order must still count as equal.
  static bool accepted(double segment, double replaced) {
    return segment <= replaced * (1.0 + 1e-12);
  }

  // The dual square with corners at the centres of cells (i, j) and (i + 1, j + 1).
  static bool near_blocked(const StepCosts& grid, int i, int j) {
    for (int y = j; y <= j + 1; ++y) {
      for (int x = i; x <= i + 1; ++x) {
        if (x >= 0 && y >= 0 && x < grid.width && y < grid.height &&
            !is_passable(factor(grid, x, y)))
          return true;
      }
    }
    return false;
  }

  static float factor(const StepCosts& grid, int x, int y) {
    if (x < 0 || y < 0 || x >= grid.width || y >= grid.height)
      return kBlocked;
    return grid.factors[static_cast<std::size_t>(y) * static_cast<std::size_t>(grid.width) +
                        static_cast<std::size_t>(x)];
  }

  int patience_;
  bool drop_;
};

}  // namespace traverse::planning::astar
