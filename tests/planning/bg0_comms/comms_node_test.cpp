// CommsNode in lockstep against the drive-base peer with ideal wheels over a socketpair (DESIGN.md
// sections 1, 3 and 5): wheel speeds at the base follow the limits, the watchdog stops within its
// deadline, a silent base faults, an e-stop frame zeroes the next command, bad frames are dropped,
// and a cycle allocates nothing.
#include "planning/bg0_comms/comms_node.hpp"

#include <gtest/gtest.h>
#include <linux/can.h>
#include <linux/can/error.h>

#include <cmath>
#include <memory>
#include <string>

#include "tests/drivers/can/can_test_peer.hpp"
#include "tests/planning/bg0_comms/mock_drive_base.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/support/local_channel.hpp"

namespace traverse::planning::comms {
namespace {

using msg::CommsState;
constexpr rcs::Nanos kStep = 20 * rcs::kNanosPerMilli;
constexpr double kQuantum = 0.001;  // the DBC's wheel speed resolution

class CommsLockstep : public ::testing::Test {
 protected:
  void SetUp() override {
    rcs::ConfigError error;
    ASSERT_TRUE(dbc_->load_file(std::string(TRAVERSE_SOURCE_DIR) + "/config/vehicle.dbc", error))
        << error.to_string();
    const auto bindings = drivers::vehicle::default_signal_bindings();
    ASSERT_TRUE(map_.resolve(*dbc_, bindings, "default", error)) << error.to_string();
    ASSERT_TRUE(node_.configure(*dbc_, map_, error)) << error.to_string();
    const drivers::can::test::SocketPair pair = drivers::can::test::make_socket_pair();
    ASSERT_EQ(node_.socket().adopt(pair.ours), 0);
    peer_ = pair.peer;  // the mock owns it; the tests also send error frames into it
    ASSERT_TRUE(base_.configure(*dbc_, map_, pair.peer));
    node_.bind_command(node_commands_.reader());
    node_.bind(drive_.reader(), status_.writer());
    status_reader_ = status_.reader();
    node_commands_.writer().write(rcs::NodeCommand{1, rcs::CommandVerb::kStart, 0, {}});
  }

  // One 20 ms lockstep cycle: BG1 (10 Hz, when commanding), the node, then the drive base.
  void cycle() {
    if (commanding_ && cycle_ % 5 == 0) {
      msg::DriveCommand command;
      command.stamp_ns = now_;
      command.sequence = cycle_;
      command.speed_mps = speed_;
      command.turn_rate_rad_s = turn_;
      command.mode = msg::DriveMode::kVelocity;
      drive_.writer().write(command);
      last_command_ = now_;
    }
    node_.run_cycle(rcs::CycleContext{now_, kStep, now_ + kStep, cycle_});
    base_.step(now_, rcs::to_seconds(kStep));
    now_ += kStep;
    ++cycle_;
  }
  void run_for(rcs::Nanos duration) {
    for (rcs::Nanos end = now_ + duration; now_ < end;)
      cycle();
  }

