// Messages of the BG0 comms interface (DESIGN.md section 1; paper section 5: the LAGR Comms
// Interface takes wheel speed commands every 20 ms): the drive command BG1 sends down and the
// vehicle status the comms interface publishes to every module. Fixed layout, sizes asserted.
#pragma once

#include <cstdint>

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

// The comms interface's state, as published in VehicleStatus::comms_state.
enum class CommsState : std::uint8_t {
  kDriving = 0,
  kStoppingWatchdog = 1,    // no drive command within the timeout (or none yet)
  kStoppingSupervisor = 2,  // the supervisor stopped the node
  kFaultNoStatus = 3,       // no vehicle status within the timeout
  kEstop = 4,               // e-stop engaged, or released but not yet re-commanded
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

}  // namespace traverse::msg
