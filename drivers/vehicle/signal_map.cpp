// Mapping table: logical vehicle signals to DBC (message, signal), resolved at start-up.
#include "drivers/vehicle/signal_map.hpp"

namespace traverse::drivers::vehicle {

std::string_view logical_signal_name(LogicalSignal signal) {
  const auto i = static_cast<std::size_t>(signal);
  return i < kLogicalSignalCount ? kLogicalSignalNames[i] : std::string_view("?");
}

bool SignalMap::resolve(const Dbc& dbc, std::span<const SignalBinding> bindings,
                        const std::string& source, rcs::ConfigError& error) {
  std::array<SignalRef, kLogicalSignalCount> refs{};
  for (const SignalBinding& b : bindings) {
    const auto fail = [&](std::string reason) {
      error = rcs::ConfigError{source, b.line, b.line > 0 ? 1 : 0, b.logical, std::move(reason)};
      return false;
    };
    std::size_t logical = kLogicalSignalCount;
    for (std::size_t i = 0; i < kLogicalSignalCount; ++i)
      if (kLogicalSignalNames[i] == b.logical)
        logical = i;
    if (logical == kLogicalSignalCount)
      return fail("not a logical vehicle signal of Traverse");
    if (refs[logical].valid())
      return fail("mapped twice");
    const DbcMessage* m = dbc.find_message(b.message);
    if (m == nullptr)
      return fail("message '" + b.message + "' is not in " + dbc.source_name());
    const std::uint16_t s = dbc.find_signal(*m, b.signal);
    if (s == kNoIndex)
      return fail("message '" + b.message + "' has no signal '" + b.signal + "' in " +
                  dbc.source_name());
    refs[logical] = SignalRef{static_cast<std::uint16_t>(m - dbc.messages().data()), s};
  }
  for (LogicalSignal r : kRequiredLogicalSignals) {
    if (!refs[static_cast<std::size_t>(r)].valid()) {
      error = rcs::ConfigError{source, 0, 0, std::string(logical_signal_name(r)),
                               "required logical signal is not mapped"};
      return false;
    }
  }
  refs_ = refs;
  return true;
}

std::vector<SignalBinding> default_signal_bindings() {
  return {
      {"wheel_speed_left_cmd", "WheelSpeedCommand", "LeftSpeedCmd", 0},
      {"wheel_speed_right_cmd", "WheelSpeedCommand", "RightSpeedCmd", 0},
      {"drive_mode_cmd", "WheelSpeedCommand", "DriveMode", 0},
      {"encoder_left", "WheelEncoders", "EncoderLeft", 0},
      {"encoder_right", "WheelEncoders", "EncoderRight", 0},
      {"wheel_speed_left", "WheelSpeeds", "LeftSpeed", 0},
      {"wheel_speed_right", "WheelSpeeds", "RightSpeed", 0},
      {"motor_current_left", "MotorCurrents", "LeftCurrent", 0},
      {"motor_current_right", "MotorCurrents", "RightCurrent", 0},
      {"bumper_left", "BumperRange", "BumperLeft", 0},
      {"bumper_right", "BumperRange", "BumperRight", 0},
      {"bumper_front", "BumperRange", "BumperCenter", 0},
      {"range_left", "BumperRange", "RangeLeft", 0},
      {"range_right", "BumperRange", "RangeRight", 0},
      {"battery_voltage", "Battery", "BatteryVoltage", 0},
      {"battery_current", "Battery", "BatteryCurrent", 0},
      {"battery_state_of_charge", "Battery", "StateOfCharge", 0},
      {"battery_temperature", "Temperatures", "BatteryTemperature", 0},
      {"motor_temperature", "Temperatures", "MotorTemperature", 0},
      {"estop_state", "EStop", "EStopState", 0},
      {"estop_source", "EStop", "EStopSource", 0},
  };
}

bool load_signal_bindings(const std::string& path, std::vector<SignalBinding>& out,
                          rcs::ConfigError& error) {
  rcs::ConfigDocument doc;
  if (!doc.load_file(path, error))
    return false;
  const rcs::ConfigTable root = doc.root();
  constexpr std::array<std::string_view, 1> kRootKeys = {"signals"};
  rcs::ConfigTable signals;
  if (!root.check_keys(kRootKeys, error) || !root.required_table("signals", signals, error) ||
      !signals.check_keys(kLogicalSignalNames, error))
    return false;
  std::vector<SignalBinding> bindings;
  for (std::string_view name : kLogicalSignalNames) {
    std::string text;
    if (!signals.optional_string(name, text, error))
      return false;
    if (!signals.has(name))
      continue;
    const std::size_t dot = text.find('.');
    if (dot == std::string::npos || dot == 0 || dot + 1 == text.size() ||
        text.find('.', dot + 1) != std::string::npos) {
      error = signals.error_at(name, "expected \"Message.Signal\", got \"" + text + "\"");
      return false;
    }
    bindings.push_back(SignalBinding{std::string(name), text.substr(0, dot), text.substr(dot + 1),
                                     signals.line_of(name)});
  }
  out = std::move(bindings);
  return true;
}

bool load_signal_map(const std::string& path, const Dbc& dbc, SignalMap& map,
                     rcs::ConfigError& error) {
  std::vector<SignalBinding> bindings;
  if (!load_signal_bindings(path, bindings, error))
    return false;
  return map.resolve(dbc, bindings, path, error);
}

}  // namespace traverse::drivers::vehicle
