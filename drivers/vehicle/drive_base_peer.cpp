#include "drivers/vehicle/drive_base_peer.hpp"

#include <fcntl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <initializer_list>

#include "drivers/can/can_frame.hpp"
#include "drivers/vehicle/signal_codec.hpp"

namespace traverse::drivers::vehicle {

namespace {

bool in(LogicalSignal s, std::initializer_list<LogicalSignal> set) {
  return std::find(set.begin(), set.end(), s) != set.end();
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

bool has_integrity(const Dbc& dbc, const DbcMessage& m) {
  return dbc.find_signal(m, "Counter") != kNoIndex && dbc.find_signal(m, "Checksum") != kNoIndex;
}

}  // namespace

DriveBasePeer::~DriveBasePeer() {
  if (fd_ >= 0)
    ::close(fd_);
}

bool DriveBasePeer::configure(const Dbc& dbc, const SignalMap& map, rcs::Nanos command_timeout,
                              int fd, rcs::ConfigError& error) {
  dbc_ = &dbc;
  map_ = &map;
  command_timeout_ = command_timeout;
  fd_ = fd;
  if (fd >= 0)
    ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK);
  outgoing_.clear();

  const SignalRef cmd = map[LogicalSignal::kWheelSpeedLeftCmd];
  if (!cmd.valid() || map[LogicalSignal::kWheelSpeedRightCmd].message != cmd.message) {
    error = rcs::ConfigError{dbc.source_name(), 0, 0, "",
                             "the wheel speed commands must be mapped, in one message"};
    return false;
  }
  command_ = &dbc.messages()[cmd.message];
  command_sealed_ = has_integrity(dbc, *command_);
  if (command_sealed_ &&
      !resolve_integrity(dbc, *command_, "Counter", "Checksum", command_layout_, error))
    return false;

