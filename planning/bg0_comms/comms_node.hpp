// The BG0 comms interface node (DESIGN.md sections 1 and 5; paper section 5: wheel speed
// commands every 20 ms): binds CommsInterface to the drive-command and vehicle-status channels and
// to the drive base over CAN, speaking config/vehicle.dbc through the signal map. Start-up
// (configure) may allocate; run_cycle does not.
#pragma once

#include <array>
#include <cstdint>

#include "drivers/can/can_socket.hpp"
#include "drivers/can/can_tx_queue.hpp"
#include "drivers/vehicle/dbc.hpp"
#include "drivers/vehicle/frame_integrity.hpp"
#include "drivers/vehicle/signal_map.hpp"
#include "firmware_like/msg/operator_messages.hpp"
#include "firmware_like/msg/vehicle_messages.hpp"
#include "firmware_like/rcs/channel.hpp"
#include "firmware_like/rcs/node.hpp"
#include "planning/comms/comms_interface.hpp"

namespace traverse::planning::comms {

// Frames read per cycle at most, so a flood cannot hold the cycle (seven 20 ms frames are normal).
constexpr int kMaxFramesPerCycle = 64;

struct CommsNodeCounters {
  std::uint64_t frames_sent = 0;
  std::uint64_t frames_accepted = 0;
  std::uint32_t unknown_id = 0;
  std::uint32_t wrong_length = 0;
  std::uint32_t bad_checksum = 0;
  std::uint32_t bad_counter = 0;
  std::uint32_t tx_dropped = 0;  // submit refused, or the socket refused the frame
  std::uint32_t encode_clamped = 0;
  std::uint32_t commands_received = 0;
};

class CommsNode : public rcs::Node {
 public:
  explicit CommsNode(const CommsConfig& config = {}) : Node("comms"), interface_(config) {}

  // Start-up: the DBC and map must outlive the node. Finds the command message (from the map's
  // wheel_speed_left_cmd) and the counter/checksum layout of every message that has
  // Counter and Checksum signals.
  bool configure(const drivers::vehicle::Dbc& dbc, const drivers::vehicle::SignalMap& map,
                 rcs::ConfigError& error);
  void bind(rcs::ChannelReader<msg::DriveCommand> commands,
            rcs::ChannelWriter<msg::VehicleStatus> status) {
    commands_in_ = commands;
    status_out_ = status;
  }
  // Optional (the vehicle image's operator link): the operator's e-stop and pause, read every
  // cycle (docs/security.md).
  void bind_operator(rcs::ChannelReader<msg::OperatorState> state) { operator_in_ = state; }
  drivers::can::CanSocket& socket() { return socket_; }

  const CommsInterface& interface() const { return interface_; }
  const CommsNodeCounters& counters() const { return counters_; }
  const msg::VehicleStatus& last_vehicle_status() const { return last_published_; }
  const WheelCommand& last_wheels() const { return last_wheels_; }
  bool bus_off() const { return bus_off_; }

 protected:
  // All work is here, whatever the node's state: a stopped node still ramps the wheels to zero
  // and publishes status. Executing is what allows driving.
  void always(const rcs::CycleContext& context) override;
  rcs::NodeState execute(const rcs::CycleContext& context) override;
  void fill_module_status(std::uint8_t (&bytes)[rcs::kModuleStatusBytes]) override;

 private:
  void receive_frames(rcs::Nanos now);
  void accept_frame(const drivers::can::CanFrame& frame, rcs::Nanos now);
  void send_wheels(const WheelCommand& wheels);

  struct Integrity {
    bool present = false;
    drivers::vehicle::IntegrityLayout layout;
    drivers::vehicle::CounterTracker tracker;
  };

  CommsInterface interface_;
  const drivers::vehicle::Dbc* dbc_ = nullptr;
  const drivers::vehicle::SignalMap* map_ = nullptr;
  const drivers::vehicle::DbcMessage* command_message_ = nullptr;
  std::uint16_t command_index_ = drivers::vehicle::kNoIndex;
  // Heartbeat fields that are not logical signals; found by name when the DBC has them.
  std::uint16_t heartbeat_index_ = drivers::vehicle::kNoIndex;
  std::uint16_t base_state_signal_ = drivers::vehicle::kNoIndex;
  std::uint16_t base_fault_signal_ = drivers::vehicle::kNoIndex;
  std::array<Integrity, drivers::vehicle::kMaxMessages> integrity_{};
  std::uint8_t tx_counter_ = 0;

  drivers::can::CanSocket socket_;
  drivers::can::CanTxQueue tx_;
  rcs::ChannelReader<msg::DriveCommand> commands_in_;
  rcs::ChannelWriter<msg::VehicleStatus> status_out_;
  rcs::ChannelReader<msg::OperatorState> operator_in_;
  msg::OperatorState operator_;

  CommsInputs inputs_;
  bool bad_frame_this_cycle_ = false;
  bool bus_off_ = false;  // a bus-off error frame, and no restart or accepted status since
  CommsNodeCounters counters_;
  msg::VehicleStatus last_published_;
  WheelCommand last_wheels_;
};

}  // namespace traverse::planning::comms
