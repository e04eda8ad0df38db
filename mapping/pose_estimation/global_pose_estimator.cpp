#include "mapping/pose_estimation/global_pose_estimator.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

namespace traverse::mapping {

namespace {

constexpr double kTwoPi = 2.0 * M_PI;
constexpr double kDegToRad = M_PI / 180.0;

double square(double v) {
  return v * v;
}
double wrap(double a) {
  return std::remainder(a, kTwoPi);
}

}  // namespace

GlobalPoseEstimator::GlobalPoseEstimator(const GlobalPoseConfig& config) : config_(config) {
  reset();
}

void GlobalPoseEstimator::reset() noexcept {
  state_ = GlobalState::kNoFix;
  x_.setZero();
  p_.setIdentity();
  zone_ = 0;
  north_ = true;
  have_local_ = false;
  moving_forward_ = true;
  transform_ = FrameTransform{};
  consecutive_rejections_ = 0;
  seconds_since_fix_ = 0.0;
}

PoseInputError GlobalPoseEstimator::predict(const Pose2d& local, double dt_s) noexcept {
  if (!std::isfinite(dt_s) || dt_s < 0.0)
    return PoseInputError::kBadDt;
  if (!std::isfinite(local.x) || !std::isfinite(local.y) || !std::isfinite(local.yaw))
    return PoseInputError::kNotFinite;
  if (!have_local_) {
    local_ = local;
    have_local_ = true;
    update_transform();
    return PoseInputError::kNone;
  }
  // The increment in the body frame of the previous local pose: the same in any frame.
  const double wx = local.x - local_.x, wy = local.y - local_.y;
  const double c0 = std::cos(local_.yaw), s0 = std::sin(local_.yaw);
  const double dx = c0 * wx + s0 * wy;
  const double dy = -s0 * wx + c0 * wy;
  const double dyaw = wrap(local.yaw - local_.yaw);
  const double distance = std::hypot(dx, dy);
  if (distance > 1e-6)
    moving_forward_ = dx >= 0.0;
  local_ = local;
  seconds_since_fix_ += dt_s;

  const double q_xy = square(config_.odom_xy_noise_per_sqrt_m) * distance +
                      square(config_.xy_noise_per_sqrt_s) * dt_s;
  const double q_yaw = square(config_.odom_yaw_noise_per_sqrt_m) * distance +
                       square(config_.odom_yaw_noise_per_sqrt_rad) * std::fabs(dyaw) +
                       square(config_.yaw_noise_per_sqrt_s) * dt_s;
  if (state_ == GlobalState::kTracking) {
    const double c = std::cos(x_(2)), s = std::sin(x_(2));
    x_(0) += c * dx - s * dy;
    x_(1) += s * dx + c * dy;
    x_(2) = wrap(x_(2) + dyaw);
    Covariance f = Covariance::Identity();
    f(0, 2) = -s * dx - c * dy;
    f(1, 2) = c * dx - s * dy;
    const Covariance fp = f * p_;
    p_.noalias() = fp * f.transpose();
    p_.diagonal() += Eigen::Vector3d(q_xy, q_xy, q_yaw);
  } else if (state_ == GlobalState::kPositionOnly) {
    // Heading unknown, so the increment cannot be placed in UTM: the position waits for the next
    // fix, with its uncertainty grown by the distance driven.
    p_(0, 0) += q_xy + square(distance);
    p_(1, 1) += q_xy + square(distance);
  }
  update_transform();
  return PoseInputError::kNone;
}

void GlobalPoseEstimator::start_position(const UtmPoint& p, double sigma) noexcept {
  state_ = GlobalState::kPositionOnly;
  x_ << p.easting, p.northing, 0.0;
  p_.setZero();
  p_.diagonal() << square(sigma), square(sigma), square(M_PI);
  anchor_fix_ = {p.easting, p.northing};
  anchor_local_ = {local_.x, local_.y};
  seconds_since_fix_ = 0.0;
  update_transform();
}

void GlobalPoseEstimator::start_tracking(const UtmPoint& p, double sigma, double yaw,
                                         double sigma_yaw) noexcept {
  state_ = GlobalState::kTracking;
  x_ << p.easting, p.northing, wrap(yaw);
  p_.setZero();
  p_.diagonal() << square(sigma), square(sigma), square(std::min(sigma_yaw, M_PI));
  consecutive_rejections_ = 0;
  seconds_since_fix_ = 0.0;
  update_transform();
}

bool GlobalPoseEstimator::update_compass(double yaw) noexcept {
  if (state_ != GlobalState::kPositionOnly || !std::isfinite(yaw))
    return false;
  UtmPoint p;
  p.zone = zone_;
  p.north = north_;
  p.easting = x_(0);
  p.northing = x_(1);
  start_tracking(p, std::sqrt(p_(0, 0)), yaw, config_.compass_sigma_rad);
  return true;
}

bool GlobalPoseEstimator::update_course(double yaw, double sigma_yaw) noexcept {
  const double r = square(sigma_yaw);
  const double innovation = wrap(yaw - x_(2));
  const double s = p_(2, 2) + r;
  if (innovation * innovation / s > config_.course_gate_chi2)
    return false;
  const State k = p_.col(2) / s;
  const Eigen::RowVector3d row = p_.row(2);
  x_ += k * innovation;
  x_(2) = wrap(x_(2));
  p_.noalias() -= k * row;
  return true;
}

GpsResult GlobalPoseEstimator::update_gps(const GpsFix& fix) noexcept {
  GpsResult result;
  if (!std::isfinite(fix.sigma_m) ||
      (fix.has_velocity && (!std::isfinite(fix.speed_mps) || !std::isfinite(fix.course_deg)))) {
    result.utm_error = UtmError::kNotFinite;
    return result;
  }
  const Geodetic g{fix.lat_deg, fix.lon_deg};
  int zone = zone_;
  bool north = north_;
  if (zone == 0 && config_.utm_zone != 0) {
    zone = config_.utm_zone;
    north = config_.north;
  } else if (zone == 0) {
    UtmPoint own;
    result.utm_error = geodetic_to_utm(g, own);
    if (result.utm_error != UtmError::kNone)
      return result;
    zone = own.zone;
    north = own.north;
  }
  UtmPoint p;
  result.utm_error = geodetic_to_utm_in_zone(g, zone, north, p);
  if (result.utm_error != UtmError::kNone)
    return result;
  zone_ = zone;
  north_ = north;

  const double sigma = fix.sigma_m > 0.0 ? fix.sigma_m : config_.gps_sigma_m;
  const bool course_usable =
      fix.has_velocity && fix.speed_mps >= config_.heading_min_speed_mps && moving_forward_;
  // Course is clockwise from true north; yaw is counter-clockwise from grid east.
  const double course_yaw = wrap(M_PI / 2.0 - (fix.course_deg - p.convergence_deg) * kDegToRad);
  const double course_sigma = config_.course_noise_rad_mps / std::max(fix.speed_mps, 1e-3);

  result.outcome = GpsOutcome::kInitialising;
  if (state_ == GlobalState::kNoFix) {
    if (course_usable)
      start_tracking(p, sigma, course_yaw, course_sigma);
    else
      start_position(p, sigma);
    return result;
  }
  if (state_ == GlobalState::kPositionOnly) {
    if (course_usable) {
      start_tracking(p, sigma, course_yaw, course_sigma);
      return result;
    }
    const double gx = p.easting - anchor_fix_.x, gy = p.northing - anchor_fix_.y;
    const double lx = local_.x - anchor_local_.x, ly = local_.y - anchor_local_.y;
    const double g_len = std::hypot(gx, gy), l_len = std::hypot(lx, ly);
    if (l_len < config_.heading_init_distance_m) {
      x_(0) = p.easting;
      x_(1) = p.northing;
      p_(0, 0) = p_(1, 1) = square(sigma);
      seconds_since_fix_ = 0.0;
      return result;
    }
    // Both fixes noisy, and odometry a few per cent off: a larger mismatch means one fix was bad,
    // so start again from this one.
    const double tolerance = 3.0 * std::sqrt(2.0) * sigma + 0.1 * l_len;
    if (std::fabs(g_len - l_len) > tolerance) {
      start_position(p, sigma);
      return result;
    }
    const double frame_yaw = std::atan2(gy, gx) - std::atan2(ly, lx);
    start_tracking(p, sigma, local_.yaw + frame_yaw, std::sqrt(2.0) * sigma / l_len);
    return result;
  }

  // Tracking: gate the position innovation.
  const Eigen::Vector2d innovation(p.easting - x_(0), p.northing - x_(1));
  const Eigen::Matrix2d r = Eigen::Matrix2d::Identity() * square(sigma);
  const Eigen::Matrix2d s = p_.topLeftCorner<2, 2>() + r;
  const Eigen::Matrix2d s_inv = s.inverse();
  result.mahalanobis_sq = innovation.dot(s_inv * innovation);
  if (!(result.mahalanobis_sq <= config_.position_gate_chi2)) {
    ++rejected_;
    result.outcome = GpsOutcome::kRejectedGate;
    if (++consecutive_rejections_ >= config_.max_consecutive_rejections) {
      // GPS has disagreed for too long: believe it, keep the heading.
      x_(0) = p.easting;
      x_(1) = p.northing;
      p_.row(0).setZero();
      p_.row(1).setZero();
      p_.col(0).setZero();
      p_.col(1).setZero();
      p_(0, 0) = p_(1, 1) = square(sigma);
      consecutive_rejections_ = 0;
      seconds_since_fix_ = 0.0;
      result.outcome = GpsOutcome::kReset;
      update_transform();
    }
    return result;
  }
  const Eigen::Matrix<double, 3, 2> k = p_.leftCols<2>() * s_inv;
  x_ += k * innovation;
  x_(2) = wrap(x_(2));
  // Joseph form: stays symmetric and positive definite with rounding.
  Covariance i_kh = Covariance::Identity();
  i_kh.leftCols<2>() -= k;
  const Covariance left = i_kh * p_;
  p_.noalias() = left * i_kh.transpose();
  p_.noalias() += k * r * k.transpose();
  ++accepted_;
  consecutive_rejections_ = 0;
  seconds_since_fix_ = 0.0;
  if (course_usable)
    update_course(course_yaw, course_sigma);
  update_transform();
  result.outcome = GpsOutcome::kAccepted;
  return result;
}

void GlobalPoseEstimator::update_transform() noexcept {
  if (state_ != GlobalState::kTracking) {
    transform_ = FrameTransform{};
    return;
  }
  // Chosen so that transform.to_global(local pose now) is the global estimate exactly.
  const double yaw = wrap(x_(2) - local_.yaw);
  const double c = std::cos(yaw), s = std::sin(yaw);
  transform_.yaw = yaw;
  transform_.x = x_(0) - (c * local_.x - s * local_.y);
  transform_.y = x_(1) - (s * local_.x + c * local_.y);
  transform_.utm_zone = zone_;
  transform_.north = north_;
}

GlobalPose GlobalPoseEstimator::pose() const noexcept {
  GlobalPose out;
  out.pose = {x_(0), x_(1), x_(2)};
  out.sigma_xy_m = std::sqrt(std::max(p_(0, 0), p_(1, 1)));
  out.sigma_yaw_rad = std::sqrt(p_(2, 2));
  out.state = state_;
  out.utm_zone = zone_;
  out.north = north_;
  out.fixes_accepted = accepted_;
  out.fixes_rejected = rejected_;
  out.seconds_since_fix = seconds_since_fix_;
  return out;
}

}  // namespace traverse::mapping
