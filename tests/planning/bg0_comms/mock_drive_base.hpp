// Test peer: a drive base on the far end of a socketpair(AF_UNIX, SOCK_SEQPACKET) carrying
// struct can_frame (DESIGN.md section 5: mock peers, no vcan), speaking config/vehicle.dbc. It
// follows wheel commands ideally, integrates encoder counts and answers every cycle.
#pragma once

#include <cstdint>

#include "drivers/vehicle/dbc.hpp"
#include "drivers/vehicle/frame_integrity.hpp"
#include "firmware_like/rcs/time.hpp"

namespace traverse::planning::comms::test {

class MockDriveBase {
 public:
  static constexpr double kCountsPerMetre = 1000.0;
  static constexpr rcs::Nanos kCommandTimeout = 100 * rcs::kNanosPerMilli;

  // Start-up: `fd` is the peer end (non-blocking; the mock closes it).
  bool configure(const drivers::vehicle::Dbc& dbc, int fd);
  ~MockDriveBase();

  // One 20 ms step: read every command, move the wheels, answer (unless silent).
  void step(rcs::Nanos now, double dt);

  void set_silent(bool silent) { silent_ = silent; }
  void set_estop(bool engaged) { estop_ = engaged; }
  // The next heartbeat goes out with a wrong checksum.
  void corrupt_next_heartbeat() { corrupt_heartbeat_ = true; }

  double left_mps() const { return left_; }
  double right_mps() const { return right_; }
  double commanded_left() const { return cmd_left_; }
  double commanded_right() const { return cmd_right_; }
  std::uint8_t commanded_mode() const { return cmd_mode_; }
  std::int64_t encoder_left() const {
    return static_cast<std::int64_t>(pos_left_ * kCountsPerMetre);
  }
  std::uint32_t commands_seen() const { return commands_; }
  std::uint32_t bad_commands() const { return bad_commands_; }
  std::uint32_t command_timeouts() const { return timeouts_; }

 private:
  void send(std::uint32_t id, const double* values, std::size_t count, bool sealed,
            bool corrupt = false);

  const drivers::vehicle::Dbc* dbc_ = nullptr;
  int fd_ = -1;
  const drivers::vehicle::DbcMessage* command_ = nullptr;
  drivers::vehicle::IntegrityLayout command_layout_;
  drivers::vehicle::CounterTracker command_tracker_;
  drivers::vehicle::IntegrityLayout heartbeat_layout_;
  std::uint8_t heartbeat_counter_ = 0;
  bool silent_ = false;
  bool estop_ = false;
  bool corrupt_heartbeat_ = false;
  bool timed_out_ = true;
  rcs::Nanos last_command_ = 0;
  double cmd_left_ = 0.0, cmd_right_ = 0.0;
  std::uint8_t cmd_mode_ = 0;
  double left_ = 0.0, right_ = 0.0;
  double pos_left_ = 0.0, pos_right_ = 0.0;
  std::uint32_t commands_ = 0, bad_commands_ = 0, timeouts_ = 0;
};

}  // namespace traverse::planning::comms::test
