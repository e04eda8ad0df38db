// The mapping table (DESIGN.md section 5): which DBC message and signal carries each of
// Traverse's logical vehicle signals, so another drive base is adapted by editing the DBC and
// config/vehicle_signals.toml only. Resolved at start-up into indices into the fixed tables.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/vehicle/dbc.hpp"

namespace traverse::drivers::vehicle {

enum class LogicalSignal : std::uint8_t {
  kWheelSpeedLeftCmd,
  kWheelSpeedRightCmd,
  kDriveModeCmd,
  kEncoderLeft,
  kEncoderRight,
  kWheelSpeedLeft,
  kWheelSpeedRight,
  kMotorCurrentLeft,
  kMotorCurrentRight,
  kBumperLeft,
  kBumperRight,
  kBumperFront,
  kRangeLeft,
  kRangeRight,
  kBatteryVoltage,
  kBatteryCurrent,
  kBatteryStateOfCharge,
  kBatteryTemperature,
  kMotorTemperature,
  kEstopState,
  kEstopSource,
  kCount,
};

constexpr std::size_t kLogicalSignalCount = static_cast<std::size_t>(LogicalSignal::kCount);

// The names used in config/vehicle_signals.toml, in enum order.
constexpr std::array<std::string_view, kLogicalSignalCount> kLogicalSignalNames = {
    "wheel_speed_left_cmd",
    "wheel_speed_right_cmd",
    "drive_mode_cmd",
    "encoder_left",
    "encoder_right",
    "wheel_speed_left",
    "wheel_speed_right",
    "motor_current_left",
    "motor_current_right",
    "bumper_left",
    "bumper_right",
    "bumper_front",
    "range_left",
    "range_right",
    "battery_voltage",
    "battery_current",
    "battery_state_of_charge",
    "battery_temperature",
    "motor_temperature",
    "estop_state",
    "estop_source",
};

// Without these the robot cannot be driven; the others may be absent on another drive base.
constexpr std::array<LogicalSignal, 2> kRequiredLogicalSignals = {
    LogicalSignal::kWheelSpeedLeftCmd, LogicalSignal::kWheelSpeedRightCmd};

std::string_view logical_signal_name(LogicalSignal signal);

// A resolved signal: message index into Dbc::messages(), signal position within the message.
struct SignalRef {
  std::uint16_t message = kNoIndex;
  std::uint16_t signal = kNoIndex;
  bool valid() const { return message != kNoIndex && signal != kNoIndex; }
};

// One row of the mapping table as written (start-up form).
struct SignalBinding {
  std::string logical;  // one of kLogicalSignalNames
  std::string message;
  std::string signal;
  int line = 0;  // where it was written, for errors
};

class SignalMap {
 public:
  // Start-up. Fails on an unknown logical name, a message or signal not in the DBC, a logical
  // signal bound twice, or a required one left out; `source` names the mapping file.
  bool resolve(const Dbc& dbc, std::span<const SignalBinding> bindings, const std::string& source,
               rcs::ConfigError& error);

  SignalRef operator[](LogicalSignal signal) const {
    return refs_[static_cast<std::size_t>(signal)];
  }
  bool mapped(LogicalSignal signal) const { return (*this)[signal].valid(); }

 private:
  std::array<SignalRef, kLogicalSignalCount> refs_{};
};

// The mapping for config/vehicle.dbc, the Traverse drive base.
std::vector<SignalBinding> default_signal_bindings();

// Reads config/vehicle_signals.toml: a [signals] table of logical = "Message.Signal" strings.
bool load_signal_bindings(const std::string& path, std::vector<SignalBinding>& out,
                          rcs::ConfigError& error);

// load_signal_bindings then resolve; errors point at the TOML line of the offending entry.
bool load_signal_map(const std::string& path, const Dbc& dbc, SignalMap& map,
                     rcs::ConfigError& error);

}  // namespace traverse::drivers::vehicle
