// The BG0 comms interface algorithm (DESIGN.md sections 1 and 5; paper section 5: the LAGR Comms
// Interface takes wheel speed commands every 20 ms): each cycle, the latest drive command through
// the limiter to wheel speeds, with the safety rules (command watchdog, supervisor stop, vehicle
// status timeout, e-stop). Plain class: no channels, no CAN, no clock; time comes in.
#pragma once

#include <cstdint>

#include "firmware_like/msg/vehicle_messages.hpp"
#include "firmware_like/rcs/time.hpp"
#include "planning/comms/drive_limiter.hpp"

namespace traverse::planning::comms {

struct CommsConfig {
  DriveLimits limits;
  rcs::Nanos command_timeout = 100 * rcs::kNanosPerMilli;  // no drive command for longer: stop
  rcs::Nanos status_timeout = 100 * rcs::kNanosPerMilli;   // no vehicle status for longer: fault
};

// The drive base's mode signal (config/vehicle.dbc DriveMode).
enum class WheelMode : std::uint8_t { kIdle = 0, kVelocity = 1, kBrake = 2 };

struct WheelCommand {
  double left_mps = 0.0;
  double right_mps = 0.0;
  WheelMode mode = WheelMode::kBrake;
};

// One cycle's inputs. "has_" false means none has ever been received.
struct CommsInputs {
  rcs::Nanos now = 0;
  bool has_command = false;
  msg::DriveCommand command;
  rcs::Nanos command_received = 0;
  bool stop_requested = false;  // supervisor stop (the node is not executing)
  bool has_status = false;
  msg::VehicleStatus status;  // decoded fields; the interface fills stamps, state and flags
  rcs::Nanos status_received = 0;
  bool estop = false;  // e-stop engaged (or in fault) as the drive base reports it
  // The operator's e-stop and pause (operator.state, docs/security.md): both hold the wheels at
  // zero at once. The e-stop latches like the drive base's; a pause ends with the operator's
  // resume.
  bool operator_estop = false;
  bool operator_pause = false;
  // The CAN controller is bus-off (an error frame said so, and neither its restart nor a status
  // frame has come since): no command reaches the base, whose own watchdog stops it, so the
  // wheels are held at zero at once and the drive resumes from zero after the restart.
  bool bus_off = false;
};

struct CommsOutput {
  WheelCommand wheels;
  msg::VehicleStatus status;
  msg::CommsState state = msg::CommsState::kStoppingWatchdog;
};

struct CommsCounters {
  std::uint64_t cycles = 0;
  std::uint32_t watchdog_trips = 0;  // entries into kStoppingWatchdog from driving
  std::uint32_t supervisor_stops = 0;
  std::uint32_t status_faults = 0;  // entries into kFaultNoStatus
  std::uint32_t estops = 0;         // e-stop engagements seen
  std::uint32_t estop_clears = 0;   // latches cleared by a fresh command
  std::uint32_t bus_offs = 0;       // entries into kFaultBusOff
};

const char* to_string(msg::CommsState state);

class CommsInterface {
 public:
  explicit CommsInterface(const CommsConfig& config = {})
      : config_(config), limiter_(config.limits) {}

  // One cycle; dt is taken from the previous cycle's `now` (0 on the first).
  CommsOutput cycle(const CommsInputs& in);

  msg::CommsState state() const { return state_; }
  const CommsCounters& counters() const { return counters_; }
  const CommsConfig& config() const { return config_; }
  WheelSpeeds wheels() const { return limiter_.current(); }

 private:
  msg::CommsState decide(const CommsInputs& in);

  CommsConfig config_;
  DriveLimiter limiter_;
  msg::CommsState state_ = msg::CommsState::kStoppingWatchdog;
  CommsCounters counters_;
  bool started_ = false;
  rcs::Nanos first_cycle_ = 0;
  rcs::Nanos last_cycle_ = 0;
  // E-stop latch: set while the base reports the e-stop, cleared by a command received after the
  // release was seen.
  bool estop_latched_ = false;
  bool estop_was_engaged_ = false;
  rcs::Nanos estop_released_at_ = 0;
};

}  // namespace traverse::planning::comms
