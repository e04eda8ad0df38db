#include "planning/bg0_comms/comms_node.hpp"

#include <cmath>
#include <cstring>
#include <span>

#include "drivers/vehicle/signal_codec.hpp"

namespace traverse::planning::comms {

namespace vehicle = drivers::vehicle;
using drivers::can::CanFrame;
using vehicle::LogicalSignal;

bool CommsNode::configure(const vehicle::Dbc& dbc, const vehicle::SignalMap& map,
                          rcs::ConfigError& error) {
  dbc_ = &dbc;
  map_ = &map;
  const vehicle::SignalRef left = map[LogicalSignal::kWheelSpeedLeftCmd];
  const vehicle::SignalRef right = map[LogicalSignal::kWheelSpeedRightCmd];
  if (!left.valid() || !right.valid() || left.message != right.message) {
    error.file = dbc.source_name();
    error.reason = "wheel_speed_left_cmd and wheel_speed_right_cmd must be mapped to one message";
    return false;
  }
  command_index_ = left.message;
  command_message_ = &dbc.messages()[command_index_];
  for (std::size_t i = 0; i < dbc.messages().size(); ++i) {
    const vehicle::DbcMessage& message = dbc.messages()[i];
    if (dbc.find_signal(message, "Counter") == vehicle::kNoIndex ||
        dbc.find_signal(message, "Checksum") == vehicle::kNoIndex)
      continue;
    if (!vehicle::resolve_integrity(dbc, message, "Counter", "Checksum", integrity_[i].layout,
                                    error))
      return false;
    integrity_[i].present = true;
  }
  // Bus-off, the restart and the controller's error levels as error frames (they pass no
  // filter of ours otherwise): a bus-off is its own fault, not mere silence. Kept across the
  // socket's reopens and applied when the link is adopted.
  socket_.enable_error_frames(drivers::can::kBusStateErrors);
  if (const vehicle::DbcMessage* heartbeat = dbc.find_message("Heartbeat")) {
    heartbeat_index_ = static_cast<std::uint16_t>(heartbeat - dbc.messages().data());
    base_state_signal_ = dbc.find_signal(*heartbeat, "BaseState");
    base_fault_signal_ = dbc.find_signal(*heartbeat, "FaultCode");
  }
  return true;
}

void CommsNode::accept_frame(const CanFrame& frame, rcs::Nanos now) {
  if (frame.error || frame.rtr)
    return;  // error frames are the socket's business (counters, bus state)
  std::array<vehicle::DecodedSignal, vehicle::kMaxSignalsPerMessage> decoded{};
  const vehicle::DbcMessage* message = nullptr;
  const vehicle::CodecError codec = vehicle::decode_frame(*dbc_, frame.id, frame.extended,
                                                          frame.data, frame.dlc, decoded, message);
  if (codec == vehicle::CodecError::kUnknownId) {
    ++counters_.unknown_id;
    bad_frame_this_cycle_ = true;
    return;
  }
  if (codec != vehicle::CodecError::kNone) {
    ++counters_.wrong_length;
    bad_frame_this_cycle_ = true;
    return;
  }
  const auto index = static_cast<std::uint16_t>(message - dbc_->messages().data());
  if (index == command_index_)
    return;  // our own command (a bus echo), not status
  Integrity& integrity = integrity_[index];
  if (integrity.present) {
    const vehicle::IntegrityError check = vehicle::verify_frame(
        *dbc_, *message, integrity.layout, frame.data, frame.dlc, integrity.tracker);
    if (check != vehicle::IntegrityError::kNone) {
      if (check == vehicle::IntegrityError::kBadChecksum)
        ++counters_.bad_checksum;
      else
        ++counters_.bad_counter;
      bad_frame_this_cycle_ = true;
      return;
    }
  }
  ++counters_.frames_accepted;
  bus_off_ = false;  // traffic again: the bus is back, whether or not the restart was seen
  inputs_.has_status = true;
  inputs_.status_received = now;

  msg::VehicleStatus& s = inputs_.status;
  for (std::size_t i = 0; i < vehicle::kLogicalSignalCount; ++i) {
    const auto logical = static_cast<LogicalSignal>(i);
    const vehicle::SignalRef ref = (*map_)[logical];
    if (!ref.valid() || ref.message != index || !decoded[ref.signal].present)
      continue;
    const double v = decoded[ref.signal].physical;
    const auto bit = [&](std::uint8_t mask) {
      s.bumper_bits =
          static_cast<std::uint8_t>(v != 0.0 ? (s.bumper_bits | mask) : (s.bumper_bits & ~mask));
    };
    switch (logical) {
      case LogicalSignal::kEncoderLeft:
        s.encoder_left = static_cast<std::int32_t>(decoded[ref.signal].raw);
        break;
      case LogicalSignal::kEncoderRight:
        s.encoder_right = static_cast<std::int32_t>(decoded[ref.signal].raw);
        break;
      case LogicalSignal::kWheelSpeedLeft:
        s.wheel_speed_left_mps = v;
        break;
      case LogicalSignal::kWheelSpeedRight:
        s.wheel_speed_right_mps = v;
        break;
      case LogicalSignal::kMotorCurrentLeft:
        s.motor_current_left_a = v;
        break;
      case LogicalSignal::kMotorCurrentRight:
        s.motor_current_right_a = v;
        break;
      case LogicalSignal::kBumperLeft:
        bit(msg::kBumperLeft);
        break;
      case LogicalSignal::kBumperRight:
        bit(msg::kBumperRight);
        break;
      case LogicalSignal::kBumperFront:
        bit(msg::kBumperFront);
        break;
      case LogicalSignal::kRangeLeft:
        s.range_left_m = v;
        break;
      case LogicalSignal::kRangeRight:
        s.range_right_m = v;
        break;
      case LogicalSignal::kBatteryVoltage:
        s.battery_voltage_v = v;
        break;
      case LogicalSignal::kBatteryCurrent:
        s.battery_current_a = v;
        break;
      case LogicalSignal::kBatteryStateOfCharge:
        s.battery_soc_pct = v;
        break;
      case LogicalSignal::kBatteryTemperature:
        s.battery_temperature_c = v;
        break;
      case LogicalSignal::kMotorTemperature:
        s.motor_temperature_c = v;
        break;
      case LogicalSignal::kEstopState:
        s.estop_state = static_cast<std::uint8_t>(decoded[ref.signal].raw);
        // Engaged and Fault both cut the motors: anything but Released stops at once.
        inputs_.estop = s.estop_state != 0;
        break;
      case LogicalSignal::kEstopSource:
        s.estop_source = static_cast<std::uint8_t>(decoded[ref.signal].raw);
        break;
      default:
        break;
    }
  }
  if (index == heartbeat_index_) {
    if (base_state_signal_ != vehicle::kNoIndex)
      s.base_state = static_cast<std::uint8_t>(decoded[base_state_signal_].raw);
    if (base_fault_signal_ != vehicle::kNoIndex)
      s.base_fault_code = static_cast<std::uint32_t>(decoded[base_fault_signal_].raw);
  }
}

void CommsNode::receive_frames(rcs::Nanos now) {
  socket_.poll(now);
  for (int i = 0; i < kMaxFramesPerCycle; ++i) {
    CanFrame frame;
    const drivers::can::ReadResult result = socket_.read(frame, now);
    if (result.status == drivers::can::ReadStatus::kFrame && frame.error) {
      // Decoded by the socket (counters, bus state, closing for a reopen); the bus-off lasts
      // until the controller reports its restart or status comes again.
      const drivers::can::ErrorFrameInfo& info = socket_.last_error_frame();
      if (info.bus_off)
        bus_off_ = true;
      else if (info.restarted)
        bus_off_ = false;
    } else if (result.status == drivers::can::ReadStatus::kFrame) {
      accept_frame(frame, now);
    } else if (result.status == drivers::can::ReadStatus::kError) {
      bad_frame_this_cycle_ = true;  // malformed datagram; counted by the socket
    } else {
      break;
    }
  }
}

void CommsNode::send_wheels(const WheelCommand& wheels) {
  const vehicle::DbcMessage& message = *command_message_;
  std::array<double, vehicle::kMaxSignalsPerMessage> values{};
  values[(*map_)[LogicalSignal::kWheelSpeedLeftCmd].signal] = wheels.left_mps;
  values[(*map_)[LogicalSignal::kWheelSpeedRightCmd].signal] = wheels.right_mps;
  if (map_->mapped(LogicalSignal::kDriveModeCmd))
    values[(*map_)[LogicalSignal::kDriveModeCmd].signal] = static_cast<double>(wheels.mode);
  CanFrame frame;
  frame.id = message.id;
  frame.extended = message.extended;
  frame.dlc = message.dlc;
  vehicle::EncodeReport report;
  vehicle::encode(*dbc_, message, std::span<const double>(values.data(), message.signal_count),
                  frame.data, report);
  counters_.encode_clamped += report.clamped_to_limits + report.clamped_to_raw;
  const Integrity& integrity = integrity_[command_index_];
  if (integrity.present) {
    vehicle::seal_frame(*dbc_, message, integrity.layout, tx_counter_, frame.data);
    tx_counter_ = static_cast<std::uint8_t>((tx_counter_ + 1) % vehicle::kCounterModulo);
  }
  const drivers::can::SubmitStatus submitted = tx_.submit(frame);
  if (submitted == drivers::can::SubmitStatus::kFull ||
      submitted == drivers::can::SubmitStatus::kInvalid)
    ++counters_.tx_dropped;
  const std::uint64_t dropped_before = tx_.counters().dropped_on_error;
  const drivers::can::FlushResult flushed = tx_.flush(socket_);
  counters_.frames_sent += flushed.sent;
  counters_.tx_dropped +=
      static_cast<std::uint32_t>(tx_.counters().dropped_on_error - dropped_before);
}

void CommsNode::always(const rcs::CycleContext& context) {
  const rcs::Nanos now = context.now;
  bad_frame_this_cycle_ = false;
  receive_frames(now);
  msg::DriveCommand command;
  if (commands_in_.read(command).is_new()) {
    inputs_.has_command = true;
    inputs_.command = command;
    inputs_.command_received = now;
    ++counters_.commands_received;
  }
  operator_in_.read(operator_);  // latest value: an e-stop stays until the link node clears it
  inputs_.operator_estop = operator_.estop != 0;
  inputs_.operator_pause = operator_.paused != 0;
  inputs_.now = now;
  inputs_.stop_requested = state() != rcs::NodeState::kExec;
  inputs_.bus_off = bus_off_;
  inputs_.status.fault_flags = 0;
  if (bad_frame_this_cycle_)
    inputs_.status.fault_flags |= msg::kFaultBadFrames;
  if (!socket_.is_open())
    inputs_.status.fault_flags |= msg::kFaultCanClosed;
  inputs_.status.bad_frames = counters_.unknown_id + counters_.wrong_length +
                              counters_.bad_checksum + counters_.bad_counter;

  const std::uint32_t dropped_before = counters_.tx_dropped;
  const CommsOutput out = interface_.cycle(inputs_);
  if (command_message_ != nullptr)
    send_wheels(out.wheels);
  last_wheels_ = out.wheels;
  last_published_ = out.status;
  if (counters_.tx_dropped != dropped_before)
    last_published_.fault_flags |= msg::kFaultTxDropped;
  if (status_out_.valid())
    status_out_.write(last_published_);
}

rcs::NodeState CommsNode::execute(const rcs::CycleContext&) {
  // Faults are reported in VehicleStatus and the error code; the node keeps executing so that it
  // recovers when the base answers again.
  // 1: no vehicle status, 2: bus-off (both degrade the module in the supervisor's eyes).
  const msg::CommsState state = interface_.state();
  set_error_code(state == msg::CommsState::kFaultNoStatus ? 1u
                 : state == msg::CommsState::kFaultBusOff ? 2u
                                                          : 0u);
  return rcs::NodeState::kExec;
}

void CommsNode::fill_module_status(std::uint8_t (&bytes)[rcs::kModuleStatusBytes]) {
  // Layout: state, then counters (little-endian as in memory): watchdog trips, status faults,
  // e-stops, bad frames.
  std::memset(bytes, 0, sizeof bytes);
  bytes[0] = static_cast<std::uint8_t>(interface_.state());
  const CommsCounters& c = interface_.counters();
  const std::uint32_t words[4] = {c.watchdog_trips, c.status_faults, c.estops,
                                  last_published_.bad_frames};
  std::memcpy(bytes + 4, words, sizeof words);
}

}  // namespace traverse::planning::comms
