// The BG1 waypoint follower (paper section 5; DESIGN.md section 7): scores the preset
// trajectories on the WM1 local grid against the goal point (progress, clearance from high-cost
// cells, cost under the swept footprint, turning, speed) and returns the best as a drive command.
// The constructor builds everything; select() is a cycle path (no allocation, no exceptions).
#pragma once

#include <cstdint>

#include "firmware_like/msg/vehicle_messages.hpp"
#include "mapping/grid/grid_view.hpp"
#include "mapping/pose_estimation/frame_transform.hpp"
#include "planning/follower/goal_point.hpp"
#include "planning/follower/trajectory_set.hpp"

namespace traverse::planning::follower {

struct VehicleShape {
  double width_m = 0.8;
  double length_m = 1.0;  // the pose is at the footprint's centre
};

struct ScoringConfig {
  double progress_weight = 1.0;        // per metre closer to the goal
  double clearance_weight = 1.0;       // times (radius - clearance) / radius
  double cost_weight = 2.0;            // times the mean footprint cost / 250
  double turn_weight = 0.3;            // per rad/s of turning
  double speed_weight = 0.3;           // times speed / max speed
  double clearance_radius_m = 1.0;     // clearance beyond this costs nothing
  mapping::Cost clearance_cost = 220;  // cells at or above this count as obstacles for clearance
  bool reject_unknown = false;         // unknown under the footprint rejects an arc...
  double unknown_cost = 120.0;         // ...or is priced as this cost
  // An arc's progress is counted only up to its last pose before one whose footprint covers a
  // cell at or above this cost: it cannot get past an obstacle it runs into, so a thin line of
  // obstacle cells (a ditch's edge, a fence) is not crossed for the progress beyond it.
  // 0: off (progress to the arc's end, the obstacle only priced in the mean cost).
  mapping::Cost progress_stop_cost = 0;
};

struct SpeedConfig {
  double slow_cost_start = 60.0;  // mean footprint cost where slowing starts
  double slow_cost_full = 200.0;  // and where it reaches min_speed_factor
  double min_speed_factor = 0.3;
  // The arc's clearance (its footprint's least gap to an obstacle cell) below this slows the
  // vehicle too, linearly to min_speed_factor at no gap: near a hedge or a ditch's edge it has
  // room to turn away without sliding on (0: off; at most scoring.clearance_radius_m).
  double slow_clearance_m = 0.0;
};

// The follower node's rule on perception (planning/bg1_follower, docs/faults.md "both cameras
// lost"): with no fresh stereo pair from either eye for longer than this, WM1's map is only what
// the eyes saw before, so the vehicle slows to a stop (the drive base's deceleration limit) and
// drives on when pairs come again. 0: off.
struct PerceptionConfig {
  double max_pair_age_s = 1.0;
};

struct FollowerConfig {
  VehicleShape vehicle;
  TrajectorySetConfig normal;
  TrajectorySetConfig corridor{.curvature_count = 21,  // finer and slower
                               .max_curvature = 2.0,
                               .speed_count = 2,
                               .max_speed_mps = 0.5,
                               .horizon_s = 3.0,
                               .min_length_m = 2.0,
                               .turn_in_place_rad_s = 0.5};
  ScoringConfig scoring;
  SpeedConfig speed;
  GoalConfig goal;
  PerceptionConfig perception;
};

enum class FollowerMode : std::uint8_t { kNormal = 0, kCorridor = 1 };

struct ScoreBreakdown {
  double progress = 0.0;  // weighted terms; total = progress - clearance - cost - turning + speed
  double clearance = 0.0;
  double cost = 0.0;
  double turning = 0.0;
  double speed = 0.0;
  double total = 0.0;
  double progress_m = 0.0;   // raw values behind them
  double clearance_m = 0.0;  // smallest gap between footprint side and an obstacle (capped)
  double mean_cost = 0.0;    // over the footprint samples, unknown priced
};

struct FollowerResult {
  bool blocked = true;  // every trajectory rejected: stop
  int trajectory = -1;  // index into the active set
  double speed_mps = 0.0;
  double turn_rate_rad_s = 0.0;
  double speed_factor = 1.0;  // applied for poor traversability
  ScoreBreakdown score;
  std::uint16_t evaluated = 0;
  std::uint16_t rejected_lethal = 0;
  std::uint16_t rejected_unknown = 0;
  // Rejected / evaluated: a map full of false obstacles (tall grass) rejects most arcs.
  double rejected_fraction() const {
    return evaluated == 0 ? 0.0
                          : static_cast<double>(rejected_lethal + rejected_unknown) / evaluated;
  }
};

// The result as the DriveCommand BG0 takes: velocity mode, or a planned stop when blocked.
msg::DriveCommand to_drive_command(const FollowerResult& result, std::int64_t stamp_ns,
                                   std::uint64_t sequence);

class Follower {
 public:
  // ok() is false when either trajectory set cannot be built from `config`.
  explicit Follower(const FollowerConfig& config = {});

  bool ok() const { return ok_; }
  const FollowerConfig& config() const { return config_; }
  const TrajectorySet& trajectories(FollowerMode mode) const {
    return mode == FollowerMode::kCorridor ? corridor_ : normal_;
  }

  // Start-up: sizes the footprint samples and clearance disc for a grid's cell size (the
  // constructor prepares WM1's 0.2 m). select() uses what was prepared, whatever the grid.
  void prepare(double cell_size_m);

  // `grid` and `vehicle` in the local frame, `goal` too.
  FollowerResult select(const mapping::CostGridView& grid, const mapping::Pose2d& vehicle,
                        mapping::Point2d goal, FollowerMode mode) const;

 private:
  struct Offset {
    int dcol = 0;
    int drow = 0;
    double distance_m = 0.0;
  };
  struct Evaluation {
    bool rejected_lethal = false;
    bool rejected_unknown = false;
    ScoreBreakdown score;
  };
  Evaluation evaluate(const Trajectory& t, const mapping::CostGridView& grid,
                      const mapping::Pose2d& vehicle, mapping::Point2d goal,
                      double max_speed) const;
  double clearance_at(const mapping::CostGridView& grid, double x, double y) const;
  void build_disc(double cell_size_m);

  FollowerConfig config_;
  bool ok_ = false;
  TrajectorySet normal_;
  TrajectorySet corridor_;
  rcs::StaticVector<mapping::Point2d, kMaxFootprintSamples> footprint_;
  // Cells within the clearance search radius, nearest first; built for one cell size and rebuilt
  // (at start-up in practice) only if the grid's cell size is not the one it was built for.
  static constexpr std::size_t kMaxDisc = 1024;
  rcs::StaticVector<Offset, kMaxDisc> disc_;
};

}  // namespace traverse::planning::follower
