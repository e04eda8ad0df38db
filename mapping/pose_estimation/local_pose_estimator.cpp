#include "mapping/pose_estimation/local_pose_estimator.hpp"

#include <algorithm>
#include <cmath>

namespace traverse::mapping {

namespace {

constexpr double kTwoPi = 2.0 * M_PI;
// Below this wheel speed a slip ratio means nothing (standing still, or reversing through zero).
constexpr double kMinSlipSpeedMps = 0.1;
// Wheels and filter both slower than this: standing still (an encoder tick per cycle is 0.025)...
constexpr double kRestSpeedMps = 0.01;
// ... for this many cycles in a row: at rest, where the gravity vector gives the pitch (level
// until then), followed with this time constant.
constexpr int kRestCycles = 25;
constexpr double kRestPitchTimeConstant_s = 0.2;

double square(double v) {
  return v * v;
}

}  // namespace

const char* to_string(PoseInputError error) {
  switch (error) {
    case PoseInputError::kNone:
      return "none";
    case PoseInputError::kBadDt:
      return "time step not in (0, max_dt]";
    case PoseInputError::kNotFinite:
      return "measurement not finite";
    case PoseInputError::kNotInitialised:
      return "not initialised";
  }
  return "unknown";
}

LocalPoseEstimator::LocalPoseEstimator(const LocalPoseConfig& config) : config_(config) {
  reset(Pose2d{});
}

void LocalPoseEstimator::reset(const Pose2d& start) noexcept {
  x_ << start.x, start.y, std::remainder(start.yaw, kTwoPi), 0.0, 0.0;
  // The odometry frame is defined by the start pose, so it is known exactly; the vehicle may be
  // moving a little when the estimator starts.
  p_.setZero();
  p_.diagonal() << 1e-6, 1e-6, 1e-6, 0.01, 0.01;
  accel_speed_mps_ = 0.0;
  accel_seen_ = false;
  pitch_rad_ = 0.0;
  rest_cycles_ = 0;
  last_speed_mps_ = 0.0;
  slip_count_ = 0;
  slipping_cycles_ = 0;
  clean_count_ = 0;
  slipping_ = false;
  slip_ratio_ = 0.0;
}

// Constant speed and yaw rate over dt, position advanced along the mid-step heading.
void LocalPoseEstimator::predict(double dt) noexcept {
  const double v = x_(3), w = x_(4);
  const double mid = x_(2) + 0.5 * w * dt;
  const double c = std::cos(mid), s = std::sin(mid);
  x_(0) += v * c * dt;
  x_(1) += v * s * dt;
  x_(2) = std::remainder(x_(2) + w * dt, kTwoPi);

  Covariance f = Covariance::Identity();
  f(0, 2) = -v * s * dt;
  f(0, 3) = c * dt;
  f(0, 4) = -0.5 * v * s * dt * dt;
  f(1, 2) = v * c * dt;
  f(1, 3) = s * dt;
  f(1, 4) = 0.5 * v * c * dt * dt;
  f(2, 4) = dt;

  Eigen::Matrix<double, 5, 2> g = Eigen::Matrix<double, 5, 2>::Zero();
  g(0, 0) = 0.5 * dt * dt * c;
  g(1, 0) = 0.5 * dt * dt * s;
  g(3, 0) = dt;
  g(2, 1) = 0.5 * dt * dt;
  g(4, 1) = dt;
  const Eigen::Vector2d q(square(config_.accel_noise_mps2), square(config_.yaw_accel_noise_rad_s2));
  const Covariance fp = f * p_;
  p_.noalias() = fp * f.transpose();
  p_.noalias() += g * q.asDiagonal() * g.transpose();
}

void LocalPoseEstimator::update_scalar(int index, double z, double r) noexcept {
  const double innovation = z - x_(index);
  const double s = p_(index, index) + r;
  const State k = p_.col(index) / s;
  const Eigen::Matrix<double, 1, 5> row = p_.row(index);
  x_ += k * innovation;
  p_.noalias() -= k * row;
  const Covariance sym = 0.5 * (p_ + p_.transpose());
  p_ = sym;
}

void LocalPoseEstimator::update_slip(const LocalPoseInput& in, double v_enc,
                                     double w_enc) noexcept {
  bool bad = false;
  if (in.has_gyro)
    bad = bad || std::fabs(w_enc - in.yaw_rate_rad_s) > config_.slip.yaw_rate_threshold_rad_s;
  if (accel_seen_)
    bad = bad || std::fabs(v_enc - accel_speed_mps_) > config_.slip.speed_threshold_mps;
  if (slipping_ && ++slipping_cycles_ >= config_.slip.max_slip_cycles) {
    accel_speed_mps_ = v_enc;  // re-anchor on the wheels, and start detecting afresh
    slipping_ = false;
    slipping_cycles_ = 0;
    slip_count_ = 0;
    bad = false;
  }
  if (bad) {
    clean_count_ = 0;
    if (++slip_count_ >= config_.slip.detect_cycles)
      slipping_ = true;
  } else {
    slip_count_ = 0;
    if (++clean_count_ >= config_.slip.clear_cycles) {
      slipping_ = false;
      slipping_cycles_ = 0;
    }
  }

  // Longitudinal slip of each wheel against the ground speed under it.
  const double half_track = 0.5 * config_.wheel_track_m;
  const double v_ground = accel_seen_ ? accel_speed_mps_ : x_(3);
  const double w_ground = in.has_gyro ? in.yaw_rate_rad_s : x_(4);
  const double ground_left = v_ground - w_ground * half_track;
  const double ground_right = v_ground + w_ground * half_track;
  const double ratio_left =
      (in.left_mps - ground_left) / std::max(std::fabs(in.left_mps), kMinSlipSpeedMps);
  const double ratio_right =
      (in.right_mps - ground_right) / std::max(std::fabs(in.right_mps), kMinSlipSpeedMps);
  slip_ratio_ = std::fabs(ratio_left) > std::fabs(ratio_right) ? ratio_left : ratio_right;
}

double LocalPoseEstimator::forward_acceleration(const LocalPoseInput& in, double dt) noexcept {
  constexpr double kGravity = 9.81;
  const double speed_change = (x_(3) - last_speed_mps_) / dt;
  last_speed_mps_ = x_(3);
  if (!in.has_attitude)
    return in.accel_forward_mps2;
  // Specific force: forward a + g sin(pitch), up g cos(pitch) (cos roll ~ 1): with the motion's
  // own acceleration taken out, the pitch is the angle of what is left.
  const double gravity_pitch = std::atan2(in.accel_forward_mps2 - speed_change, in.accel_up_mps2);
  // Standing still for a while, gravity is the only force: the pitch follows what it says
  // quickly (a single still cycle may be the first of a drive-off, whose acceleration it holds).
  const bool still = in.has_wheels && std::fabs(in.left_mps) < kRestSpeedMps &&
                     std::fabs(in.right_mps) < kRestSpeedMps && std::fabs(x_(3)) < kRestSpeedMps;
  rest_cycles_ = still ? rest_cycles_ + 1 : 0;
  if (rest_cycles_ >= kRestCycles) {
    pitch_rad_ += std::min(1.0, dt / kRestPitchTimeConstant_s) * (gravity_pitch - pitch_rad_);
  } else {
    pitch_rad_ -= in.pitch_gyro_rad_s * dt;
    // Moving, the gravity vector only corrects the gyro's slow drift: slipping, or where the two
    // differ by more than the gate (a bump, or the wheels speeding up while the body is
    // stopped), the filter's acceleration is not the vehicle's and the gyro alone holds the pitch.
    const double residual = gravity_pitch - pitch_rad_;
    if (!slipping_ && std::fabs(residual) < config_.pitch_gate_rad)
      pitch_rad_ += std::min(1.0, dt / config_.pitch_time_constant_s) * residual;
  }
  return config_.gravity_compensation ? in.accel_forward_mps2 - kGravity * std::sin(pitch_rad_)
                                      : in.accel_forward_mps2;
}

PoseInputError LocalPoseEstimator::step(const LocalPoseInput& in) noexcept {
  if (!std::isfinite(in.dt_s) || in.dt_s <= 0.0 || in.dt_s > config_.max_dt_s)
    return PoseInputError::kBadDt;
  if ((in.has_wheels && (!std::isfinite(in.left_mps) || !std::isfinite(in.right_mps))) ||
      (in.has_gyro && !std::isfinite(in.yaw_rate_rad_s)) ||
      (in.has_accel && !std::isfinite(in.accel_forward_mps2)) ||
      (in.has_attitude &&
       (!std::isfinite(in.accel_up_mps2) || !std::isfinite(in.pitch_gyro_rad_s)))) {
    return PoseInputError::kNotFinite;
  }
  const double dt = in.dt_s;
  predict(dt);

  if (in.has_accel) {
    if (!accel_seen_)
      accel_speed_mps_ = x_(3);
    accel_seen_ = true;
    accel_speed_mps_ += forward_acceleration(in, dt) * dt;
  }

  double v_enc = 0.0, w_enc = 0.0;
  if (in.has_wheels) {
    v_enc = 0.5 * (in.left_mps + in.right_mps);
    w_enc = (in.right_mps - in.left_mps) / config_.wheel_track_m;
    update_slip(in, v_enc, w_enc);
  }

  if (in.has_gyro)
    update_scalar(4, in.yaw_rate_rad_s, square(config_.gyro_yaw_rate_noise_rad_s));
  if (in.has_wheels) {
    const double k = slipping_ ? config_.slip.encoder_noise_inflation : 1.0;
    update_scalar(3, v_enc, square(k * config_.encoder_speed_noise_mps));
    update_scalar(4, w_enc, square(k * config_.encoder_yaw_rate_noise_rad_s));
  }
  if (accel_seen_) {
    if (slipping_) {
      // Wheels that slip push: the ground moves slower than they turn, the same way. The
      // integrated accelerometer also carries gravity on a slope (g sin pitch: 4 m/s^2 on a
      // ditch's bank with the wheels spinning), so it is held to that envelope.
      if (in.has_wheels && config_.bound_slip_speed)
        accel_speed_mps_ = std::clamp(accel_speed_mps_, std::min(0.0, v_enc), std::max(0.0, v_enc));
      update_scalar(3, accel_speed_mps_, square(config_.accel_speed_noise_mps));
    } else {
      // Clean wheels: the filter's speed is the better one; let the integrator follow it.
      const double a = std::min(1.0, dt / config_.accel_speed_time_constant_s);
      accel_speed_mps_ += a * (x_(3) - accel_speed_mps_);
    }
  }
  return PoseInputError::kNone;
}

LocalPose LocalPoseEstimator::pose() const noexcept {
  LocalPose out;
  out.pose = {x_(0), x_(1), x_(2)};
  out.speed_mps = x_(3);
  out.yaw_rate_rad_s = x_(4);
  out.sigma_xy_m = std::sqrt(std::max(p_(0, 0), p_(1, 1)));
  out.sigma_yaw_rad = std::sqrt(p_(2, 2));
  out.slipping = slipping_;
  out.slip_ratio = slip_ratio_;
  out.pitch_rad = pitch_rad_;
  return out;
}

}  // namespace traverse::mapping
