// Messages of the BG0 comms interface (DESIGN.md section 1; paper section 5: the LAGR Comms
// Interface takes wheel speed commands every 20 ms): the drive command BG1 sends down and the
// vehicle status the comms interface publishes to every module. Fixed layout, sizes asserted.
#pragma once

#include <cstdint>

#include "firmware_like/msg/field_info.hpp"

namespace traverse::msg {

// What BG1 asks for. kStop ramps to zero with the normal limits (a planned stop, not a fault).
enum class DriveMode : std::uint8_t { kStop = 0, kVelocity = 1 };

struct DriveCommand {
  static constexpr std::uint16_t kTypeId = 110;
  static constexpr const char* kTypeName = "DriveCommand";
  std::int64_t stamp_ns = 0;
  std::uint64_t sequence = 0;
  double speed_mps = 0.0;        // forward positive
  double turn_rate_rad_s = 0.0;  // counter-clockwise (left turn) positive
  DriveMode mode = DriveMode::kStop;
  std::uint8_t reserved[7] = {};
};
static_assert(sizeof(DriveCommand) == 40);

template <>
struct MessageFields<DriveCommand> {
  static constexpr const char* kName = DriveCommand::kTypeName;
  static constexpr FieldInfo kFields[] = {
      TRAVERSE_MSG_FIELD(DriveCommand, stamp_ns, "ns", "cycle of BG1 that wrote it"),
      TRAVERSE_MSG_FIELD(DriveCommand, sequence, "", "increments with every command"),
      TRAVERSE_MSG_FIELD(DriveCommand, speed_mps, "m/s", "forward speed, forward positive"),
      TRAVERSE_MSG_FIELD(DriveCommand, turn_rate_rad_s, "rad/s",
                         "turn rate, counter-clockwise (left turn) positive"),
      TRAVERSE_MSG_FIELD(DriveCommand, mode, "", "DriveMode: 0 stop (ramp to zero), 1 velocity"),
      TRAVERSE_MSG_FIELD(DriveCommand, reserved, "", "zero"),
  };
};
static_assert(layout_complete<DriveCommand>());

// The comms interface's state, as published in VehicleStatus::comms_state.
enum class CommsState : std::uint8_t {
  kDriving = 0,
  kStoppingWatchdog = 1,    // no drive command within the timeout (or none yet)
  kStoppingSupervisor = 2,  // the supervisor stopped the node
  kFaultNoStatus = 3,       // no vehicle status within the timeout
  kEstop = 4,               // e-stop engaged, or released but not yet re-commanded
  kOperatorPause = 5,       // the operator paused the vehicle (operator.state): wheels at zero
  kFaultBusOff = 6,         // the CAN controller is bus-off: nothing reaches the base, wheels zero
};

// Bits of VehicleStatus::bumper_bits.
constexpr std::uint8_t kBumperLeft = 1u << 0;
constexpr std::uint8_t kBumperRight = 1u << 1;
constexpr std::uint8_t kBumperFront = 1u << 2;

// Bits of VehicleStatus::fault_flags.
constexpr std::uint32_t kFaultNoStatus = 1u << 0;   // vehicle status timed out
constexpr std::uint32_t kFaultNoCommand = 1u << 1;  // drive command timed out
constexpr std::uint32_t kFaultEstop = 1u << 2;      // e-stop engaged or latched
constexpr std::uint32_t kFaultBadFrames = 1u << 3;  // bad frames were dropped this cycle
constexpr std::uint32_t kFaultCanClosed = 1u << 4;  // the CAN socket is closed (reopening)
constexpr std::uint32_t kFaultTxDropped = 1u << 5;  // the wheel command could not be queued
constexpr std::uint32_t kFaultBusOff = 1u << 6;     // bus-off seen, no restart or status since

struct VehicleStatus {
  static constexpr std::uint16_t kTypeId = 111;
  static constexpr const char* kTypeName = "VehicleStatus";
  std::int64_t stamp_ns = 0;          // cycle that published it
  std::int64_t received_ns = 0;       // last frame from the drive base (0: none yet)
  std::int64_t status_age_ns = 0;     // stamp - received; -1 when nothing was received yet
  double wheel_speed_left_mps = 0.0;  // measured
  double wheel_speed_right_mps = 0.0;
  double commanded_left_mps = 0.0;  // what the comms interface sent this cycle
  double commanded_right_mps = 0.0;
  double motor_current_left_a = 0.0;
  double motor_current_right_a = 0.0;
  double range_left_m = 0.0;  // infrared
  double range_right_m = 0.0;
  double battery_voltage_v = 0.0;
  double battery_current_a = 0.0;
  double battery_soc_pct = 0.0;
  double battery_temperature_c = 0.0;
  double motor_temperature_c = 0.0;
  std::int32_t encoder_left = 0;  // counts since power-up, wrapping
  std::int32_t encoder_right = 0;
  std::uint32_t fault_flags = 0;  // kFault* bits
  std::uint32_t bad_frames = 0;   // dropped since start-up (checksum, counter, length, unknown id)
  std::uint8_t bumper_bits = 0;   // kBumper* bits
  std::uint8_t estop_state = 0;   // as the DBC: 0 released, 1 engaged, 2 fault
  std::uint8_t estop_source = 0;
  CommsState comms_state = CommsState::kStoppingWatchdog;
  std::uint8_t base_state = 0;  // drive-base heartbeat BaseState
  std::uint8_t reserved[3] = {};
  std::uint32_t base_fault_code = 0;
  std::uint32_t reserved2 = 0;
};
static_assert(sizeof(VehicleStatus) == 160);

template <>
struct MessageFields<VehicleStatus> {
  static constexpr const char* kName = VehicleStatus::kTypeName;
  static constexpr FieldInfo kFields[] = {
      TRAVERSE_MSG_FIELD(VehicleStatus, stamp_ns, "ns",
                         "cycle of the comms interface that published it"),
      TRAVERSE_MSG_FIELD(VehicleStatus, received_ns, "ns",
                         "last frame from the drive base, 0 before the first"),
      TRAVERSE_MSG_FIELD(VehicleStatus, status_age_ns, "ns",
                         "stamp minus received, -1 before the first frame"),
      TRAVERSE_MSG_FIELD(VehicleStatus, wheel_speed_left_mps, "m/s", "measured left wheel speed"),
      TRAVERSE_MSG_FIELD(VehicleStatus, wheel_speed_right_mps, "m/s", "measured right wheel speed"),
      TRAVERSE_MSG_FIELD(VehicleStatus, commanded_left_mps, "m/s",
                         "left wheel speed sent this cycle"),
      TRAVERSE_MSG_FIELD(VehicleStatus, commanded_right_mps, "m/s",
                         "right wheel speed sent this cycle"),
      TRAVERSE_MSG_FIELD(VehicleStatus, motor_current_left_a, "A", "left motor current"),
      TRAVERSE_MSG_FIELD(VehicleStatus, motor_current_right_a, "A", "right motor current"),
      TRAVERSE_MSG_FIELD(VehicleStatus, range_left_m, "m", "left infrared range"),
      TRAVERSE_MSG_FIELD(VehicleStatus, range_right_m, "m", "right infrared range"),
      TRAVERSE_MSG_FIELD(VehicleStatus, battery_voltage_v, "V", "battery voltage"),
      TRAVERSE_MSG_FIELD(VehicleStatus, battery_current_a, "A", "battery current"),
      TRAVERSE_MSG_FIELD(VehicleStatus, battery_soc_pct, "%", "battery state of charge"),
      TRAVERSE_MSG_FIELD(VehicleStatus, battery_temperature_c, "degC", "battery temperature"),
      TRAVERSE_MSG_FIELD(VehicleStatus, motor_temperature_c, "degC", "motor temperature"),
      TRAVERSE_MSG_FIELD(VehicleStatus, encoder_left, "count",
                         "left encoder counts since power-up, wrapping"),
      TRAVERSE_MSG_FIELD(VehicleStatus, encoder_right, "count",
                         "right encoder counts since power-up, wrapping"),
      TRAVERSE_MSG_FIELD(VehicleStatus, fault_flags, "",
                         "kFault* bits: 1 no status, 2 no command, 4 e-stop, 8 bad frames, 16 CAN "
                         "closed, 32 tx dropped, 64 bus-off"),
      TRAVERSE_MSG_FIELD(VehicleStatus, bad_frames, "count",
                         "frames dropped since start-up (checksum, counter, length, unknown id)"),
      TRAVERSE_MSG_FIELD(VehicleStatus, bumper_bits, "", "kBumper* bits: 1 left, 2 right, 4 front"),
      TRAVERSE_MSG_FIELD(VehicleStatus, estop_state, "",
                         "as the DBC: 0 released, 1 engaged, 2 fault"),
      TRAVERSE_MSG_FIELD(VehicleStatus, estop_source, "", "as the DBC"),
      TRAVERSE_MSG_FIELD(
          VehicleStatus, comms_state, "",
          "CommsState: 0 driving, 1 watchdog stop, 2 supervisor stop, 3 no status, 4 e-stop, "
          "5 operator pause, 6 bus-off"),
      TRAVERSE_MSG_FIELD(VehicleStatus, base_state, "", "drive-base heartbeat BaseState"),
      TRAVERSE_MSG_FIELD(VehicleStatus, reserved, "", "zero"),
      TRAVERSE_MSG_FIELD(VehicleStatus, base_fault_code, "", "drive-base fault code"),
      TRAVERSE_MSG_FIELD(VehicleStatus, reserved2, "", "zero"),
  };
};
static_assert(layout_complete<VehicleStatus>());

}  // namespace traverse::msg
