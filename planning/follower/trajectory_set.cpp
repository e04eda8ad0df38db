#include "planning/follower/trajectory_set.hpp"

#include <algorithm>
#include <cmath>

namespace traverse::planning::follower {

namespace {

Trajectory make_arc(double speed, double curvature, const TrajectorySetConfig& c) {
  Trajectory t;
  t.speed_mps = speed;
  t.curvature = curvature;
  t.turn_rate_rad_s = speed * curvature;
  double length = std::max(speed * c.horizon_s, c.min_length_m);
  // No more than a half turn: beyond that an arc only comes back on itself.
  if (std::abs(curvature) > 1e-9)
    length = std::min(length, M_PI / std::abs(curvature));
  t.length_m = length;
  for (std::size_t k = 0; k < kPosesPerTrajectory; ++k) {
    const double s = length * static_cast<double>(k) / (kPosesPerTrajectory - 1);
    const double heading = curvature * s;
    mapping::Pose2d& p = t.poses[k];
    if (std::abs(curvature) > 1e-9) {
      p.x = std::sin(heading) / curvature;
      p.y = (1.0 - std::cos(heading)) / curvature;
    } else {
      p.x = s;
      p.y = 0.0;
    }
    p.yaw = heading;
  }
  return t;
}

Trajectory make_turn_in_place(double turn_rate, const TrajectorySetConfig& c) {
  Trajectory t;
  t.turn_rate_rad_s = turn_rate;
  // The turn is checked over at most a quarter turn: enough to see the corners sweep.
  const double total = std::clamp(turn_rate * c.horizon_s, -M_PI / 2.0, M_PI / 2.0);
  for (std::size_t k = 0; k < kPosesPerTrajectory; ++k)
    t.poses[k].yaw = total * static_cast<double>(k) / (kPosesPerTrajectory - 1);
  return t;
}

}  // namespace

std::size_t trajectory_count(const TrajectorySetConfig& config) {
  if (config.curvature_count < 1 || config.speed_count < 1)
    return 0;
  return static_cast<std::size_t>(config.curvature_count) *
             static_cast<std::size_t>(config.speed_count) +
         (config.turn_in_place_rad_s > 0.0 ? 2u : 0u);
}

bool build_trajectories(const TrajectorySetConfig& config, TrajectorySet& out) {
  out.clear();
  const std::size_t n = trajectory_count(config);
  if (n == 0 || n > kMaxTrajectories || config.curvature_count % 2 == 0 ||
      !(config.max_speed_mps > 0.0) || !(config.horizon_s > 0.0) || !(config.min_length_m > 0.0) ||
      !(config.max_curvature >= 0.0)) {
    return false;
  }
  const int half = config.curvature_count / 2;
  for (int si = 1; si <= config.speed_count; ++si) {
    const double speed = config.max_speed_mps * si / config.speed_count;
    for (int ci = -half; ci <= half; ++ci) {
      // Quadratic spacing: fine near straight ahead, where small steering changes matter.
      const double f = half == 0 ? 0.0 : static_cast<double>(ci) / half;
      const double curvature = config.max_curvature * f * std::abs(f);
      out.push_back(make_arc(speed, curvature, config));
    }
  }
  if (config.turn_in_place_rad_s > 0.0) {
    out.push_back(make_turn_in_place(config.turn_in_place_rad_s, config));
    out.push_back(make_turn_in_place(-config.turn_in_place_rad_s, config));
  }
  return true;
}

}  // namespace traverse::planning::follower
