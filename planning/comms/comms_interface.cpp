#include "planning/comms/comms_interface.hpp"

namespace traverse::planning::comms {

const char* to_string(msg::CommsState state) {
  switch (state) {
    case msg::CommsState::kDriving:
      return "driving";
    case msg::CommsState::kStoppingWatchdog:
      return "stopping (no command)";
    case msg::CommsState::kStoppingSupervisor:
      return "stopping (supervisor)";
    case msg::CommsState::kFaultNoStatus:
      return "fault (no vehicle status)";
    case msg::CommsState::kEstop:
      return "e-stop";
    case msg::CommsState::kOperatorPause:
      return "paused (operator)";
    case msg::CommsState::kFaultBusOff:
      return "fault (CAN bus-off)";
  }
  return "?";
}

msg::CommsState CommsInterface::decide(const CommsInputs& in) {
  // E-stop first: it latches, and only a command received after the release clears it, so a
  // released e-stop never restarts the wheels on a command the planner sent before it. The
  // operator's e-stop is one more source of the same e-stop.
  const bool estop = in.estop || in.operator_estop;
  if (estop) {
    if (!estop_was_engaged_)
      ++counters_.estops;
    estop_was_engaged_ = true;
    estop_latched_ = true;
  } else if (estop_was_engaged_) {
    estop_was_engaged_ = false;
    estop_released_at_ = in.now;
  }
  if (estop_latched_ && !estop && in.has_command && in.command_received > estop_released_at_) {
    estop_latched_ = false;
    ++counters_.estop_clears;
  }
  if (estop_latched_)
    return msg::CommsState::kEstop;
  if (in.operator_pause)
    return msg::CommsState::kOperatorPause;
  if (in.bus_off)
    return msg::CommsState::kFaultBusOff;

  // Silence counts from the first cycle, so a base that never answers faults too.
  const rcs::Nanos status_since = in.has_status ? in.status_received : first_cycle_;
  if (in.now - status_since > config_.status_timeout)
    return msg::CommsState::kFaultNoStatus;
  if (in.stop_requested)
    return msg::CommsState::kStoppingSupervisor;
  if (!in.has_command || in.now - in.command_received > config_.command_timeout)
    return msg::CommsState::kStoppingWatchdog;
  return msg::CommsState::kDriving;
}

CommsOutput CommsInterface::cycle(const CommsInputs& in) {
  if (!started_) {
    started_ = true;
    first_cycle_ = in.now;
    last_cycle_ = in.now;
  }
  const double dt = rcs::to_seconds(in.now > last_cycle_ ? in.now - last_cycle_ : 0);
  last_cycle_ = in.now;
  ++counters_.cycles;

  const msg::CommsState previous = state_;
  state_ = decide(in);
  if (state_ != previous) {
    if (state_ == msg::CommsState::kStoppingWatchdog && previous == msg::CommsState::kDriving)
      ++counters_.watchdog_trips;
    if (state_ == msg::CommsState::kStoppingSupervisor)
      ++counters_.supervisor_stops;
    if (state_ == msg::CommsState::kFaultNoStatus)
      ++counters_.status_faults;
    if (state_ == msg::CommsState::kFaultBusOff)
      ++counters_.bus_offs;
  }

  CommsOutput out;
  out.state = state_;
  switch (state_) {
    case msg::CommsState::kEstop:
    case msg::CommsState::kOperatorPause:
    case msg::CommsState::kFaultBusOff:
      limiter_.halt();
      break;
    case msg::CommsState::kDriving:
      if (in.command.mode == msg::DriveMode::kVelocity)
        limiter_.step(in.command.speed_mps, in.command.turn_rate_rad_s, dt);
      else
        limiter_.step(0.0, 0.0, dt);
      break;
    default:
      limiter_.stop_step(dt);
      break;
  }
  const WheelSpeeds wheels = limiter_.current();
  out.wheels.left_mps = wheels.left_mps;
  out.wheels.right_mps = wheels.right_mps;
  // Brake holds the wheels once a stop has reached zero; while ramping, velocity mode follows it.
  const bool stopping = state_ != msg::CommsState::kDriving;
  out.wheels.mode = (stopping && limiter_.stopped()) ? WheelMode::kBrake : WheelMode::kVelocity;

  msg::VehicleStatus& status = out.status;
  if (in.has_status)
    status = in.status;
  status.stamp_ns = in.now;
  status.received_ns = in.has_status ? in.status_received : 0;
  status.status_age_ns = in.has_status ? in.now - in.status_received : -1;
  status.commanded_left_mps = wheels.left_mps;
  status.commanded_right_mps = wheels.right_mps;
  status.comms_state = state_;
  std::uint32_t flags = status.fault_flags;  // the caller may have set CAN-level flags
  if (state_ == msg::CommsState::kFaultNoStatus)
    flags |= msg::kFaultNoStatus;
  if (!in.has_command || in.now - in.command_received > config_.command_timeout)
    flags |= msg::kFaultNoCommand;
  if (state_ == msg::CommsState::kEstop)
    flags |= msg::kFaultEstop;
  if (in.bus_off)
    flags |= msg::kFaultBusOff;
  status.fault_flags = flags;
  return out;
}

}  // namespace traverse::planning::comms