  std::unique_ptr<drivers::vehicle::Dbc> dbc_ = std::make_unique<drivers::vehicle::Dbc>();
  drivers::vehicle::SignalMap map_;
  CommsNode node_;
  test::MockDriveBase base_;
  traverse::test::LocalChannel<rcs::NodeCommand> node_commands_;
  traverse::test::LocalChannel<msg::DriveCommand> drive_;
  traverse::test::LocalChannel<msg::VehicleStatus> status_;
  rcs::ChannelReader<msg::VehicleStatus> status_reader_;
  int peer_ = -1;
  rcs::Nanos now_ = 1 * rcs::kNanosPerSecond;
  rcs::Nanos last_command_ = 0;
  std::uint64_t cycle_ = 0;
  bool commanding_ = true;
  double speed_ = 0.0;
  double turn_ = 0.0;
};

TEST_F(CommsLockstep, WheelSpeedsAtTheBaseFollowWithTheLimits) {
  speed_ = 1.0;
  double previous = 0.0;
  double max_step = 0.0;
  for (int i = 0; i < 150; ++i) {  // 3 s
    cycle();
    max_step = std::max(max_step, base_.commanded_left() - previous);
    EXPECT_GE(base_.commanded_left(), previous - kQuantum);
    previous = base_.commanded_left();
  }
  // max_accel 1 m/s^2 is 0.02 m/s per cycle, plus the DBC's rounding.
  EXPECT_LE(max_step, 0.02 + kQuantum);
  EXPECT_GT(max_step, 0.019);
  EXPECT_NEAR(base_.commanded_left(), 1.0, 1e-9);
  EXPECT_NEAR(base_.commanded_right(), 1.0, 1e-9);
  EXPECT_EQ(base_.commanded_mode(), 1);
  EXPECT_EQ(base_.bad_commands(), 0u);
  EXPECT_EQ(base_.commands_seen(), 150u);

  msg::VehicleStatus status;
  ASSERT_TRUE(status_reader_.read(status).is_new());
  EXPECT_EQ(status.comms_state, CommsState::kDriving);
  EXPECT_NEAR(status.wheel_speed_left_mps, 1.0, 1e-9);  // measured, as the base reported it
  EXPECT_NEAR(status.battery_voltage_v, 24.5, 1e-9);
  EXPECT_NEAR(status.battery_soc_pct, 80.0, 1e-9);
  EXPECT_NEAR(status.range_left_m, 10.0, 1e-9);
  EXPECT_NEAR(status.motor_current_left_a, 4.0, 0.011);
  EXPECT_EQ(status.base_state, 2);
  EXPECT_NEAR(static_cast<double>(status.encoder_left), static_cast<double>(base_.encoder_left()),
              1000.0 * 0.021);  // one cycle behind
  EXPECT_GT(status.encoder_left, 1000);
  EXPECT_EQ(status.bad_frames, 0u);
  EXPECT_EQ(status.fault_flags, 0u);
  EXPECT_EQ(status.status_age_ns, 0);
}

TEST_F(CommsLockstep, TurningInPlaceReachesTheBaseAsOppositeWheels) {
  turn_ = 1.0;
  run_for(2 * rcs::kNanosPerSecond);
  EXPECT_NEAR(base_.commanded_left(), -0.25, 1e-9);
  EXPECT_NEAR(base_.commanded_right(), 0.25, 1e-9);
}

TEST_F(CommsLockstep, WatchdogRampsTheBaseToZeroWithinTheDeadline) {
  speed_ = 1.0;
  run_for(3 * rcs::kNanosPerSecond);
  ASSERT_NEAR(base_.commanded_left(), 1.0, 1e-9);
  commanding_ = false;
  const rcs::Nanos stopped_commanding = last_command_;
  rcs::Nanos zero_at = 0;
  double previous = base_.commanded_left();
  for (int i = 0; i < 100 && zero_at == 0; ++i) {
    const rcs::Nanos t = now_;
    cycle();
    EXPECT_LE(previous - base_.commanded_left(), 0.04 + kQuantum);  // max_decel 2 m/s^2
    previous = base_.commanded_left();
    if (base_.commanded_left() == 0.0)
      zero_at = t;
  }
  ASSERT_NE(zero_at, 0);
  // Deadline: trip after the 100 ms timeout (within one cycle), then 1 m/s / 2 m/s^2 = 0.5 s.
  EXPECT_LE(zero_at - stopped_commanding, (120 + 500 + 20) * rcs::kNanosPerMilli);
  EXPECT_GE(zero_at - stopped_commanding, (120 + 480) * rcs::kNanosPerMilli);
  EXPECT_EQ(node_.interface().state(), CommsState::kStoppingWatchdog);
  EXPECT_EQ(node_.interface().counters().watchdog_trips, 1u);
  run_for(100 * rcs::kNanosPerMilli);
  EXPECT_EQ(base_.commanded_mode(), 2);     // brake once stopped
  EXPECT_EQ(base_.command_timeouts(), 0u);  // the base never had to stop on its own
  // Commands resume: driving again.
  commanding_ = true;
  run_for(1 * rcs::kNanosPerSecond);
  EXPECT_EQ(node_.interface().state(), CommsState::kDriving);
  EXPECT_GT(base_.commanded_left(), 0.5);
}

TEST_F(CommsLockstep, SilentBaseFaultsAndStops) {
  speed_ = 1.0;
  run_for(3 * rcs::kNanosPerSecond);
  base_.set_silent(true);
  run_for(100 * rcs::kNanosPerMilli);
  EXPECT_EQ(node_.interface().state(), CommsState::kDriving);
  run_for(40 * rcs::kNanosPerMilli);
  EXPECT_EQ(node_.interface().state(), CommsState::kFaultNoStatus);
  EXPECT_NE(node_.last_vehicle_status().fault_flags & msg::kFaultNoStatus, 0u);
  EXPECT_EQ(node_.last_status().error_code, 1u);
  run_for(1 * rcs::kNanosPerSecond);
  EXPECT_EQ(base_.commanded_left(), 0.0);
  base_.set_silent(false);
  run_for(1 * rcs::kNanosPerSecond);
  EXPECT_EQ(node_.interface().state(), CommsState::kDriving);
}

// A bus-off error frame (as the sim's can-busoff sends it): named as bus-off, not silence, the
// wheels held at zero, and the restart frame with status again ends it. The socketpair cannot
// reopen, so it stays open (as in the lockstep runner).
TEST_F(CommsLockstep, BusOffFrameIsItsOwnFaultUntilTheRestart) {
  using drivers::can::test::peer_send;
  using drivers::can::test::raw_frame;
  speed_ = 1.0;
  run_for(3 * rcs::kNanosPerSecond);
  base_.set_silent(true);  // nothing crosses a bus that is off
  ASSERT_TRUE(peer_send(peer_, raw_frame(CAN_ERR_FLAG | CAN_ERR_BUSOFF, {})));
  cycle();
  EXPECT_TRUE(node_.bus_off());
  EXPECT_EQ(node_.interface().state(), CommsState::kFaultBusOff);
  EXPECT_EQ(node_.last_wheels().left_mps, 0.0);
  EXPECT_NE(node_.last_vehicle_status().fault_flags & msg::kFaultBusOff, 0u);
  EXPECT_EQ(node_.socket().counters().bus_off, 1u);
  EXPECT_TRUE(node_.socket().is_open());
  run_for(1 * rcs::kNanosPerSecond);
  EXPECT_EQ(node_.interface().state(), CommsState::kFaultBusOff);  // not mere silence
  EXPECT_EQ(node_.last_status().error_code, 2u);
  EXPECT_EQ(base_.commanded_left(), 0.0);
  ASSERT_TRUE(peer_send(peer_, raw_frame(CAN_ERR_FLAG | CAN_ERR_RESTARTED, {})));
  base_.set_silent(false);
  run_for(1 * rcs::kNanosPerSecond);
  EXPECT_FALSE(node_.bus_off());
  EXPECT_EQ(node_.interface().state(), CommsState::kDriving);
  EXPECT_GT(base_.commanded_left(), 0.5);
  EXPECT_EQ(node_.interface().counters().bus_offs, 1u);
}

// Status frames again end a bus-off whose restart frame was lost.
TEST_F(CommsLockstep, StatusAgainEndsABusOffWithoutTheRestartFrame) {
  using drivers::can::test::peer_send;
  using drivers::can::test::raw_frame;
  speed_ = 1.0;
  run_for(1 * rcs::kNanosPerSecond);
  ASSERT_TRUE(peer_send(peer_, raw_frame(CAN_ERR_FLAG | CAN_ERR_BUSOFF, {})));
  base_.set_silent(true);
  run_for(200 * rcs::kNanosPerMilli);
  EXPECT_EQ(node_.interface().state(), CommsState::kFaultBusOff);
  base_.set_silent(false);
  run_for(200 * rcs::kNanosPerMilli);
  EXPECT_FALSE(node_.bus_off());
  EXPECT_EQ(node_.interface().state(), CommsState::kDriving);
}

TEST_F(CommsLockstep, EstopFrameZeroesTheNextCommand) {
  speed_ = 1.0;
  run_for(3 * rcs::kNanosPerSecond);
  base_.set_estop(true);  // the e-stop frame goes out now
  cycle();                // the node's next cycle
  EXPECT_EQ(node_.interface().state(), CommsState::kEstop);
  EXPECT_EQ(base_.commanded_left(), 0.0);
  EXPECT_EQ(base_.commanded_right(), 0.0);
  EXPECT_EQ(base_.commanded_mode(), 2);
  // Released: the latch holds until BG1's next command, then driving resumes from zero.
  base_.set_estop(false);
  run_for(200 * rcs::kNanosPerMilli);
  EXPECT_EQ(node_.interface().state(), CommsState::kDriving);
  EXPECT_EQ(node_.interface().counters().estop_clears, 1u);
}

TEST_F(CommsLockstep, BadHeartbeatIsCountedAndDropped) {
  run_for(200 * rcs::kNanosPerMilli);
  base_.corrupt_next_heartbeat();
  run_for(200 * rcs::kNanosPerMilli);
  // The dropped frame never moved the counter, so the next heartbeat shows the gap once.
  EXPECT_EQ(node_.counters().bad_checksum, 1u);
  EXPECT_EQ(node_.counters().bad_counter, 1u);
  EXPECT_EQ(node_.last_vehicle_status().bad_frames, 2u);
}

TEST_F(CommsLockstep, NoAllocationsPerCycle) {
  speed_ = 1.0;
  int i = 0;
  EXPECT_EQ(traverse::test::allocations_in_steady_state(20, 500,
                                                        [&] {
                                                          commanding_ = ++i % 100 < 70;
                                                          cycle();
                                                        }),
            0u);
}

}  // namespace
}  // namespace traverse::planning::comms
