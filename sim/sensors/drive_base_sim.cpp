#include "sim/sensors/drive_base_sim.hpp"

#include <fcntl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>

#include "drivers/can/can_frame.hpp"
#include "drivers/vehicle/signal_codec.hpp"

namespace traverse::sim {

namespace vehicle = drivers::vehicle;
namespace can = drivers::can;
using vehicle::LogicalSignal;

namespace {

bool in(LogicalSignal s, std::initializer_list<LogicalSignal> set) {
  for (LogicalSignal x : set) {
    if (x == s)
      return true;
  }
  return false;
}

// The DBC's GenMsgCycleTime values, by what a message carries.
rcs::Nanos period_for(LogicalSignal s) {
  if (in(s, {LogicalSignal::kBatteryTemperature, LogicalSignal::kMotorTemperature}))
    return 1000 * rcs::kNanosPerMilli;
  if (in(s, {LogicalSignal::kBatteryVoltage, LogicalSignal::kBatteryCurrent,
             LogicalSignal::kBatteryStateOfCharge, LogicalSignal::kEstopState,
             LogicalSignal::kEstopSource}))
    return 100 * rcs::kNanosPerMilli;
  return 20 * rcs::kNanosPerMilli;
}

bool has_integrity(const vehicle::Dbc& dbc, const vehicle::DbcMessage& m) {
  return dbc.find_signal(m, "Counter") != vehicle::kNoIndex &&
         dbc.find_signal(m, "Checksum") != vehicle::kNoIndex;
}

}  // namespace

bool SimDriveBase::configure(const vehicle::Dbc& dbc, const vehicle::SignalMap& map,
                             const DriveBaseParams& params, int fd, VehicleModel& vehicle_model,
                             const World& world, rcs::ConfigError& error) {
  dbc_ = &dbc;
  map_ = &map;
  params_ = params;
  vehicle_ = &vehicle_model;
  world_ = &world;
  fd_ = fd;
  if (fd >= 0)
    ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK);
  motor_temperature_c_ = params.ambient_c;
  outgoing_.clear();

  const vehicle::SignalRef cmd = map[LogicalSignal::kWheelSpeedLeftCmd];
  if (!cmd.valid() || map[LogicalSignal::kWheelSpeedRightCmd].message != cmd.message) {
    error = rcs::ConfigError{dbc.source_name(), 0, 0, "",
                             "the wheel speed commands must be mapped, in one message"};
    return false;
  }
  command_ = &dbc.messages()[cmd.message];
  command_sealed_ = has_integrity(dbc, *command_);
  if (command_sealed_ &&
      !vehicle::resolve_integrity(dbc, *command_, "Counter", "Checksum", command_layout_, error))
    return false;

  auto add = [&](std::uint16_t message, rcs::Nanos period) -> bool {
    for (Outgoing& o : outgoing_) {
      if (o.message == message) {
        o.period = std::min(o.period, period);
        return true;
      }
    }
    Outgoing o;
    o.message = message;
    o.period = period;
    const vehicle::DbcMessage& m = dbc.messages()[message];
    o.sealed = has_integrity(dbc, m);
    if (o.sealed && !vehicle::resolve_integrity(dbc, m, "Counter", "Checksum", o.layout, error))
      return false;
    outgoing_.push_back(o);
    return true;
  };
  for (std::size_t i = 0; i < vehicle::kLogicalSignalCount; ++i) {
    const auto s = static_cast<LogicalSignal>(i);
    if (in(s, {LogicalSignal::kWheelSpeedLeftCmd, LogicalSignal::kWheelSpeedRightCmd,
               LogicalSignal::kDriveModeCmd}) ||
        !map.mapped(s))
      continue;
    if (!add(map[s].message, period_for(s)))
      return false;
  }
  if (const vehicle::DbcMessage* hb = dbc.find_message("Heartbeat"); hb != nullptr) {
    const auto index = static_cast<std::uint16_t>(hb - dbc.messages().data());
    if (!add(index, 100 * rcs::kNanosPerMilli))
      return false;
    for (std::size_t i = 0; i < outgoing_.size(); ++i) {
      if (outgoing_[i].message == index)
        heartbeat_ = static_cast<std::uint16_t>(i);
    }
    base_state_ = dbc.find_signal(*hb, "BaseState");
    fault_code_ = dbc.find_signal(*hb, "FaultCode");
    timeouts_signal_ = dbc.find_signal(*hb, "CommandTimeouts");
  }
  return true;
}

SimDriveBase::~SimDriveBase() {
  if (fd_ >= 0)
    ::close(fd_);
}

void SimDriveBase::set_estop(bool engaged, EStopSource source) {
  estop_ = engaged;
  estop_source_ = engaged ? source : estop_source_;
}

