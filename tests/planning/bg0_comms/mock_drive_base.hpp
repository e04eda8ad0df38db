// Test drive base for the comms tests (DESIGN.md section 5: mock peers, no vcan): the one
// drive-base peer (drivers/vehicle/drive_base_peer.hpp, the simulator's too) on the far end of a
// socketpair(AF_UNIX, SOCK_SEQPACKET) carrying struct can_frame, over ideal wheels that follow
// the command within the step. Fixed readings (battery 24.5 V at 80 %, nothing in range) make
// the answers known; the DBC's cycle times are the peer's.
#pragma once

#include <cstdint>

#include "drivers/vehicle/dbc.hpp"
#include "drivers/vehicle/drive_base_peer.hpp"
#include "drivers/vehicle/signal_map.hpp"
#include "firmware_like/rcs/time.hpp"

namespace traverse::planning::comms::test {

class MockDriveBase {
 public:
  static constexpr double kCountsPerMetre = 1000.0;
  static constexpr rcs::Nanos kCommandTimeout = 100 * rcs::kNanosPerMilli;

  // Start-up: `fd` is the peer end (made non-blocking; the mock closes it).
  bool configure(const drivers::vehicle::Dbc& dbc, const drivers::vehicle::SignalMap& map, int fd);

  // One step: read every command, move the wheels, send what is due (unless silent).
  void step(rcs::Nanos now, double dt);
  // The e-stop message goes out at once, as a base sends it when the button is pressed.
  void set_estop(bool engaged);

  void set_silent(bool silent) { peer_.set_silent(silent); }
  void corrupt_next_heartbeat() { peer_.corrupt_next_heartbeat(); }

  double left_mps() const { return left_; }
  double right_mps() const { return right_; }
  double commanded_left() const { return peer_.commanded_left(); }
  double commanded_right() const { return peer_.commanded_right(); }
  std::uint8_t commanded_mode() const { return peer_.commanded_mode(); }
  std::int64_t encoder_left() const {
    return static_cast<std::int64_t>(pos_left_ * kCountsPerMetre);
  }
  std::uint32_t commands_seen() const { return peer_.commands_seen(); }
  std::uint32_t bad_commands() const { return peer_.bad_commands(); }
  std::uint32_t command_timeouts() const { return peer_.command_timeouts(); }

 private:
  drivers::vehicle::DriveBasePeer peer_;
  double left_ = 0.0, right_ = 0.0;
  double pos_left_ = 0.0, pos_right_ = 0.0;
};

}  // namespace traverse::planning::comms::test