  // One entry per message, at the shortest cycle time of the signals it carries.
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
    const DbcMessage& m = dbc.messages()[message];
    o.sealed = has_integrity(dbc, m);
    if (o.sealed && !resolve_integrity(dbc, m, "Counter", "Checksum", o.layout, error))
      return false;
    outgoing_.push_back(o);
    return true;
  };
  for (std::size_t i = 0; i < kLogicalSignalCount; ++i) {
    const auto s = static_cast<LogicalSignal>(i);
    if (in(s, {LogicalSignal::kWheelSpeedLeftCmd, LogicalSignal::kWheelSpeedRightCmd,
               LogicalSignal::kDriveModeCmd}) ||
        !map.mapped(s))
      continue;
    if (!add(map[s].message, period_for(s)))
      return false;
  }
  if (const DbcMessage* hb = dbc.find_message("Heartbeat"); hb != nullptr) {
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

// Every signal inside the [min|max] its DBC gives it (DriveMode 15 of a 0..2 signal is no
// command a base would obey); signals without limits ([0|0]) pass.
bool DriveBasePeer::within_dbc_limits(const Dbc& dbc, const DbcMessage& message,
                                      std::span<const DecodedSignal> decoded) {
  const std::span<const DbcSignal> signals = dbc.signals_of(message);
  for (std::size_t i = 0; i < signals.size() && i < decoded.size(); ++i) {
    const DbcSignal& signal = signals[i];
    if (signal.has_limits() &&
        (decoded[i].physical < signal.minimum || decoded[i].physical > signal.maximum))
      return false;
  }
  return true;
}

void DriveBasePeer::set_estop(bool engaged, std::uint8_t source) {
  estop_ = engaged;
  estop_source_ = engaged ? source : estop_source_;
}

void DriveBasePeer::receive(rcs::Nanos now) {
  // One byte more than a frame, so a longer packet shows as one (the kernel truncates it).
  std::array<std::byte, can::kWireFrameSize + 1> wire{};
  for (;;) {
    const ssize_t n = ::recv(fd_, wire.data(), wire.size(), MSG_DONTWAIT);
    if (n <= 0)
      break;  // nothing more this step (EAGAIN), or the link is gone: the watchdog stops us
    // A packet of the wrong size is not a frame: counted, and the next one is read.
    if (n != static_cast<ssize_t>(can::kWireFrameSize)) {
      ++malformed_packets_;
      continue;
    }
    std::array<std::byte, can::kWireFrameSize> bytes{};
    std::memcpy(bytes.data(), wire.data(), bytes.size());
    can::CanFrame frame;
    if (!can::decode_wire(bytes, now, frame) || frame.extended != command_->extended ||
        frame.id != command_->id)
      continue;
    std::array<DecodedSignal, kMaxSignalsPerMessage> decoded{};
    if (decode(*dbc_, *command_, frame.data, frame.dlc, decoded) != CodecError::kNone ||
        (command_sealed_ && verify_frame(*dbc_, *command_, command_layout_, frame.data, frame.dlc,
                                         command_tracker_) != IntegrityError::kNone) ||
        !within_dbc_limits(*dbc_, *command_, decoded)) {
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
  // The base's own watchdog (config/vehicle.dbc): no command for 100 ms stops the wheels.
  if (!timed_out_ && now - last_command_ > command_timeout_) {
    timed_out_ = true;
    ++timeouts_;
  }
  driving_ = !timed_out_ && !estop_ && cmd_mode_ == 1;
}

void DriveBasePeer::set(LogicalSignal signal, double value) {
  const SignalRef ref = (*map_)[signal];
  if (!ref.valid())
    return;
  for (Outgoing& o : outgoing_) {
    if (o.message == ref.message) {
      o.values[ref.signal] = value;
      return;
    }
  }
}

void DriveBasePeer::fill_state() {
  set(LogicalSignal::kEstopState, estop_ ? 1.0 : 0.0);
  set(LogicalSignal::kEstopSource, static_cast<double>(estop_source_));
  if (heartbeat_ == kNoIndex)
    return;
  Outgoing& hb = outgoing_[heartbeat_];
  const double state = estop_ ? 3.0 : driving_ ? 2.0 : 1.0;  // Fault, Driving, Ready
  if (base_state_ != kNoIndex)
    hb.values[base_state_] = state;
  if (fault_code_ != kNoIndex)
    hb.values[fault_code_] = 0.0;
  if (timeouts_signal_ != kNoIndex)
    hb.values[timeouts_signal_] = static_cast<double>(timeouts_);
}

void DriveBasePeer::send(Outgoing& out) {
  const DbcMessage& message = dbc_->messages()[out.message];
  can::CanFrame frame;
  frame.id = message.id;
  frame.extended = message.extended;
  frame.dlc = message.dlc;
  EncodeReport report;
  encode(*dbc_, message, std::span<const double>(out.values.data(), message.signal_count),
         frame.data, report);
  if (out.sealed) {
    seal_frame(*dbc_, message, out.layout, out.counter, frame.data);
    out.counter = static_cast<std::uint8_t>((out.counter + 1) % kCounterModulo);
  }
  if (corrupt_heartbeat_ && heartbeat_ != kNoIndex && &out == &outgoing_[heartbeat_]) {
    corrupt_heartbeat_ = false;
    frame.data[out.layout.checksum_byte] ^= 0x5A;
  }
  std::array<std::byte, can::kWireFrameSize> wire{};
  can::encode_wire(frame, wire);
  if (::send(fd_, wire.data(), wire.size(), MSG_DONTWAIT | MSG_NOSIGNAL) ==
      static_cast<ssize_t>(wire.size()))
    ++frames_sent_;
  else
    ++frames_dropped_;
}

void DriveBasePeer::send_due(rcs::Nanos now) {
  fill_state();
  if (silent_)
    return;
  for (Outgoing& o : outgoing_) {
    if (now < o.next_due)
      continue;
    send(o);
    o.next_due = now - o.next_due > o.period ? now + o.period : o.next_due + o.period;
  }
}

void DriveBasePeer::send_now(LogicalSignal signal) {
  const SignalRef ref = (*map_)[signal];
  if (!ref.valid() || silent_)
    return;
  fill_state();
  for (Outgoing& o : outgoing_) {
    if (o.message == ref.message) {
      send(o);
      return;
    }
  }
}

}  // namespace traverse::drivers::vehicle
