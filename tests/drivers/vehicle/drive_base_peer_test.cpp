// The one drive-base peer (drivers/vehicle/drive_base_peer.hpp) on its own, over a socketpair
// carrying struct can_frame: each message at its DBC cycle time, a sealed command accepted and a
// broken one refused, the watchdog, an out-of-schedule send, and a silent base.
#include "drivers/vehicle/drive_base_peer.hpp"

#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <map>
#include <memory>
#include <string>

#include "drivers/can/can_frame.hpp"
#include "drivers/vehicle/signal_codec.hpp"
#include "tests/drivers/can/can_test_peer.hpp"

namespace traverse::drivers::vehicle {
namespace {

constexpr rcs::Nanos kStep = 20 * rcs::kNanosPerMilli;

class DriveBasePeerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    rcs::ConfigError error;
    ASSERT_TRUE(dbc_->load_file(std::string(TRAVERSE_SOURCE_DIR) + "/config/vehicle.dbc", error))
        << error.to_string();
    ASSERT_TRUE(map_.resolve(*dbc_, default_signal_bindings(), "default", error))
        << error.to_string();
    const can::test::SocketPair pair = can::test::make_socket_pair();
    controller_ = pair.ours;
    ASSERT_TRUE(peer_.configure(*dbc_, map_, 100 * rcs::kNanosPerMilli, pair.peer, error))
        << error.to_string();
  }
  void TearDown() override { ::close(controller_); }

  // Frames received by the controller's end, counted by CAN id.
  std::map<std::uint32_t, int> drain() {
    std::map<std::uint32_t, int> seen;
    std::array<std::byte, can::kWireFrameSize> wire{};
    while (::recv(controller_, wire.data(), wire.size(), MSG_DONTWAIT) ==
           static_cast<ssize_t>(wire.size())) {
      can::CanFrame frame;
      if (can::decode_wire(wire, 0, frame))
        ++seen[frame.id];
    }
    return seen;
  }

  // raw_mode >= 0 writes the DriveMode bits (32..35, config/vehicle.dbc) as given after encoding,
  // which clamps to the DBC's [0|2]: how a faulty sender would put 15 on the bus.
  void send_command(double left, double right, std::uint8_t counter, bool corrupt = false,
                    int raw_mode = -1) {
    const DbcMessage& m = *dbc_->find_message("WheelSpeedCommand");
    IntegrityLayout layout;
    rcs::ConfigError error;
    ASSERT_TRUE(resolve_integrity(*dbc_, m, "Counter", "Checksum", layout, error));
    can::CanFrame frame;
    frame.id = m.id;
    frame.dlc = m.dlc;
    std::array<double, kMaxSignalsPerMessage> values{};
    values[map_[LogicalSignal::kWheelSpeedLeftCmd].signal] = left;
    values[map_[LogicalSignal::kWheelSpeedRightCmd].signal] = right;
    values[map_[LogicalSignal::kDriveModeCmd].signal] = 1;
    EncodeReport report;
    encode(*dbc_, m, std::span<const double>(values.data(), m.signal_count), frame.data, report);
    if (raw_mode >= 0)
      frame.data[4] = static_cast<std::uint8_t>((frame.data[4] & 0xF0) | (raw_mode & 0x0F));
    seal_frame(*dbc_, m, layout, counter, frame.data);
    if (corrupt)
      frame.data[layout.checksum_byte] ^= 0x01;
    std::array<std::byte, can::kWireFrameSize> wire{};
    can::encode_wire(frame, wire);
    ASSERT_EQ(::send(controller_, wire.data(), wire.size(), 0), static_cast<ssize_t>(wire.size()));
  }

  std::unique_ptr<Dbc> dbc_ = std::make_unique<Dbc>();
  SignalMap map_;
  DriveBasePeer peer_;
  int controller_ = -1;
};

