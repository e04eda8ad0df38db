#include "tests/planning/bg0_comms/mock_drive_base.hpp"

#include <cmath>

namespace traverse::planning::comms::test {

using drivers::vehicle::LogicalSignal;

bool MockDriveBase::configure(const drivers::vehicle::Dbc& dbc,
                              const drivers::vehicle::SignalMap& map, int fd) {
  rcs::ConfigError error;
  if (!peer_.configure(dbc, map, kCommandTimeout, fd, error))
    return false;
  peer_.set(LogicalSignal::kBatteryVoltage, 24.5);
  peer_.set(LogicalSignal::kBatteryCurrent, 3.0);
  peer_.set(LogicalSignal::kBatteryStateOfCharge, 80.0);
  peer_.set(LogicalSignal::kRangeLeft, 10.0);
  peer_.set(LogicalSignal::kRangeRight, 10.0);
  return true;
}

void MockDriveBase::set_estop(bool engaged) {
  peer_.set_estop(engaged, 1);  // the button (config/vehicle.dbc, EstopSource)
  peer_.send_now(LogicalSignal::kEstopState);
}

void MockDriveBase::step(rcs::Nanos now, double dt) {
  peer_.receive(now);
  left_ = peer_.driving() ? peer_.commanded_left() : 0.0;
  right_ = peer_.driving() ? peer_.commanded_right() : 0.0;
  pos_left_ += left_ * dt;
  pos_right_ += right_ * dt;
  peer_.set(LogicalSignal::kEncoderLeft, std::floor(pos_left_ * kCountsPerMetre));
  peer_.set(LogicalSignal::kEncoderRight, std::floor(pos_right_ * kCountsPerMetre));
  peer_.set(LogicalSignal::kWheelSpeedLeft, left_);
  peer_.set(LogicalSignal::kWheelSpeedRight, right_);
  peer_.set(LogicalSignal::kMotorCurrentLeft, std::abs(left_) * 4.0);
  peer_.set(LogicalSignal::kMotorCurrentRight, std::abs(right_) * 4.0);
  peer_.send_due(now);
}

}  // namespace traverse::planning::comms::test
