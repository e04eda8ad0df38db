// The simulated drive base (DESIGN.md sections 5 and 8): the physics behind the drive base's side
// of the vehicle protocol. The protocol itself (wheel speed commands with counter, checksum and
// the 100 ms watchdog; every status message at its DBC cycle time; the sealed heartbeat) is the
// one drive-base peer, drivers/vehicle/drive_base_peer.hpp, which the comms tests drive with ideal
// wheels. This class applies the commands to the VehicleModel and fills the messages with what
// the vehicle senses: encoder counts, wheel speeds, motor currents, bumpers, infrared ranges
// (rays into the world), battery, temperatures and the e-stop. step() never allocates.
#pragma once

#include <cstdint>

#include "drivers/vehicle/dbc.hpp"
#include "drivers/vehicle/drive_base_peer.hpp"
#include "drivers/vehicle/signal_map.hpp"
#include "firmware_like/rcs/time.hpp"
#include "sim/vehicle/vehicle_model.hpp"
#include "sim/world/world.hpp"

namespace traverse::sim {

struct DriveBaseParams {
  double counts_per_metre = 2000.0;  // encoder counts per metre of wheel surface travel
  rcs::Nanos command_timeout = 100 * rcs::kNanosPerMilli;
  double ir_height_m = 0.3;      // infrared sensors above the ground...
  double ir_lateral_m = 0.2;     // ...this far left and right of the axis, at the bumper
  double ir_max_range_m = 10.0;  // reported when nothing is seen
  double battery_capacity_ah = 20.0;
  double battery_resistance_ohm = 0.04;
  double electronics_current_a = 1.5;
  double ambient_c = 20.0;
};

enum class EStopSource : std::uint8_t {
  kNone,
  kButton,
  kRemote,
  kCommandTimeout,
  kSoftware,
  kBumper
};

class SimDriveBase {
 public:
  // Start-up: `fd` is our end (made non-blocking; closed by the destructor). The DBC, the map,
  // the vehicle and the world must outlive this object.
  bool configure(const drivers::vehicle::Dbc& dbc, const drivers::vehicle::SignalMap& map,
                 const DriveBaseParams& params, int fd, VehicleModel& vehicle, const World& world,
                 rcs::ConfigError& error);

  // Call once per vehicle step, before VehicleModel::step: drains received commands, applies
  // the current one to the vehicle (or zero), then sends every message that is due at `now`.
  void step(rcs::Nanos now);

  void set_estop(bool engaged, EStopSource source = EStopSource::kButton) {
    peer_.set_estop(engaged, static_cast<std::uint8_t>(source));
  }

  double commanded_left() const { return peer_.commanded_left(); }
  double commanded_right() const { return peer_.commanded_right(); }
  std::uint8_t commanded_mode() const { return peer_.commanded_mode(); }
  bool driving() const { return peer_.driving(); }
  double range_left() const { return range_left_; }
  double range_right() const { return range_right_; }
  double battery_voltage() const { return voltage_; }
  std::uint32_t commands_seen() const { return peer_.commands_seen(); }
  std::uint32_t bad_commands() const { return peer_.bad_commands(); }
  std::uint32_t command_timeouts() const { return peer_.command_timeouts(); }
  std::uint64_t frames_sent() const { return peer_.frames_sent(); }
  std::uint64_t frames_dropped() const { return peer_.frames_dropped(); }

 private:
  void sense(rcs::Nanos now);

  drivers::vehicle::DriveBasePeer peer_;
  DriveBaseParams params_;
  VehicleModel* vehicle_ = nullptr;
  const World* world_ = nullptr;

  rcs::Nanos last_sense_ = 0;
  bool sensed_ = false;
  double range_left_ = 10.0;
  double range_right_ = 10.0;
  double voltage_ = 25.2;
  double state_of_charge_ = 1.0;
  double motor_temperature_c_ = 20.0;
};

}  // namespace traverse::sim
