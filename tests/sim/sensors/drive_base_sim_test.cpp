// The simulated drive base over a CAN socketpair (DESIGN.md section 5: mock peers carry struct
// can_frame over SOCK_SEQPACKET). The test plays the controller: it seals wheel speed commands
// with the DBC codec and decodes every frame the simulator answers with.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "drivers/can/can_frame.hpp"
#include "drivers/vehicle/signal_codec.hpp"
#include "sim/sensors/drive_base_sim.hpp"
#include "sim/world/world_builder.hpp"
#include "tests/support/alloc_guard.hpp"

namespace traverse::sim {
namespace {

namespace vehicle = drivers::vehicle;
namespace can = drivers::can;

const std::string kConfig = std::string(TRAVERSE_SOURCE_DIR) + "/config/";
constexpr rcs::Nanos kStep = 10 * rcs::kNanosPerMilli;

class DriveBaseSimTest : public ::testing::Test {
 protected:
  void SetUp() override {
    rcs::ConfigError error;
    dbc_ = std::make_unique<vehicle::Dbc>();
    ASSERT_TRUE(dbc_->load_file(kConfig + "vehicle.dbc", error)) << error.to_string();
    ASSERT_TRUE(vehicle::load_signal_map(kConfig + "vehicle_signals.toml", *dbc_, map_, error))
        << error.to_string();
    command_ = dbc_->find_message("WheelSpeedCommand");
    ASSERT_NE(command_, nullptr);
    ASSERT_TRUE(
        vehicle::resolve_integrity(*dbc_, *command_, "Counter", "Checksum", layout_, error));
    const vehicle::DbcMessage* hb = dbc_->find_message("Heartbeat");
    ASSERT_TRUE(vehicle::resolve_integrity(*dbc_, *hb, "Counter", "Checksum", hb_layout_, error));
  }

  void build(const WorldSpec& spec, double x, double y, double yaw) {
    build_world(spec, world_);
    model_.reset(VehicleParams{}, world_, x, y, yaw);
    int fds[2];
    ASSERT_EQ(::socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_NONBLOCK, 0, fds), 0);
    controller_fd_ = fds[0];
    rcs::ConfigError error;
    ASSERT_TRUE(base_.configure(*dbc_, map_, DriveBaseParams{}, fds[1], model_, world_, error))
        << error.to_string();
  }

  void TearDown() override {
    if (controller_fd_ >= 0)
      ::close(controller_fd_);
  }

  void send_command(double left, double right, std::uint8_t mode, bool corrupt = false) {
    can::CanFrame frame;
    frame.id = command_->id;
    frame.dlc = command_->dlc;
    const double values[] = {left, right, static_cast<double>(mode), 0.0, 0.0};
    vehicle::EncodeReport report;
    vehicle::encode(*dbc_, *command_, values, frame.data, report);
    vehicle::seal_frame(*dbc_, *command_, layout_, counter_++, frame.data);
    if (corrupt)
      frame.data[layout_.checksum_byte] ^= 0x21;
    std::array<std::byte, can::kWireFrameSize> wire{};
    can::encode_wire(frame, wire);
    ASSERT_EQ(::send(controller_fd_, wire.data(), wire.size(), 0),
              static_cast<ssize_t>(wire.size()));
  }

  // Decodes everything received since the last call; latest values by "Message.Signal".
  void drain() {
    std::array<std::byte, can::kWireFrameSize> wire{};
    while (::recv(controller_fd_, wire.data(), wire.size(), MSG_DONTWAIT) ==
           static_cast<ssize_t>(wire.size())) {
      can::CanFrame frame;
      ASSERT_TRUE(can::decode_wire(wire, 0, frame));
      std::array<vehicle::DecodedSignal, vehicle::kMaxSignalsPerMessage> out{};
      const vehicle::DbcMessage* message = nullptr;
      ASSERT_EQ(vehicle::decode_frame(*dbc_, frame.id, frame.extended, frame.data, frame.dlc, out,
                                      message),
                vehicle::CodecError::kNone);
      ++counts_[std::string(message->name.view())];
      if (message->name.view() == "Heartbeat") {
        EXPECT_EQ(
            vehicle::verify_frame(*dbc_, *message, hb_layout_, frame.data, frame.dlc, hb_tracker_),
            vehicle::IntegrityError::kNone);
      }
      const auto signals = dbc_->signals_of(*message);
      for (std::size_t i = 0; i < signals.size(); ++i)
        latest_[std::string(message->name.view()) + "." + std::string(signals[i].name.view())] =
            out[i].physical;
    }
  }

