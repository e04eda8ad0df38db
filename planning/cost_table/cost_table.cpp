#include "planning/cost_table/cost_table.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "planning/astar/grid_astar.hpp"

namespace traverse::planning::cost_table {

namespace {

constexpr double kEdge = 1e-9;

double radians(double deg) {
  return deg * std::numbers::pi / 180.0;
}

}  // namespace

CostTable::CostTable(const CostTableConfig& config)
    : radius_(config.bias_radius_cells),
      ahead_scale_(static_cast<float>(config.ahead_scale)),
      behind_scale_(static_cast<float>(config.behind_scale)),
      cos_ahead_(std::cos(radians(config.ahead_half_angle_deg))),
      cos_behind_(-std::cos(radians(config.behind_half_angle_deg))) {
  for (int v = 0; v < 256; ++v) {
    float f = astar::kBlocked;
    if (v <= mapping::kCostMaxTraversable && v < config.blocked_cost)
      f = static_cast<float>(1.0 + v / config.cost_scale);
    else if (v == mapping::kCostUnknown)
      f = static_cast<float>(1.0 + config.unknown_cost / config.cost_scale);
    table_[static_cast<std::size_t>(v)] = f;
  }
  // Cost 0 is the cheapest entry; only the ahead cone can go below it.
  min_factor_ = table_[0] * std::min(1.0f, ahead_scale_);
  escape_factor_ = static_cast<float>(1.0 + mapping::kCostMaxTraversable / config.cost_scale);
  if (config.near_blocked_cost > 0)
    near_blocked_factor_ = static_cast<float>(1.0 + config.near_blocked_cost / config.cost_scale);
}

BuildStatus CostTable::build(const mapping::CostGridView& grid, std::span<float> out) const {
  if (grid.cells == nullptr || grid.cols <= 0 || grid.rows <= 0)
    return BuildStatus::kBadGrid;
  const std::size_t n = static_cast<std::size_t>(grid.cols) * static_cast<std::size_t>(grid.rows);
  if (out.size() < n)
    return BuildStatus::kOutputTooSmall;
  for (std::size_t i = 0; i < n; ++i)
    out[i] = table_[grid.cells[i]];
  if (near_blocked_factor_ > 0.0f)
    raise_near_blocked(grid, out);
  return BuildStatus::kOk;
}

void CostTable::raise_near_blocked(const mapping::CostGridView& grid, std::span<float> out) const {
  // From each blocked cell to its passable neighbours: raised cells stay passable, so they never
  // spread the raise further.
  const auto at = [&](int col, int row) -> float& {
    return out[static_cast<std::size_t>(row) * static_cast<std::size_t>(grid.cols) +
               static_cast<std::size_t>(col)];
  };
  for (int row = 0; row < grid.rows; ++row) {
    for (int col = 0; col < grid.cols; ++col) {
      if (astar::is_passable(at(col, row)))
        continue;
      for (int dr = -1; dr <= 1; ++dr) {
        for (int dc = -1; dc <= 1; ++dc) {
          if (!grid.contains(col + dc, row + dr))
            continue;
          float& f = at(col + dc, row + dr);
          if (astar::is_passable(f))
            f = std::max(f, near_blocked_factor_);
        }
      }
    }
  }
}

BuildStatus CostTable::build(const mapping::CostGridView& grid, const VehicleCell& vehicle,
                             std::span<float> out) const {
  const BuildStatus status = build(grid, out);
  if (status != BuildStatus::kOk || radius_ <= 0)
    return status;
  const double hx = std::cos(vehicle.heading_rad);
  const double hy = std::sin(vehicle.heading_rad);
  const int r2 = radius_ * radius_;
  const int row0 = std::max(0, vehicle.row - radius_);
  const int row1 = std::min(grid.rows - 1, vehicle.row + radius_);
  const int col0 = std::max(0, vehicle.col - radius_);
  const int col1 = std::min(grid.cols - 1, vehicle.col + radius_);
  for (int row = row0; row <= row1; ++row) {
    const int dr = row - vehicle.row;
    for (int col = col0; col <= col1; ++col) {
      const int dc = col - vehicle.col;
      const int d2 = dc * dc + dr * dr;
      if (d2 == 0 || d2 > r2)
        continue;
      float& f = out[static_cast<std::size_t>(row) * static_cast<std::size_t>(grid.cols) +
                     static_cast<std::size_t>(col)];
      if (!astar::is_passable(f))
        continue;
      // Cosine of the angle between the heading and the direction to the cell; the cone edges
      // are inclusive whatever the rounding (at 45 degrees diagonal cells lie exactly on them).
      const double c = (dc * hx + dr * hy) / std::sqrt(static_cast<double>(d2));
      if (c >= cos_ahead_ - kEdge)
        f *= ahead_scale_;
      else if (c <= cos_behind_ + kEdge)
        f *= behind_scale_;
    }
  }
  return status;
}

}  // namespace traverse::planning::cost_table