TEST_F(DriveBasePeerTest, EachMessageGoesOutAtItsDbcCycleTime) {
  for (rcs::Nanos t = 0; t < rcs::kNanosPerSecond; t += kStep) {
    peer_.receive(t);
    peer_.send_due(t);
  }
  const std::map<std::uint32_t, int> seen = drain();
  const auto count = [&](LogicalSignal s) {
    const auto at = seen.find(dbc_->messages()[map_[s].message].id);
    return at == seen.end() ? 0 : at->second;
  };
  EXPECT_EQ(count(LogicalSignal::kEncoderLeft), 50);      // 20 ms
  EXPECT_EQ(count(LogicalSignal::kRangeLeft), 50);        // 20 ms
  EXPECT_EQ(count(LogicalSignal::kBatteryVoltage), 10);   // 100 ms
  EXPECT_EQ(count(LogicalSignal::kEstopState), 10);       // 100 ms
  EXPECT_EQ(count(LogicalSignal::kMotorTemperature), 1);  // 1 s
  EXPECT_EQ(seen.at(dbc_->find_message("Heartbeat")->id), 10);
  EXPECT_EQ(peer_.frames_dropped(), 0u);
}

TEST_F(DriveBasePeerTest, SealedCommandsDriveAndTheWatchdogStopsThem) {
  send_command(0.5, -0.25, 0);
  send_command(9.0, 9.0, 1, true);  // broken checksum: refused, the last good one stands
  peer_.receive(0);
  EXPECT_TRUE(peer_.driving());
  EXPECT_NEAR(peer_.commanded_left(), 0.5, 1e-9);
  EXPECT_NEAR(peer_.commanded_right(), -0.25, 1e-9);
  EXPECT_EQ(peer_.commands_seen(), 1u);
  EXPECT_EQ(peer_.bad_commands(), 1u);
  peer_.receive(100 * rcs::kNanosPerMilli);
  EXPECT_TRUE(peer_.driving()) << "100 ms is still within the watchdog";
  peer_.receive(120 * rcs::kNanosPerMilli);
  EXPECT_FALSE(peer_.driving());
  EXPECT_EQ(peer_.command_timeouts(), 1u);
  peer_.set_estop(true, 1);
  send_command(0.5, 0.5, 2);
  peer_.receive(140 * rcs::kNanosPerMilli);
  EXPECT_FALSE(peer_.driving()) << "the e-stop holds the wheels";
}

// Issue 29 item 6: DriveMode 15 of the DBC's [0|2] is no command a base obeys, and a packet of the
// wrong size on the link must not stop the peer reading the good frames behind it.
TEST_F(DriveBasePeerTest, AModeOutsideTheDbcAndAWrongSizedPacketAreRefusedAndReadPast) {
  send_command(0.5, 0.5, 0, false, 15);  // sealed and checksummed, but mode 15
  const std::array<std::byte, 5> runt{};
  ASSERT_EQ(::send(controller_, runt.data(), runt.size(), 0), 5);
  std::array<std::byte, can::kWireFrameSize + 8> jumbo{};
  ASSERT_EQ(::send(controller_, jumbo.data(), jumbo.size(), 0), static_cast<ssize_t>(jumbo.size()));
  send_command(0.25, 0.25, 1);  // a good one behind them
  peer_.receive(0);
  EXPECT_EQ(peer_.bad_commands(), 1u) << "mode 15 refused";
  EXPECT_EQ(peer_.malformed_packets(), 2u) << "the runt and the jumbo packet";
  EXPECT_EQ(peer_.commands_seen(), 1u);
  EXPECT_TRUE(peer_.driving()) << "the good command behind them was read";
  EXPECT_NEAR(peer_.commanded_left(), 0.25, 1e-9);
}

TEST_F(DriveBasePeerTest, SendNowIsOutOfScheduleAndASilentBaseSendsNothing) {
  peer_.send_due(0);
  drain();
  peer_.set_estop(true, 1);
  peer_.send_now(LogicalSignal::kEstopState);
  std::map<std::uint32_t, int> seen = drain();
  ASSERT_EQ(seen.size(), 1u);
  EXPECT_EQ(seen.begin()->first, dbc_->messages()[map_[LogicalSignal::kEstopState].message].id);
  peer_.set_silent(true);
  for (rcs::Nanos t = kStep; t < rcs::kNanosPerSecond; t += kStep)
    peer_.send_due(t);
  peer_.send_now(LogicalSignal::kEstopState);
  EXPECT_TRUE(drain().empty());
}

}  // namespace
}  // namespace traverse::drivers::vehicle
