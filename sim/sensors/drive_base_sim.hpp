// The simulated drive base (DESIGN.md sections 5 and 8): the physics-backed peer of the
// controller's comms interface, speaking config/vehicle.dbc over a CAN file descriptor (a raw CAN
// socket, or a socketpair carrying struct can_frame in tests). It reads wheel speed commands
// (counter and checksum checked, 100 ms watchdog) into the VehicleModel and answers with encoder
// counts, wheel speeds, motor currents, bumpers, infrared ranges (rays into the world), battery,
// temperatures, e-stop and a sealed heartbeat, each at its DBC cycle time. Messages and signals
// are found through the logical signal map (config/vehicle_signals.toml), so another base's DBC
// works unchanged. step() never allocates.
#pragma once

#include <array>
#include <cstdint>

#include "drivers/vehicle/dbc.hpp"
#include "drivers/vehicle/frame_integrity.hpp"
#include "drivers/vehicle/signal_map.hpp"
#include "firmware_like/rcs/static_vector.hpp"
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
  ~SimDriveBase();

  // Call once per vehicle step, before VehicleModel::step: drains received commands, applies
  // the current one to the vehicle (or zero), then sends every message that is due at `now`.
  void step(rcs::Nanos now);

  void set_estop(bool engaged, EStopSource source = EStopSource::kButton);

  double commanded_left() const { return cmd_left_; }
  double commanded_right() const { return cmd_right_; }
  std::uint8_t commanded_mode() const { return cmd_mode_; }
  bool driving() const { return driving_; }
  double range_left() const { return range_left_; }
  double range_right() const { return range_right_; }
  double battery_voltage() const { return voltage_; }
  std::uint32_t commands_seen() const { return commands_; }
  std::uint32_t bad_commands() const { return bad_commands_; }
  std::uint32_t command_timeouts() const { return timeouts_; }
  std::uint64_t frames_sent() const { return frames_sent_; }
  std::uint64_t frames_dropped() const { return frames_dropped_; }

 private:
  struct Outgoing {
    std::uint16_t message = drivers::vehicle::kNoIndex;  // into Dbc::messages()
    rcs::Nanos period = 0;
    rcs::Nanos next_due = 0;
    bool sealed = false;
    drivers::vehicle::IntegrityLayout layout;
    std::uint8_t counter = 0;
    std::array<double, drivers::vehicle::kMaxSignalsPerMessage> values{};
  };

  void receive(rcs::Nanos now);
  void sense(rcs::Nanos now);
  void set(drivers::vehicle::LogicalSignal signal, double value);
  void send(Outgoing& out);

  const drivers::vehicle::Dbc* dbc_ = nullptr;
  const drivers::vehicle::SignalMap* map_ = nullptr;
  DriveBaseParams params_;
  VehicleModel* vehicle_ = nullptr;
  const World* world_ = nullptr;
  int fd_ = -1;
  const drivers::vehicle::DbcMessage* command_ = nullptr;
  bool command_sealed_ = false;
  drivers::vehicle::IntegrityLayout command_layout_;
  drivers::vehicle::CounterTracker command_tracker_;
  rcs::StaticVector<Outgoing, drivers::vehicle::kMaxMessages> outgoing_;
  std::uint16_t heartbeat_ = drivers::vehicle::kNoIndex;   // position in outgoing_
  std::uint16_t base_state_ = drivers::vehicle::kNoIndex;  // signal positions in the heartbeat
  std::uint16_t fault_code_ = drivers::vehicle::kNoIndex;
  std::uint16_t timeouts_signal_ = drivers::vehicle::kNoIndex;

  bool estop_ = false;
  EStopSource estop_source_ = EStopSource::kNone;
  bool timed_out_ = true;
  bool driving_ = false;
  rcs::Nanos last_command_ = 0;
  rcs::Nanos last_sense_ = 0;
  bool sensed_ = false;
  double cmd_left_ = 0.0;
  double cmd_right_ = 0.0;
  std::uint8_t cmd_mode_ = 0;
  double range_left_ = 10.0;
  double range_right_ = 10.0;
  double voltage_ = 25.2;
  double state_of_charge_ = 1.0;
  double motor_temperature_c_ = 20.0;
  std::uint32_t commands_ = 0;
  std::uint32_t bad_commands_ = 0;
  std::uint32_t timeouts_ = 0;
  std::uint64_t frames_sent_ = 0;
  std::uint64_t frames_dropped_ = 0;
};

}  // namespace traverse::sim
