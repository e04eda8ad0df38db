#include "planning/comms/drive_limiter.hpp"

#include <algorithm>
#include <cmath>

namespace traverse::planning::comms {
namespace {

double clamp_abs(double value, double limit) {
  return std::clamp(value, -limit, limit);
}

double move_towards(double value, double goal, double max_change) {
  if (goal > value)
    return std::min(goal, value + max_change);
  return std::max(goal, value - max_change);
}

}  // namespace

WheelSpeeds wheel_speeds_for(double speed_mps, double turn_rate_rad_s, double wheel_track_m) {
  const double half = turn_rate_rad_s * wheel_track_m / 2.0;
  return {speed_mps - half, speed_mps + half};
}

void WheelRamp::step(double target, double dt, double max_accel, double max_decel,
                     double max_jerk) {
  const double error = target - speed_;
  if (error == 0.0 && accel_ == 0.0)
    return;
  // Growing |speed| (or starting from rest) is acceleration; shrinking it is deceleration.
  const bool growing = speed_ == 0.0 || (speed_ > 0.0) == (error > 0.0);
  double limit = growing ? max_accel : max_decel;
  // With jerk j, the acceleration a can fall to zero within a^2 / (2j) of speed; aim for the
  // largest a that still arrives with zero acceleration.
  if (max_jerk > 0.0)
    limit = std::min(limit, std::sqrt(2.0 * max_jerk * std::abs(error)));
  const double wanted = error > 0.0 ? limit : -limit;
  accel_ = max_jerk > 0.0 ? move_towards(accel_, wanted, max_jerk * dt) : wanted;
  const double next = speed_ + accel_ * dt;
  // Arriving (or crossing) ends the ramp exactly on the target.
  if ((error >= 0.0 && next >= target) || (error <= 0.0 && next <= target)) {
    speed_ = target;
    accel_ = 0.0;
  } else {
    speed_ = next;
  }
}

void WheelRamp::stop_step(double dt, double max_decel) {
  const double next = move_towards(speed_, 0.0, max_decel * dt);
  accel_ = dt > 0.0 ? (next - speed_) / dt : 0.0;
  speed_ = next;
  if (speed_ == 0.0)
    accel_ = 0.0;
}

WheelSpeeds DriveLimiter::clamped_target(double speed_mps, double turn_rate_rad_s) const {
  const double v = clamp_abs(speed_mps, limits_.max_speed_mps);
  const double w = clamp_abs(turn_rate_rad_s, limits_.max_turn_rate_rad_s);
  WheelSpeeds target = wheel_speeds_for(v, w, limits_.wheel_track_m);
  // Scale both wheels alike so the path's curvature is kept when a wheel would be too fast.
  const double fastest = std::max(std::abs(target.left_mps), std::abs(target.right_mps));
  if (fastest > limits_.max_speed_mps) {
    const double scale = limits_.max_speed_mps / fastest;
    target.left_mps *= scale;
    target.right_mps *= scale;
  }
  if (!std::isfinite(target.left_mps) || !std::isfinite(target.right_mps))
    return {0.0, 0.0};  // a NaN command must not reach the wheels
  return target;
}

WheelSpeeds DriveLimiter::step(double speed_mps, double turn_rate_rad_s, double dt) {
  const WheelSpeeds target = clamped_target(speed_mps, turn_rate_rad_s);
  left_.step(target.left_mps, dt, limits_.max_accel_mps2, limits_.max_decel_mps2,
             limits_.max_jerk_mps3);
  right_.step(target.right_mps, dt, limits_.max_accel_mps2, limits_.max_decel_mps2,
              limits_.max_jerk_mps3);
  return current();
}

WheelSpeeds DriveLimiter::stop_step(double dt) {
  left_.stop_step(dt, limits_.max_decel_mps2);
  right_.stop_step(dt, limits_.max_decel_mps2);
  return current();
}

void DriveLimiter::halt() {
  left_.reset();
  right_.reset();
}

}  // namespace traverse::planning::comms
