#include "sim/sensors/drive_base_sim.hpp"

#include <cmath>

namespace traverse::sim {

using drivers::vehicle::LogicalSignal;

bool SimDriveBase::configure(const drivers::vehicle::Dbc& dbc,
                             const drivers::vehicle::SignalMap& map, const DriveBaseParams& params,
                             int fd, VehicleModel& vehicle_model, const World& world,
                             rcs::ConfigError& error) {
  params_ = params;
  vehicle_ = &vehicle_model;
  world_ = &world;
  motor_temperature_c_ = params.ambient_c;
  return peer_.configure(dbc, map, params.command_timeout, fd, error);
}

void SimDriveBase::sense(rcs::Nanos now) {
  const double dt = sensed_ ? rcs::to_seconds(now - last_sense_) : 0.0;
  sensed_ = true;
  last_sense_ = now;
  const VehicleState& s = vehicle_->state();
  const VehicleParams& vp = vehicle_->params();

  // Infrared: horizontal rays from the bumper corners, straight ahead.
  const double c = std::cos(s.yaw);
  const double sn = std::sin(s.yaw);
  const double ahead = vp.body_disc_offset_m + vp.body_radius_m;
  const double lateral[2] = {params_.ir_lateral_m, -params_.ir_lateral_m};
  double ranges[2] = {params_.ir_max_range_m, params_.ir_max_range_m};
  for (int i = 0; i < 2; ++i) {
    const double x = s.x + ahead * c - lateral[i] * sn;
    const double y = s.y + ahead * sn + lateral[i] * c;
    ObjectContact hit;
    if (world_->horizontal_ray(x, y, s.yaw, params_.ir_height_m, params_.ir_max_range_m, hit))
      ranges[i] = hit.distance;
  }
  range_left_ = ranges[0];
  range_right_ = ranges[1];

  // Battery: open-circuit voltage falls with charge, the load sags it further.
  const double motors = std::abs(s.left.current_a) + std::abs(s.right.current_a);
  const double load = motors + params_.electronics_current_a;
  state_of_charge_ =
      std::max(0.0, state_of_charge_ - load * dt / 3600.0 / params_.battery_capacity_ah);
  voltage_ = 23.0 + 2.2 * state_of_charge_ - params_.battery_resistance_ohm * load;
  // Motor heating: first order towards ambient plus I^2 heating, 5-minute time constant.
  const double heat =
      0.02 * (s.left.current_a * s.left.current_a + s.right.current_a * s.right.current_a);
  motor_temperature_c_ += (params_.ambient_c + heat - motor_temperature_c_) * dt / 300.0;

  auto counts = [&](double travel) {
    const auto wide = static_cast<std::int64_t>(std::floor(travel * params_.counts_per_metre));
    return static_cast<double>(static_cast<std::int32_t>(static_cast<std::uint32_t>(wide)));
  };
  peer_.set(LogicalSignal::kEncoderLeft, counts(s.left.wheel_travel_m));
  peer_.set(LogicalSignal::kEncoderRight, counts(s.right.wheel_travel_m));
  peer_.set(LogicalSignal::kWheelSpeedLeft, s.left.wheel_mps);
  peer_.set(LogicalSignal::kWheelSpeedRight, s.right.wheel_mps);
  peer_.set(LogicalSignal::kMotorCurrentLeft, s.left.current_a);
  peer_.set(LogicalSignal::kMotorCurrentRight, s.right.current_a);
  peer_.set(LogicalSignal::kBumperLeft, s.bumper_left ? 1.0 : 0.0);
  peer_.set(LogicalSignal::kBumperRight, s.bumper_right ? 1.0 : 0.0);
  peer_.set(LogicalSignal::kBumperFront, s.bumper_front ? 1.0 : 0.0);
  peer_.set(LogicalSignal::kRangeLeft, range_left_);
  peer_.set(LogicalSignal::kRangeRight, range_right_);
  peer_.set(LogicalSignal::kBatteryVoltage, voltage_);
  peer_.set(LogicalSignal::kBatteryCurrent, load);
  peer_.set(LogicalSignal::kBatteryStateOfCharge, state_of_charge_ * 100.0);
  peer_.set(LogicalSignal::kBatteryTemperature, params_.ambient_c + 0.2 * load);
  peer_.set(LogicalSignal::kMotorTemperature, motor_temperature_c_);
}

void SimDriveBase::step(rcs::Nanos now) {
  peer_.receive(now);
  if (peer_.driving())
    vehicle_->set_wheel_command(peer_.commanded_left(), peer_.commanded_right());
  else
    vehicle_->set_wheel_command(0.0, 0.0);
  sense(now);
  peer_.send_due(now);
}

}  // namespace traverse::sim
