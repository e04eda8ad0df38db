// Global pose in UTM (the frame WM2, the planner and the remembered maps use; paper section 4,
// DESIGN.md sections 1 and 6): an extended Kalman filter on x (easting), y (northing) and yaw,
// predicted with the local pose's increments and corrected by GPS fixes. GPS is noisy but does not
// drift; odometry is smooth but drifts, so each covers the other's weakness. It keeps the
// FrameTransform local -> global up to date. Cycle path: no allocation, no exceptions.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "mapping/pose_estimation/frame_transform.hpp"
#include "mapping/pose_estimation/local_pose_estimator.hpp"
#include "mapping/pose_estimation/utm.hpp"

namespace traverse::mapping {

struct GlobalPoseConfig {
  int utm_zone = 0;          // 1..60 fixes the zone (the course origin's); 0 takes the first fix's
  bool north = true;         // the hemisphere of a fixed zone
  double gps_sigma_m = 1.5;  // horizontal standard deviation when a fix does not state one
  // Chi-square gates on the innovation's squared Mahalanobis distance (99.9 %: 2 and 1 degrees of
  // freedom).
  double position_gate_chi2 = 13.82;
  double course_gate_chi2 = 10.83;
  // After this many consecutive rejected fixes the filter, not GPS, is taken to be wrong, and the
  // position is reset to the next fix (a long slip, a kidnapped robot).
  int max_consecutive_rejections = 25;
  // Odometry noise as random walks: variance grows with the distance travelled, the angle turned
  // and the time (so a standing vehicle's uncertainty still grows slowly). Standard deviations
  // after 1 m, 1 rad, 1 s.
  double odom_xy_noise_per_sqrt_m = 0.05;
  double odom_yaw_noise_per_sqrt_m = 0.01;
  double odom_yaw_noise_per_sqrt_rad = 0.02;
  double xy_noise_per_sqrt_s = 0.01;
  double yaw_noise_per_sqrt_s = 0.001;
  // Heading from GPS: course over ground is used above this speed, with a standard deviation of
  // course_noise_rad_mps / speed.
  double heading_min_speed_mps = 0.5;
  double course_noise_rad_mps = 0.1;
  // A magnetometer heading (one sigma) starts tracking before the vehicle has moved; once
  // tracking, GPS course and odometry are trusted over it (motors disturb a compass).
  double compass_sigma_rad = 0.15;
  // Without a usable course, heading comes from the direction of travel between two fixes this
  // far apart (compared with the same stretch in the local frame).
  double heading_init_distance_m = 5.0;
};

struct GpsFix {
  double lat_deg = 0.0;
  double lon_deg = 0.0;
  double sigma_m = 0.0;  // horizontal standard deviation; 0 or less: the configured gps_sigma_m
  bool has_velocity = false;
  double speed_mps = 0.0;
  double course_deg = 0.0;  // clockwise from true north
};

enum class GlobalState : std::uint8_t {
  kNoFix,         // nothing yet: the global pose is unknown
  kPositionOnly,  // position from GPS, heading not yet observed (the vehicle has not moved)
  kTracking,      // position and heading
};

enum class GpsOutcome : std::uint8_t {
  kAccepted,
  kRejectedGate,  // an outlier: the innovation failed the chi-square gate
  kInitialising,  // used to initialise position or heading
  kReset,         // too many rejections in a row: position reset to this fix
  kBadFix,        // not convertible to UTM (out of range, not finite): ignored
};

struct GpsResult {
  GpsOutcome outcome = GpsOutcome::kBadFix;
  UtmError utm_error = UtmError::kNone;
  double mahalanobis_sq = 0.0;  // of the position innovation, when gated
};

struct GlobalPose {
  Pose2d pose;  // easting, northing, yaw counter-clockwise from east
  double sigma_xy_m = 0.0;
  double sigma_yaw_rad = 0.0;
  GlobalState state = GlobalState::kNoFix;
  int utm_zone = 0;
  bool north = true;
  std::uint32_t fixes_accepted = 0;
  std::uint32_t fixes_rejected = 0;
  double seconds_since_fix = 0.0;  // since the last accepted fix
};

class GlobalPoseEstimator {
 public:
  using State = Eigen::Vector3d;
  using Covariance = Eigen::Matrix3d;

  explicit GlobalPoseEstimator(const GlobalPoseConfig& config);

  // Back to kNoFix (counters kept).
  void reset() noexcept;
  // Odometry increment: the local pose now, and the time since the previous call.
  PoseInputError predict(const Pose2d& local, double dt_s) noexcept;
  // A fix taken at the time of the last predict.
  GpsResult update_gps(const GpsFix& fix) noexcept;
  // A magnetometer heading (yaw counter-clockwise from grid east): with a position but no
  // heading yet, tracking starts from it. True when it was used.
  bool update_compass(double yaw) noexcept;

  GlobalPose pose() const noexcept;
  // global = transform(local); valid (utm_zone != 0) once tracking.
  const FrameTransform& local_to_global() const noexcept { return transform_; }
  const State& state() const noexcept { return x_; }
  const Covariance& covariance() const noexcept { return p_; }

 private:
  void start_position(const UtmPoint& p, double sigma) noexcept;
  void start_tracking(const UtmPoint& p, double sigma, double yaw, double sigma_yaw) noexcept;
  bool update_course(double yaw, double sigma_yaw) noexcept;
  void update_transform() noexcept;

  GlobalPoseConfig config_;
  GlobalState state_ = GlobalState::kNoFix;
  State x_ = State::Zero();
  Covariance p_ = Covariance::Identity();
  int zone_ = 0;
  bool north_ = true;
  Pose2d local_;  // the latest local pose
  bool have_local_ = false;
  bool moving_forward_ = true;  // over the last increment, for the course update
  Point2d anchor_fix_;          // kPositionOnly: the fix heading is measured from
  Point2d anchor_local_;
  FrameTransform transform_;
  std::uint32_t accepted_ = 0;
  std::uint32_t rejected_ = 0;
  int consecutive_rejections_ = 0;
  double seconds_since_fix_ = 0.0;
};

}  // namespace traverse::mapping
