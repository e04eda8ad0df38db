// The BG1 follower's preset trajectories (paper section 5: "searches a preset list of possible
// paths"; DESIGN.md section 7): constant-curvature arcs at several speeds plus turns in place,
// generated once at start-up into fixed storage and sampled as poses in the vehicle frame
// (x forward, y left, at the vehicle's centre).
#pragma once

#include <array>
#include <cstddef>

#include "firmware_like/msg/capacities.hpp"
#include "firmware_like/rcs/static_vector.hpp"
#include "mapping/pose_estimation/frame_transform.hpp"

namespace traverse::planning::follower {

// Pool sizes, from the one place they are kept (DESIGN.md section 3).
constexpr std::size_t kMaxTrajectories = msg::kMaxTrajectories;  // per set: normal and corridor
constexpr std::size_t kPosesPerTrajectory = msg::kPosesPerTrajectory;
constexpr std::size_t kMaxFootprintSamples = msg::kMaxFootprintSamples;

struct TrajectorySetConfig {
  int curvature_count = 15;    // odd, over [-max, max], quadratically: max * (i/half) * |i/half|
  double max_curvature = 2.0;  // 1/m (0.5 m turning radius)
  int speed_count = 3;         // speeds max/n, 2max/n, ..., max
  double max_speed_mps = 1.2;
  double horizon_s = 2.5;     // how far ahead an arc is checked, in time at its speed...
  double min_length_m = 2.0;  // ...but never shorter than this, so slow arcs still look ahead
  double turn_in_place_rad_s = 0.8;  // two extra trajectories, left and right; 0: none
};

struct Trajectory {
  double speed_mps = 0.0;
  double turn_rate_rad_s = 0.0;
  double curvature = 0.0;  // 1/m; 0 for turns in place
  double length_m = 0.0;
  std::array<mapping::Pose2d, kPosesPerTrajectory> poses{};  // poses[0] is the start (0, 0, 0)
};

using TrajectorySet = rcs::StaticVector<Trajectory, kMaxTrajectories>;

// How many trajectories `config` makes; build() refuses more than kMaxTrajectories.
std::size_t trajectory_count(const TrajectorySetConfig& config);

// False (and `out` empty) when the config is out of range or makes too many trajectories.
bool build_trajectories(const TrajectorySetConfig& config, TrajectorySet& out);

}  // namespace traverse::planning::follower
