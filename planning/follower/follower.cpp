#include "planning/follower/follower.hpp"

#include <algorithm>
#include <cmath>

namespace traverse::planning::follower {

msg::DriveCommand to_drive_command(const FollowerResult& result, std::int64_t stamp_ns,
                                   std::uint64_t sequence) {
  msg::DriveCommand cmd;
  cmd.stamp_ns = stamp_ns;
  cmd.sequence = sequence;
  if (result.blocked) {
    cmd.mode = msg::DriveMode::kStop;
    return cmd;
  }
  cmd.mode = msg::DriveMode::kVelocity;
  cmd.speed_mps = result.speed_mps;
  cmd.turn_rate_rad_s = result.turn_rate_rad_s;
  return cmd;
}

Follower::Follower(const FollowerConfig& config) : config_(config) {
  ok_ = build_trajectories(config_.normal, normal_) &&
        build_trajectories(config_.corridor, corridor_) && config_.vehicle.width_m > 0.0 &&
        config_.vehicle.length_m > 0.0;
  prepare(0.2);  // WM1's cell size (DESIGN.md section 1)
}

void Follower::prepare(double cell_size_m) {
  if (!(cell_size_m > 0.0))
    return;
  // Footprint samples no further apart than half a cell, edges included, so no cell the
  // footprint covers can slip between them.
  footprint_.clear();
  const double step = cell_size_m * 0.5;
  int nl = static_cast<int>(std::ceil(config_.vehicle.length_m / step)) + 1;
  int nw = static_cast<int>(std::ceil(config_.vehicle.width_m / step)) + 1;
  while (static_cast<std::size_t>(nl * nw) > kMaxFootprintSamples) {
    nl = std::max(2, nl - 1);  // a huge vehicle on a fine grid: thin out rather than fail
    nw = std::max(2, nw - 1);
  }
  for (int i = 0; i < nl; ++i) {
    for (int j = 0; j < nw; ++j) {
      footprint_.push_back({config_.vehicle.length_m * (static_cast<double>(i) / (nl - 1) - 0.5),
                            config_.vehicle.width_m * (static_cast<double>(j) / (nw - 1) - 0.5)});
    }
  }
  build_disc(cell_size_m);
}

void Follower::build_disc(double cell_size_m) {
  disc_.clear();
  const double reach = config_.scoring.clearance_radius_m + config_.vehicle.width_m * 0.5;
  int r = static_cast<int>(std::ceil(reach / cell_size_m));
  // A coarse grid's whole square fits; a fine one searches a smaller radius rather than fail.
  while (static_cast<std::size_t>((2 * r + 1) * (2 * r + 1)) > kMaxDisc && r > 1)
    --r;
  for (int dr = -r; dr <= r; ++dr) {
    for (int dc = -r; dc <= r; ++dc) {
      const double d = std::hypot(dc, dr) * cell_size_m;
      if (d <= reach)
        disc_.push_back({dc, dr, d});
    }
  }
  std::sort(disc_.begin(), disc_.end(),
            [](const Offset& a, const Offset& b) { return a.distance_m < b.distance_m; });
}

// Distance from (x, y) to the nearest obstacle cell centre; 1e9 when none is within reach.
double Follower::clearance_at(const mapping::CostGridView& grid, double x, double y) const {
  const int col = grid.col_of(x);
  const int row = grid.row_of(y);
  for (const Offset& o : disc_) {
    const int c = col + o.dcol, r = row + o.drow;
    if (!grid.contains(c, r))
      continue;  // off the map is unknown, not an obstacle
    const mapping::Cost cost = grid.at(c, r);
    if (cost >= config_.scoring.clearance_cost && cost != mapping::kCostUnknown)
      return o.distance_m;
  }
  return 1e9;
}

Follower::Evaluation Follower::evaluate(const Trajectory& t, const mapping::CostGridView& grid,
                                        const mapping::Pose2d& vehicle, mapping::Point2d goal,
                                        double max_speed) const {
  Evaluation e;
  const ScoringConfig& sc = config_.scoring;
  const double cv = std::cos(vehicle.yaw), sv = std::sin(vehicle.yaw);
  const double half_width = config_.vehicle.width_m * 0.5;
  double cost_sum = 0.0;
  int samples = 0;
  double min_clearance = 1e300;
  double end_x = vehicle.x, end_y = vehicle.y;
  bool stopped = false;  // this pose or an earlier one met a cell at or above progress_stop_cost
  // Pose 0 is where the vehicle already is: a lethal mark under it (a bumper hit) must not
  // block every way out.
  for (std::size_t k = 1; k < kPosesPerTrajectory; ++k) {
    const mapping::Pose2d& p = t.poses[k];
    const double px = vehicle.x + cv * p.x - sv * p.y;
    const double py = vehicle.y + sv * p.x + cv * p.y;
    const double yaw = vehicle.yaw + p.yaw;
    const double c = std::cos(yaw), s = std::sin(yaw);
    for (const mapping::Point2d& f : footprint_) {
      const mapping::Cost cell = grid.at_point(px + c * f.x - s * f.y, py + s * f.x + c * f.y);
      if (cell == mapping::kCostLethal) {
        e.rejected_lethal = true;
        return e;
      }
      if (sc.progress_stop_cost > 0 && cell >= sc.progress_stop_cost &&
          mapping::is_traversable(cell))
        stopped = true;
      if (cell == mapping::kCostUnknown || !mapping::is_traversable(cell)) {
        if (sc.reject_unknown) {
          e.rejected_unknown = true;
          return e;
        }
        cost_sum += sc.unknown_cost;
      } else {
        cost_sum += cell;
      }
      ++samples;
    }
    min_clearance = std::min(min_clearance, clearance_at(grid, px, py) - half_width);
    if (!stopped) {
      end_x = px;
      end_y = py;
    }
  }
  ScoreBreakdown& b = e.score;
  b.progress_m = std::hypot(goal.x - vehicle.x, goal.y - vehicle.y) -
                 std::hypot(goal.x - end_x, goal.y - end_y);
  b.clearance_m = std::clamp(min_clearance, 0.0, sc.clearance_radius_m);
  b.mean_cost = samples > 0 ? cost_sum / samples : 0.0;
  b.progress = sc.progress_weight * b.progress_m;
  b.clearance = sc.clearance_radius_m > 0.0
                    ? sc.clearance_weight * std::max(0.0, sc.clearance_radius_m - b.clearance_m) /
                          sc.clearance_radius_m
                    : 0.0;
  b.cost = sc.cost_weight * b.mean_cost / mapping::kCostMaxTraversable;
  b.turning = sc.turn_weight * std::abs(t.turn_rate_rad_s);
  b.speed = max_speed > 0.0 ? sc.speed_weight * t.speed_mps / max_speed : 0.0;
  b.total = b.progress - b.clearance - b.cost - b.turning + b.speed;
  return e;
}

FollowerResult Follower::select(const mapping::CostGridView& grid, const mapping::Pose2d& vehicle,
                                mapping::Point2d goal, FollowerMode mode) const {
  FollowerResult result;
  const TrajectorySet& set = trajectories(mode);
  const double max_speed = mode == FollowerMode::kCorridor ? config_.corridor.max_speed_mps
                                                           : config_.normal.max_speed_mps;
  double best = -1e300;
  for (std::size_t i = 0; i < set.size(); ++i) {
    const Evaluation e = evaluate(set[i], grid, vehicle, goal, max_speed);
    ++result.evaluated;
    if (e.rejected_lethal) {
      ++result.rejected_lethal;
      continue;
    }
    if (e.rejected_unknown) {
      ++result.rejected_unknown;
      continue;
    }
    if (e.score.total > best) {
      best = e.score.total;
      result.trajectory = static_cast<int>(i);
      result.score = e.score;
    }
  }
  if (result.trajectory < 0)
    return result;  // blocked: speed 0
  const Trajectory& t = set[static_cast<std::size_t>(result.trajectory)];
  const SpeedConfig& sp = config_.speed;
  // 0 (full speed) .. 1 (min_speed_factor) of each reason to slow; the stronger one counts.
  double slow = 0.0;
  if (result.score.mean_cost > sp.slow_cost_start) {
    const double span = std::max(1e-9, sp.slow_cost_full - sp.slow_cost_start);
    slow = std::min(1.0, (result.score.mean_cost - sp.slow_cost_start) / span);
  }
  if (result.score.clearance_m < sp.slow_clearance_m)
    slow = std::max(slow, 1.0 - result.score.clearance_m / sp.slow_clearance_m);
  const double factor = 1.0 - slow * (1.0 - sp.min_speed_factor);
  result.blocked = false;
  result.speed_factor = factor;
  // Both scaled, so the vehicle still follows the arc it scored.
  result.speed_mps = t.speed_mps * factor;
  result.turn_rate_rad_s = t.turn_rate_rad_s * factor;
  return result;
}

}  // namespace traverse::planning::follower