  // One 10 ms lockstep step: controller command every 20 ms, then base, then physics.
  void step(double left, double right, bool send = true) {
    if (send && (now_ / kStep) % 2 == 0)
      send_command(left, right, 1);
    base_.step(now_);
    model_.step(0.01);
    now_ += kStep;
    drain();
  }

  std::unique_ptr<vehicle::Dbc> dbc_;
  vehicle::SignalMap map_;
  const vehicle::DbcMessage* command_ = nullptr;
  vehicle::IntegrityLayout layout_;
  vehicle::IntegrityLayout hb_layout_;
  vehicle::CounterTracker hb_tracker_;
  std::uint8_t counter_ = 0;
  World world_;
  VehicleModel model_;
  SimDriveBase base_;
  int controller_fd_ = -1;
  rcs::Nanos now_ = 0;
  std::map<std::string, int> counts_;
  std::map<std::string, double> latest_;
};

WorldSpec flat_spec() {
  WorldSpec spec;
  spec.x_min = -20.0;
  spec.y_min = -10.0;
  spec.width = 40.0;
  spec.depth = 20.0;
  spec.roughness_m = 0.0;
  spec.hill_amplitude_m = 0.0;
  return spec;
}

TEST_F(DriveBaseSimTest, CommandedSpeedsComeBackOverCan) {
  build(flat_spec(), -15.0, 0.0, 0.0);
  for (int i = 0; i < 100; ++i)
    step(0.4, 0.6);
  EXPECT_EQ(base_.commands_seen(), 50u);
  EXPECT_EQ(base_.bad_commands(), 0u);
  EXPECT_DOUBLE_EQ(base_.commanded_left(), 0.4);
  EXPECT_DOUBLE_EQ(base_.commanded_right(), 0.6);
  EXPECT_NEAR(latest_["WheelSpeeds.LeftSpeed"], 0.4, 0.0005);
  EXPECT_NEAR(latest_["WheelSpeeds.RightSpeed"], 0.6, 0.0005);
  // Encoders: floor(wheel travel * 2000 counts/m), sent up to two 10 ms steps before the last
  // physics step (16 counts at 0.4 m/s).
  EXPECT_NEAR(latest_["WheelEncoders.EncoderLeft"],
              std::floor(model_.state().left.wheel_travel_m * 2000.0), 0.4 * 0.02 * 2000 + 1);
  EXPECT_GT(latest_["WheelEncoders.EncoderRight"], latest_["WheelEncoders.EncoderLeft"]);
  EXPECT_NEAR(latest_["MotorCurrents.LeftCurrent"], model_.state().left.current_a, 0.01);
  EXPECT_EQ(latest_["Heartbeat.BaseState"], 2.0);  // Driving
  EXPECT_EQ(latest_["EStop.EStopState"], 0.0);
  EXPECT_EQ(latest_["BumperRange.RangeLeft"], 10.0);
  EXPECT_GT(latest_["Battery.BatteryVoltage"], 24.0);
  EXPECT_LT(latest_["Battery.BatteryVoltage"], 25.2);
  // One second of DBC cycle times: 20 ms -> 50, 100 ms -> 10, 1 s -> 1.
  EXPECT_EQ(counts_["WheelSpeeds"], 50);
  EXPECT_EQ(counts_["WheelEncoders"], 50);
  EXPECT_EQ(counts_["BumperRange"], 50);
  EXPECT_EQ(counts_["Heartbeat"], 10);
  EXPECT_EQ(counts_["Battery"], 10);
  EXPECT_EQ(counts_["EStop"], 10);
  EXPECT_EQ(counts_["Temperatures"], 1);
  EXPECT_EQ(base_.frames_dropped(), 0u);
}

TEST_F(DriveBaseSimTest, WatchdogStopsTheWheelsWithoutCommands) {
  build(flat_spec(), -15.0, 0.0, 0.0);
  for (int i = 0; i < 100; ++i)
    step(1.0, 1.0);
  for (int i = 0; i < 100; ++i)
    step(0.0, 0.0, false);
  EXPECT_EQ(base_.command_timeouts(), 1u);
  EXPECT_FALSE(base_.driving());
  EXPECT_EQ(model_.state().left.wheel_mps, 0.0);
  EXPECT_EQ(latest_["Heartbeat.CommandTimeouts"], 1.0);
  EXPECT_EQ(latest_["Heartbeat.BaseState"], 1.0);  // Ready
}

TEST_F(DriveBaseSimTest, CorruptCommandIsRefusedAndEStopHolds) {
  build(flat_spec(), -15.0, 0.0, 0.0);
  send_command(1.0, 1.0, 1, true);
  base_.step(now_);
  EXPECT_EQ(base_.bad_commands(), 1u);
  EXPECT_EQ(base_.commands_seen(), 0u);
  base_.set_estop(true, EStopSource::kRemote);
  for (int i = 0; i < 50; ++i)
    step(1.0, 1.0);
  EXPECT_FALSE(base_.driving());
  EXPECT_EQ(model_.state().x, -15.0);
  EXPECT_EQ(latest_["EStop.EStopState"], 1.0);
  EXPECT_EQ(latest_["EStop.EStopSource"], 2.0);
  EXPECT_EQ(latest_["Heartbeat.BaseState"], 3.0);
}

TEST_F(DriveBaseSimTest, InfraredRangeAndBumperSeeTheTree) {
  WorldSpec spec = flat_spec();
  Feature tree;
  tree.kind = FeatureKind::kTree;
  tree.x = 5.0;
  tree.y = 0.2;
  tree.trunk_radius = 0.3;
  tree.height = 6.0;
  spec.features.push_back(tree);
  build(spec, 0.0, 0.0, 0.0);
  step(0.0, 0.0);
  step(0.0, 0.0);
  // The left sensor sits at (0.7, 0.2) and looks along the trunk's centre line: 5 - 0.3 - 0.7.
  EXPECT_NEAR(latest_["BumperRange.RangeLeft"], 4.0, 0.0005);
  EXPECT_NEAR(base_.range_left(), 4.0, 1e-9);
  // The right one at y = -0.2 passes 0.4 m from the centre: nothing within 10 m.
  EXPECT_EQ(latest_["BumperRange.RangeRight"], 10.0);
  for (int i = 0; i < 800; ++i)
    step(1.0, 1.0);
  EXPECT_EQ(latest_["BumperRange.BumperCenter"], 1.0);
  EXPECT_EQ(latest_["WheelSpeeds.LeftSpeed"], 0.0);
  EXPECT_NEAR(latest_["MotorCurrents.LeftCurrent"], 30.0, 0.01);
  EXPECT_LT(latest_["BumperRange.RangeLeft"], 0.05);
}

TEST_F(DriveBaseSimTest, StepDoesNotAllocate) {
  ASSERT_TRUE(test::allocation_counting_active());  // so a zero below means something
  build(flat_spec(), -15.0, 0.0, 0.0);
  for (int i = 0; i < 20; ++i)
    step(0.5, 0.5);
  std::array<std::byte, can::kWireFrameSize> wire{};
  const auto allocations = test::allocations_in_steady_state(10, 300, [&] {
    base_.step(now_);
    model_.step(0.01);
    now_ += kStep;
    while (::recv(controller_fd_, wire.data(), wire.size(), MSG_DONTWAIT) > 0) {
    }
  });
  EXPECT_EQ(allocations, 0u);
}

}  // namespace
}  // namespace traverse::sim
