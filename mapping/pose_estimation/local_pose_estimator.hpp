// Local pose (the odometry frame WM1 lives in, paper section 4; DESIGN.md sections 1 and 6): an
// extended Kalman filter on wheel encoders and the IMU gyro, run at the 50 Hz POSE rate. It drifts
// but is smooth. Slip (wheels turning faster than the ground moves) is detected by comparing the
// encoders with the gyro and an accelerometer-integrated speed; while slipping, yaw comes from the
// gyro and the encoders are trusted much less, and (bound_slip_speed) the ground speed is held
// between 0 and the wheels'. A pitch is kept from the gyro and the gravity vector; with
// gravity_compensation it takes g sin(pitch) out of the accelerometer. Cycle path: no allocation,
// no exceptions.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "mapping/pose_estimation/frame_transform.hpp"

namespace traverse::mapping {

struct SlipConfig {
  double yaw_rate_threshold_rad_s = 0.15;  // |encoder yaw rate - gyro| above this is slip
  double speed_threshold_mps = 0.25;       // |encoder speed - accelerometer speed| above this too
  int detect_cycles = 3;                   // consecutive slipping cycles before the flag is raised
  int clear_cycles = 10;                   // consecutive clean cycles before it is lowered
  // Slip flagged this many cycles in a row ends by trusting the encoders again: the integrated
  // accelerometer carries gravity on slopes and its bias, so over seconds it runs away and would
  // keep the flag up for ever (a real slip on mud lasts a few seconds).
  int max_slip_cycles = 300;
  double encoder_noise_inflation = 100.0;  // encoder standard deviations times this while slipping
};

struct LocalPoseConfig {
  double wheel_track_m = 0.5;
  double ticks_per_metre = 2000.0;
  double max_dt_s = 0.2;  // a longer gap between cycles is an input error, not a prediction
  // Process noise: white acceleration and yaw acceleration (standard deviations).
  double accel_noise_mps2 = 1.0;
  double yaw_accel_noise_rad_s2 = 2.0;
  // Measurement noise (standard deviations).
  double encoder_speed_noise_mps = 0.02;
  double encoder_yaw_rate_noise_rad_s = 0.05;
  double gyro_yaw_rate_noise_rad_s = 0.01;
  double accel_speed_noise_mps = 0.05;  // accelerometer speed, used only while slipping
  // The accelerometer speed follows the filter's speed with this time constant when not
  // slipping, so the accelerometer's bias cannot accumulate.
  double accel_speed_time_constant_s = 2.0;
  // Pitch, to take gravity (g sin pitch) out of the forward accelerometer: the gyro's pitch rate
  // integrated, pulled with this time constant towards the pitch the accelerometer's gravity
  // vector gives (only while the wheels are clean, when the filter knows the acceleration).
  // The bound is on as shipped (stalled against a hedge, the integrated accelerometer bias moved
  // the pose backwards); gravity compensation is off (the closed-loop suite did worse with it;
  // docs/pose.md). Judge either over seeds (`traverse run --seeds`).
  bool gravity_compensation = false;  // take g sin(pitch) out of the forward accelerometer
  bool bound_slip_speed = true;       // while slipping, the ground speed lies within the wheels'
  double pitch_time_constant_s = 1.0;
  double pitch_gate_rad = 0.15;  // a larger difference is not drift (9 degrees)
  SlipConfig slip;
};

enum class PoseInputError : std::uint8_t {
  kNone,
  kBadDt,      // not finite, not positive, or above max_dt_s
  kNotFinite,  // a measurement is NaN or infinite
  kNotInitialised,
};

const char* to_string(PoseInputError error);

// One 50 Hz cycle's inputs. A sensor that did not report this cycle has its `has_` flag false.
struct LocalPoseInput {
  double dt_s = 0.02;
  bool has_wheels = false;
  double left_mps = 0.0;
  double right_mps = 0.0;
  bool has_gyro = false;
  double yaw_rate_rad_s = 0.0;
  bool has_accel = false;
  double accel_forward_mps2 = 0.0;
  // The rest of the IMU, for the pitch: specific force up (z), rate about the left (y) axis.
  bool has_attitude = false;
  double accel_up_mps2 = 0.0;
  double pitch_gyro_rad_s = 0.0;  // about +y (left): nose-up pitch is a negative rate
};

struct LocalPose {
  Pose2d pose;
  double speed_mps = 0.0;
  double yaw_rate_rad_s = 0.0;
  double sigma_xy_m = 0.0;  // sqrt of the larger position variance
  double sigma_yaw_rad = 0.0;
  bool slipping = false;
  double slip_ratio = 0.0;  // worst wheel: (wheel speed - ground speed under it) / wheel speed
  double pitch_rad = 0.0;   // nose up positive; 0 without attitude inputs
};

// Wheel speeds from encoder tick increments over dt; the driver's counts wrap, so pass the
// (wrap-corrected) signed difference.
inline void wheel_speeds_from_ticks(std::int32_t left_ticks, std::int32_t right_ticks, double dt_s,
                                    double ticks_per_metre, double& left_mps, double& right_mps) {
  left_mps = static_cast<double>(left_ticks) / (ticks_per_metre * dt_s);
  right_mps = static_cast<double>(right_ticks) / (ticks_per_metre * dt_s);
}

class LocalPoseEstimator {
 public:
  // State: x, y, yaw, speed, yaw rate.
  using State = Eigen::Matrix<double, 5, 1>;
  using Covariance = Eigen::Matrix<double, 5, 5>;

  explicit LocalPoseEstimator(const LocalPoseConfig& config);

  void reset(const Pose2d& start) noexcept;
  // Predict by dt, detect slip, then fuse whatever the input carries. On an error the state is
  // unchanged.
  PoseInputError step(const LocalPoseInput& input) noexcept;

  LocalPose pose() const noexcept;
  const State& state() const noexcept { return x_; }
  const Covariance& covariance() const noexcept { return p_; }
  const LocalPoseConfig& config() const noexcept { return config_; }

 private:
  void predict(double dt) noexcept;
  void update_slip(const LocalPoseInput& in, double v_enc, double w_enc) noexcept;
  // Pitch from the gyro and the gravity the accelerometer sees; returns the forward
  // acceleration with gravity taken out.
  double forward_acceleration(const LocalPoseInput& in, double dt) noexcept;
  // Scalar update of state element `index` with measurement z and variance r.
  void update_scalar(int index, double z, double r) noexcept;

  LocalPoseConfig config_;
  State x_;
  Covariance p_;
  double accel_speed_mps_ = 0.0;  // accelerometer-integrated speed
  double pitch_rad_ = 0.0;
  int rest_cycles_ = 0;          // still cycles in a row
  double last_speed_mps_ = 0.0;  // the filter's speed a cycle ago, for its acceleration
  bool accel_seen_ = false;
  int slip_count_ = 0;
  int slipping_cycles_ = 0;
  int clean_count_ = 0;
  bool slipping_ = false;
  double slip_ratio_ = 0.0;
};

}  // namespace traverse::mapping