void SimDriveBase::receive(rcs::Nanos now) {
  std::array<std::byte, can::kWireFrameSize> wire{};
  while (::recv(fd_, wire.data(), wire.size(), MSG_DONTWAIT) == static_cast<ssize_t>(wire.size())) {
    can::CanFrame frame;
    if (!can::decode_wire(wire, now, frame) || frame.extended != command_->extended ||
        frame.id != command_->id)
      continue;
    std::array<vehicle::DecodedSignal, vehicle::kMaxSignalsPerMessage> decoded{};
    if (vehicle::decode(*dbc_, *command_, frame.data, frame.dlc, decoded) !=
            vehicle::CodecError::kNone ||
        (command_sealed_ &&
         vehicle::verify_frame(*dbc_, *command_, command_layout_, frame.data, frame.dlc,
                               command_tracker_) != vehicle::IntegrityError::kNone)) {
      ++bad_commands_;
      continue;
    }
    ++commands_;
    cmd_left_ = decoded[(*map_)[LogicalSignal::kWheelSpeedLeftCmd].signal].physical;
    cmd_right_ = decoded[(*map_)[LogicalSignal::kWheelSpeedRightCmd].signal].physical;
    // A base without a mode signal is always in velocity mode.
    cmd_mode_ =
        map_->mapped(LogicalSignal::kDriveModeCmd)
            ? static_cast<std::uint8_t>(decoded[(*map_)[LogicalSignal::kDriveModeCmd].signal].raw)
            : 1;
    last_command_ = now;
    timed_out_ = false;
  }
}

void SimDriveBase::set(LogicalSignal signal, double value) {
  const vehicle::SignalRef ref = (*map_)[signal];
  if (!ref.valid())
    return;
  for (Outgoing& o : outgoing_) {
    if (o.message == ref.message) {
      o.values[ref.signal] = value;
      return;
    }
  }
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
  set(LogicalSignal::kEncoderLeft, counts(s.left.wheel_travel_m));
  set(LogicalSignal::kEncoderRight, counts(s.right.wheel_travel_m));
  set(LogicalSignal::kWheelSpeedLeft, s.left.wheel_mps);
  set(LogicalSignal::kWheelSpeedRight, s.right.wheel_mps);
  set(LogicalSignal::kMotorCurrentLeft, s.left.current_a);
  set(LogicalSignal::kMotorCurrentRight, s.right.current_a);
  set(LogicalSignal::kBumperLeft, s.bumper_left ? 1.0 : 0.0);
  set(LogicalSignal::kBumperRight, s.bumper_right ? 1.0 : 0.0);
  set(LogicalSignal::kBumperFront, s.bumper_front ? 1.0 : 0.0);
  set(LogicalSignal::kRangeLeft, range_left_);
  set(LogicalSignal::kRangeRight, range_right_);
  set(LogicalSignal::kBatteryVoltage, voltage_);
  set(LogicalSignal::kBatteryCurrent, load);
  set(LogicalSignal::kBatteryStateOfCharge, state_of_charge_ * 100.0);
  set(LogicalSignal::kBatteryTemperature, params_.ambient_c + 0.2 * load);
  set(LogicalSignal::kMotorTemperature, motor_temperature_c_);
  set(LogicalSignal::kEstopState, estop_ ? 1.0 : 0.0);
  set(LogicalSignal::kEstopSource, static_cast<double>(estop_source_));
  if (heartbeat_ != vehicle::kNoIndex) {
    Outgoing& hb = outgoing_[heartbeat_];
    const double state = estop_ ? 3.0 : driving_ ? 2.0 : 1.0;  // Fault, Driving, Ready
    if (base_state_ != vehicle::kNoIndex)
      hb.values[base_state_] = state;
    if (fault_code_ != vehicle::kNoIndex)
      hb.values[fault_code_] = 0.0;
    if (timeouts_signal_ != vehicle::kNoIndex)
      hb.values[timeouts_signal_] = static_cast<double>(timeouts_);
  }
}

void SimDriveBase::send(Outgoing& out) {
  const vehicle::DbcMessage& message = dbc_->messages()[out.message];
  can::CanFrame frame;
  frame.id = message.id;
  frame.extended = message.extended;
  frame.dlc = message.dlc;
  vehicle::EncodeReport report;
  vehicle::encode(*dbc_, message, std::span<const double>(out.values.data(), message.signal_count),
                  frame.data, report);
  if (out.sealed) {
    vehicle::seal_frame(*dbc_, message, out.layout, out.counter, frame.data);
    out.counter = static_cast<std::uint8_t>((out.counter + 1) % vehicle::kCounterModulo);
  }
  std::array<std::byte, can::kWireFrameSize> wire{};
  can::encode_wire(frame, wire);
  if (::send(fd_, wire.data(), wire.size(), MSG_DONTWAIT | MSG_NOSIGNAL) ==
      static_cast<ssize_t>(wire.size()))
    ++frames_sent_;
  else
    ++frames_dropped_;
}

void SimDriveBase::step(rcs::Nanos now) {
  receive(now);
  // The base's own watchdog (config/vehicle.dbc): no command for 100 ms stops the wheels.
  if (!timed_out_ && now - last_command_ > params_.command_timeout) {
    timed_out_ = true;
    ++timeouts_;
  }
  driving_ = !timed_out_ && !estop_ && cmd_mode_ == 1;
  if (driving_)
    vehicle_->set_wheel_command(cmd_left_, cmd_right_);
  else
    vehicle_->set_wheel_command(0.0, 0.0);
  sense(now);
  for (Outgoing& o : outgoing_) {
    if (now < o.next_due)
      continue;
    send(o);
    o.next_due = now - o.next_due > o.period ? now + o.period : o.next_due + o.period;
  }
}

}  // namespace traverse::sim
