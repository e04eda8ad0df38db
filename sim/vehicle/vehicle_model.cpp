#include "sim/vehicle/vehicle_model.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace traverse::sim {
namespace {

double sign(double v) {
  return v > 0.0 ? 1.0 : v < 0.0 ? -1.0 : 0.0;
}

double wrap_angle(double a) {
  return std::remainder(a, 2.0 * std::numbers::pi);
}

// Contacts within this bearing of straight ahead close the centre bumper switch.
constexpr double kCentreBumperHalfAngle = 0.35;

}  // namespace

void VehicleModel::reset(const VehicleParams& params, const World& world, double x, double y,
                         double yaw) {
  params_ = params;
  world_ = &world;
  state_ = VehicleState{};
  state_.x = x;
  state_.y = y;
  state_.yaw = yaw;
  command_left_ = 0.0;
  command_right_ = 0.0;
  update_attitude(0.0);
  state_.left.material = world.material_at(x, y);
  state_.right.material = state_.left.material;
}

void VehicleModel::set_wheel_command(double left_mps, double right_mps) {
  const double top = params_.max_wheel_speed_mps;
  // NaN from a corrupt command must not reach the state: it would poison every later step.
  command_left_ = std::isfinite(left_mps) ? std::clamp(left_mps, -top, top) : 0.0;
  command_right_ = std::isfinite(right_mps) ? std::clamp(right_mps, -top, top) : 0.0;
}

std::array<double, 2> VehicleModel::body_disc(double x, double y, double yaw, int i) const {
  const double offset = params_.body_disc_offset_m * static_cast<double>(i - 1);
  return {x + offset * std::cos(yaw), y + offset * std::sin(yaw)};
}

void VehicleModel::update_side(SideState& side, double command, double wx, double wy, double dt) {
  const MaterialProperties& m = world_->properties_at(wx, wy);
  side.material = world_->material_at(wx, wy);
  const double half_mass = params_.mass_kg * 0.5;
  const double g = params_.gravity;
  const double old = side.wheel_mps;
  const double ramp = params_.max_wheel_accel_mps2 * dt;
  double target = old + std::clamp(command - old, -ramp, ramp);

  // What the motor must push (per unit mass) to follow the ramp: acceleration, the slope's
  // pull and rolling resistance (which opposes the motion).
  const double grade = g * std::sin(state_.pitch);
  const double normal = g * std::cos(state_.pitch) * std::cos(state_.roll);
  double accel = (target - old) / dt;
  double force = half_mass * (accel + grade + m.rolling_resistance * normal * sign(target));
  const double max_force =
      (params_.max_current_a - params_.idle_current_a) / params_.amps_per_newton;
  if (std::abs(force) > max_force) {
    // The current limit caps the torque: the wheel falls behind its ramp (or slows on a climb).
    force = std::clamp(force, -max_force, max_force);
    accel = force / half_mass - grade - m.rolling_resistance * normal * sign(old);
    target = old + accel * dt;
  }

  // Slip: slippery ground always slips a little; where the demanded traction nears what the
  // ground can give, the wheel spins up to a full spin.
  const double traction = params_.dry_friction * (1.0 - m.slipperiness) * normal;
  const double demand = std::abs(force) / half_mass;
  const double base = std::clamp(params_.slip_per_slipperiness * m.slipperiness, 0.0, 1.0);
  const double use = traction > 0.0 ? demand / traction : 2.0;
  const double slip = base + (1.0 - base) * std::clamp((use - 0.8) / 0.2, 0.0, 1.0);

  side.wheel_travel_m += 0.5 * (old + target) * dt;
  side.wheel_mps = target;
  side.ground_mps = target * (1.0 - slip);
  side.slip = std::abs(target) > 1e-9 ? slip : 0.0;
  const double motor = std::abs(force) * params_.amps_per_newton;
  const bool moving = std::abs(target) > 1e-9;
  const double idle = moving ? params_.idle_current_a : 0.0;
  side.current_a = moving && force * target < 0.0 ? -(motor - idle) : motor + idle;
}

bool VehicleModel::pose_blocked(double x, double y, double yaw, ObjectContact& contact) const {
  for (int i = 2; i >= 0; --i) {
    const std::array<double, 2> c = body_disc(x, y, yaw, i);
    if (world_->disc_contact(c[0], c[1], params_.body_radius_m, contact))
      return true;
  }
  return false;
}

