// The drive base's side of the vehicle protocol (DESIGN.md section 5): the one peer of the BG0
// comms interface, speaking config/vehicle.dbc over a CAN file descriptor (a raw CAN socket, or a
// socketpair carrying struct can_frame). It reads wheel speed commands (counter and checksum
// checked when the message has them) with the base's 100 ms watchdog, and sends every message
// the logical signal map (config/vehicle_signals.toml) gives it at its DBC cycle time, sealing
// those with a counter and checksum; the e-stop signals and the heartbeat's base state follow
// from the commands and the e-stop. What the messages say (encoders, speeds, currents, ranges,
// battery) is set by whoever moves the wheels: the simulator's physics (sim/sensors/
// drive_base_sim.hpp) or the ideal wheels of the comms tests (tests/planning/bg0_comms/
// mock_drive_base.hpp). Board code (it builds for the vehicle targets); receive() and send_due()
// never allocate.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "drivers/vehicle/dbc.hpp"
#include "drivers/vehicle/frame_integrity.hpp"
#include "drivers/vehicle/signal_codec.hpp"
#include "drivers/vehicle/signal_map.hpp"
#include "firmware_like/rcs/static_vector.hpp"
#include "firmware_like/rcs/time.hpp"

namespace traverse::drivers::vehicle {

class DriveBasePeer {
 public:
  DriveBasePeer() = default;
  DriveBasePeer(const DriveBasePeer&) = delete;
  DriveBasePeer& operator=(const DriveBasePeer&) = delete;
  ~DriveBasePeer();

  // Start-up: `fd` is the base's end (made non-blocking; closed by the destructor). The DBC and
  // the map must outlive this object. False, with the DBC named in `error`, when the wheel speed
  // commands are not mapped into one message or a sealed message's integrity signals are wrong.
  bool configure(const Dbc& dbc, const SignalMap& map, rcs::Nanos command_timeout, int fd,
                 rcs::ConfigError& error);

  // Drains every received command, then runs the watchdog: afterwards driving() says whether
  // the wheels may follow commanded_left()/commanded_right() in this step.
  void receive(rcs::Nanos now);
  // What the next frames say. Unmapped signals are ignored.
  void set(LogicalSignal signal, double value);
  // Fills the e-stop signals and the heartbeat, then sends every message that is due at `now`.
  void send_due(rcs::Nanos now);
  // Sends the message carrying `signal` at once, outside its schedule (its schedule is kept).
  void send_now(LogicalSignal signal);

  // The e-stop source is reported as given (the DBC's EstopSource values) and kept on release.
  void set_estop(bool engaged, std::uint8_t source);
  // A silent base receives and watches but sends nothing (a cut cable, a dead controller).
  void set_silent(bool silent) { silent_ = silent; }
  // The next heartbeat goes out with a wrong checksum.
  void corrupt_next_heartbeat() { corrupt_heartbeat_ = true; }

  double commanded_left() const { return cmd_left_; }
  double commanded_right() const { return cmd_right_; }
  std::uint8_t commanded_mode() const { return cmd_mode_; }
  bool driving() const { return driving_; }
  bool estop() const { return estop_; }
  std::uint32_t commands_seen() const { return commands_; }
  std::uint32_t bad_commands() const { return bad_commands_; }
  // Packets on the bus link that were not one struct can_frame long (counted, skipped).
  std::uint32_t malformed_packets() const { return malformed_packets_; }
  std::uint32_t command_timeouts() const { return timeouts_; }
  std::uint64_t frames_sent() const { return frames_sent_; }
  std::uint64_t frames_dropped() const { return frames_dropped_; }

 private:
  static bool within_dbc_limits(const Dbc& dbc, const DbcMessage& message,
                                std::span<const DecodedSignal> decoded);
  struct Outgoing {
    std::uint16_t message = kNoIndex;  // into Dbc::messages()
    rcs::Nanos period = 0;
    rcs::Nanos next_due = 0;
    bool sealed = false;
    IntegrityLayout layout;
    std::uint8_t counter = 0;
    std::array<double, kMaxSignalsPerMessage> values{};
  };

  void fill_state();
  void send(Outgoing& out);

  const Dbc* dbc_ = nullptr;
  const SignalMap* map_ = nullptr;
  rcs::Nanos command_timeout_ = 0;
  int fd_ = -1;
  const DbcMessage* command_ = nullptr;
  bool command_sealed_ = false;
  IntegrityLayout command_layout_;
  CounterTracker command_tracker_;
  rcs::StaticVector<Outgoing, kLogicalSignalCount> outgoing_;  // one per mapped message at most
  std::uint16_t heartbeat_ = kNoIndex;                         // position in outgoing_
  std::uint16_t base_state_ = kNoIndex;                        // signal positions in the heartbeat
  std::uint16_t fault_code_ = kNoIndex;
  std::uint16_t timeouts_signal_ = kNoIndex;

  bool estop_ = false;
  std::uint8_t estop_source_ = 0;
  bool silent_ = false;
  bool corrupt_heartbeat_ = false;
  bool timed_out_ = true;
  bool driving_ = false;
  rcs::Nanos last_command_ = 0;
  double cmd_left_ = 0.0;
  double cmd_right_ = 0.0;
  std::uint8_t cmd_mode_ = 0;
  std::uint32_t commands_ = 0;
  std::uint32_t bad_commands_ = 0;
  std::uint32_t malformed_packets_ = 0;
  std::uint32_t timeouts_ = 0;
  std::uint64_t frames_sent_ = 0;
  std::uint64_t frames_dropped_ = 0;
};

}  // namespace traverse::drivers::vehicle
