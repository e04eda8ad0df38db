#include "tests/planning/bg0_comms/mock_drive_base.hpp"

#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cmath>

#include "drivers/can/can_frame.hpp"
#include "drivers/vehicle/signal_codec.hpp"

namespace traverse::planning::comms::test {

namespace vehicle = drivers::vehicle;
namespace can = drivers::can;

bool MockDriveBase::configure(const vehicle::Dbc& dbc, int fd) {
  dbc_ = &dbc;
  fd_ = fd;
  command_ = dbc.find_message("WheelSpeedCommand");
  const vehicle::DbcMessage* heartbeat = dbc.find_message("Heartbeat");
  rcs::ConfigError error;
  return command_ != nullptr && heartbeat != nullptr &&
         vehicle::resolve_integrity(dbc, *command_, "Counter", "Checksum", command_layout_,
                                    error) &&
         vehicle::resolve_integrity(dbc, *heartbeat, "Counter", "Checksum", heartbeat_layout_,
                                    error);
}

MockDriveBase::~MockDriveBase() {
  if (fd_ >= 0)
    ::close(fd_);
}

void MockDriveBase::send(std::uint32_t id, const double* values, std::size_t count, bool sealed,
                         bool corrupt) {
  const vehicle::DbcMessage* message = dbc_->find_message(id, false);
  can::CanFrame frame;
  frame.id = id;
  frame.dlc = message->dlc;
  vehicle::EncodeReport report;
  vehicle::encode(*dbc_, *message, std::span<const double>(values, count), frame.data, report);
  if (sealed) {
    vehicle::seal_frame(*dbc_, *message, heartbeat_layout_, heartbeat_counter_, frame.data);
    heartbeat_counter_ = static_cast<std::uint8_t>((heartbeat_counter_ + 1) % 16);
    if (corrupt)
      frame.data[heartbeat_layout_.checksum_byte] ^= 0x5A;
  }
  std::array<std::byte, can::kWireFrameSize> wire{};
  can::encode_wire(frame, wire);
  ::send(fd_, wire.data(), wire.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
}

void MockDriveBase::step(rcs::Nanos now, double dt) {
  std::array<std::byte, can::kWireFrameSize> wire{};
  while (::recv(fd_, wire.data(), wire.size(), MSG_DONTWAIT) == static_cast<ssize_t>(wire.size())) {
    can::CanFrame frame;
    if (!can::decode_wire(wire, now, frame) || frame.id != command_->id)
      continue;
    std::array<vehicle::DecodedSignal, 8> decoded{};
    if (vehicle::decode(*dbc_, *command_, frame.data, frame.dlc, decoded) !=
            vehicle::CodecError::kNone ||
        vehicle::verify_frame(*dbc_, *command_, command_layout_, frame.data, frame.dlc,
                              command_tracker_) != vehicle::IntegrityError::kNone) {
      ++bad_commands_;
      continue;
    }
    ++commands_;
    cmd_left_ = decoded[0].physical;
    cmd_right_ = decoded[1].physical;
    cmd_mode_ = static_cast<std::uint8_t>(decoded[2].raw);
    last_command_ = now;
    timed_out_ = false;
  }
  // The base's own watchdog (config/vehicle.dbc): no command for 100 ms stops the wheels.
  if (!timed_out_ && now - last_command_ > kCommandTimeout) {
    timed_out_ = true;
    ++timeouts_;
  }
  const bool drive = !timed_out_ && !estop_ && cmd_mode_ == 1;
  // Ideal wheels: they follow the command within the cycle.
  left_ = drive ? cmd_left_ : 0.0;
  right_ = drive ? cmd_right_ : 0.0;
  pos_left_ += left_ * dt;
  pos_right_ += right_ * dt;
  if (silent_)
    return;

  const double encoders[] = {std::floor(pos_left_ * kCountsPerMetre),
                             std::floor(pos_right_ * kCountsPerMetre)};
  send(0x200, encoders, 2, false);
  const double speeds[] = {left_, right_};
  send(0x201, speeds, 2, false);
  const double currents[] = {std::abs(left_) * 4.0, std::abs(right_) * 4.0};
  send(0x202, currents, 2, false);
  const double bumper_range[] = {0, 0, 0, 10.0, 10.0};
  send(0x210, bumper_range, 5, false);
  const double battery[] = {24.5, 3.0, 80.0};
  send(0x220, battery, 3, false);
  const double estop[] = {estop_ ? 1.0 : 0.0, estop_ ? 1.0 : 0.0};
  send(0x080, estop, 2, false);
  const double heartbeat[] = {drive ? 2.0 : 1.0, 0, static_cast<double>(timeouts_), 0, 0};
  send(0x300, heartbeat, 5, true, corrupt_heartbeat_);
  corrupt_heartbeat_ = false;
}

}  // namespace traverse::planning::comms::test