void VehicleModel::update_attitude(double dt) {
  const double c = std::cos(state_.yaw);
  const double s = std::sin(state_.yaw);
  const double hb = params_.wheelbase_m * 0.5;
  const double ht = params_.track_m * 0.5;
  const double front = world_->height(state_.x + hb * c, state_.y + hb * s);
  const double back = world_->height(state_.x - hb * c, state_.y - hb * s);
  const double left = world_->height(state_.x - ht * s, state_.y + ht * c);
  const double right = world_->height(state_.x + ht * s, state_.y - ht * c);
  const double pitch = std::atan2(front - back, params_.wheelbase_m);
  const double roll = std::atan2(left - right, params_.track_m);
  if (dt > 0.0) {
    state_.pitch_rate = (pitch - state_.pitch) / dt;
    state_.roll_rate = (roll - state_.roll) / dt;
  }
  state_.pitch = pitch;
  state_.roll = roll;
  state_.z = 0.25 * (front + back + left + right);
}

void VehicleModel::update_bumper() {
  const bool was_closed = state_.bumper();
  state_.bumper_left = state_.bumper_front = state_.bumper_right = false;
  const std::array<double, 2> front = body_disc(state_.x, state_.y, state_.yaw, 2);
  ObjectContact contact;
  if (world_->disc_contact(front[0], front[1], params_.body_radius_m + params_.bumper_margin_m,
                           contact)) {
    const double bearing =
        wrap_angle(std::atan2(contact.y - state_.y, contact.x - state_.x) - state_.yaw);
    if (std::abs(bearing) < std::numbers::pi / 2.0) {
      state_.contact = contact;
      state_.bumper_left = bearing > kCentreBumperHalfAngle;
      state_.bumper_right = bearing < -kCentreBumperHalfAngle;
      state_.bumper_front = !state_.bumper_left && !state_.bumper_right;
    }
  }
  if (state_.bumper() && !was_closed)
    ++state_.bumper_hits;
}

void VehicleModel::step(double dt) {
  const double old_left = state_.left.ground_mps;
  const double old_right = state_.right.ground_mps;
  const double old_travel_left = state_.left.wheel_travel_m;
  const double old_travel_right = state_.right.wheel_travel_m;
  const double c = std::cos(state_.yaw);
  const double s = std::sin(state_.yaw);
  const double ht = params_.track_m * 0.5;
  update_side(state_.left, command_left_, state_.x - ht * s, state_.y + ht * c, dt);
  update_side(state_.right, command_right_, state_.x + ht * s, state_.y - ht * c, dt);

  // Trapezoidal: exact for the motor controller's constant-acceleration ramps.
  const double vl = 0.5 * (old_left + state_.left.ground_mps);
  const double vr = 0.5 * (old_right + state_.right.ground_mps);
  const double v = 0.5 * (vl + vr);
  const double omega = (vr - vl) / params_.track_m;
  const double yaw_mid = state_.yaw + 0.5 * omega * dt;
  const double horizontal = v * std::cos(state_.pitch);
  const double nx = state_.x + horizontal * std::cos(yaw_mid) * dt;
  const double ny = state_.y + horizontal * std::sin(yaw_mid) * dt;
  const double nyaw = wrap_angle(state_.yaw + omega * dt);
  const double old_speed = state_.speed_mps;

  ObjectContact contact;
  state_.blocked = pose_blocked(nx, ny, nyaw, contact);
  if (state_.blocked) {
    // Against a solid object the wheels stall: no motion, no encoder counts, and the motors
    // draw their limit current while they are still commanded to push.
    state_.contact = contact;
    for (SideState* side : {&state_.left, &state_.right}) {
      const double command = side == &state_.left ? command_left_ : command_right_;
      side->wheel_mps = 0.0;
      side->ground_mps = 0.0;
      side->slip = 0.0;
      side->current_a = std::abs(command) > 1e-9 ? params_.max_current_a * sign(command) : 0.0;
    }
    state_.left.wheel_travel_m = old_travel_left;
    state_.right.wheel_travel_m = old_travel_right;
    state_.speed_mps = 0.0;
    state_.yaw_rate = 0.0;
  } else {
    state_.x = nx;
    state_.y = ny;
    state_.yaw = nyaw;
    state_.distance_m += std::abs(v) * dt;
    state_.speed_mps = 0.5 * (state_.left.ground_mps + state_.right.ground_mps);
    state_.yaw_rate = (state_.right.ground_mps - state_.left.ground_mps) / params_.track_m;
  }
  state_.accel_mps2 = (state_.speed_mps - old_speed) / dt;
  update_attitude(dt);
  update_bumper();
  state_.time_s += dt;
}

}  // namespace traverse::sim
