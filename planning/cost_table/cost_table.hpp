// The planner's cost table (paper section 5; DESIGN.md section 7): WM2's enumerated terrain grid
// (0..250 traversable, unknown, lethal; mapping/cost/cost.hpp) becomes per-cell step multipliers
// for GridAStar by a 256-entry lookup (optionally raising cells next to blocked ones, so plans
// keep off one-cell gaps), then a heading bias in a window around the vehicle lowers
// the cells ahead of it and raises those behind it, so the plan keeps the current direction
// instead of flipping between two nearly equal paths. build() runs every plan: no allocation.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "mapping/cost/cost.hpp"
#include "mapping/grid/grid_view.hpp"

namespace traverse::planning::cost_table {

struct CostTableConfig {
  double cost_scale = 50.0;          // multiplier = 1 + cost / cost_scale (250 -> 6x free)
  mapping::Cost unknown_cost = 100;  // unknown cells are planned as this cost (0..250)
  // Traversable costs at or above this are blocked like lethal ones: without it a wall the
  // cameras saw costs only 6x free to cross, cheaper than any detour (251: nothing extra blocked).
  int blocked_cost = mapping::kCostMaxTraversable + 1;
  // A passable cell next to a blocked one (8-neighbourhood) is planned as at least this cost: a
  // plan through a one-cell gap squeezes the vehicle (0.7 m wide) past both sides, and keeps a
  // cell away from walls where it can (0: off).
  mapping::Cost near_blocked_cost = 0;
  // When no path avoids every blocked cell, the planner plans once more with only lethal cells
  // (bumper hits) blocked, so that the vehicle tries the cheapest seen obstacle instead of
  // stopping for good: a false wall (stereo on white lime reads drops) can close the last metres
  // to the goal (planning/bg2_planner/planner_node.hpp). The follower and the bumper still guard.
  bool unblock_if_no_path = false;
  // The planner node pulls each A* path taut against the step multipliers it was planned on
  // (planning/astar/taut_path.hpp): straight segments wherever they cost no more than the grid
  // path they replace, so a goal at 22.5 degrees is driven straight, not straight-then-diagonal.
  // Off by default so that every search (and `traverse plan`) stays the plain grid problem.
  bool taut_path = false;
  int bias_radius_cells = 8;            // the window around the vehicle (0 turns the bias off)
  double ahead_half_angle_deg = 30.0;   // cone around the heading that is made cheaper
  double ahead_scale = 0.8;             // multiplier scale inside that cone (0 < s <= 1)
  double behind_half_angle_deg = 60.0;  // cone around the opposite direction made dearer
  double behind_scale = 1.5;            // multiplier scale inside it (>= 1)
};

// Where the vehicle is on the grid: column and row (grid_view.hpp orientation: x east, y north)
// and its heading, radians counter-clockwise from +x.
struct VehicleCell {
  int col = 0;
  int row = 0;
  double heading_rad = 0.0;
};

enum class BuildStatus : std::uint8_t { kOk, kBadGrid, kOutputTooSmall };

class CostTable {
 public:
  // The config must have passed the loader's checks (or be the defaults).
  explicit CostTable(const CostTableConfig& config);

  // Unbiased multiplier of one cost value; kBlocked (planning/astar/grid_astar.hpp) for lethal
  // and for the undefined values 251..253, which no layer may produce and are never trusted.
  float multiplier(mapping::Cost c) const { return table_[c]; }
  // No passable cell of a built grid has a smaller multiplier: GridAStar's heuristic scale.
  float min_factor() const { return min_factor_; }
  // The dearest traversable step (cost 250 as if nothing were blocked): what the planner charges
  // for leaving the vehicle's own cell when that cell is blocked (a bumper hit marks it lethal,
  // and with blocked_cost below 251 cost 250 itself is blocked, so multiplier(250) cannot serve).
  float escape_factor() const { return escape_factor_; }

  // Fills `out` (row-major, grid.cols x grid.rows) with multipliers, near-blocked cells raised,
  // without a bias.
  BuildStatus build(const mapping::CostGridView& grid, std::span<float> out) const;
  // The same, then the heading bias around `vehicle` (the vehicle's own cell is not changed; the
  // window is clipped at the grid edges, and the vehicle may be outside the grid).
  BuildStatus build(const mapping::CostGridView& grid, const VehicleCell& vehicle,
                    std::span<float> out) const;

 private:
  void raise_near_blocked(const mapping::CostGridView& grid, std::span<float> out) const;

  std::array<float, 256> table_{};
  float min_factor_ = 1.0f;
  float escape_factor_ = 1.0f;
  float near_blocked_factor_ = 0.0f;  // 0: off
  int radius_ = 0;
  float ahead_scale_ = 1.0f;
  float behind_scale_ = 1.0f;
  double cos_ahead_ = 1.0;    // a cell is ahead when cos(angle to heading) >= this
  double cos_behind_ = -1.0;  // behind when cos(angle to heading) <= this
};

}  // namespace traverse::planning::cost_table
