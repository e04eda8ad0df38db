// CommsInterface in virtual time, 20 ms steps (DESIGN.md sections 1 and 5): the command watchdog
// stops within its deadline, e-stop zeroes in the same cycle and latches, a status timeout
// faults, and driving resumes when commands do.
#include "planning/comms/comms_interface.hpp"

#include <gtest/gtest.h>

#include "tests/support/alloc_guard.hpp"

namespace traverse::planning::comms {
namespace {

using msg::CommsState;
constexpr rcs::Nanos kStep = 20 * rcs::kNanosPerMilli;

class Comms : public ::testing::Test {
 protected:
  Comms() {
    config_.limits.max_jerk_mps3 = 0.0;  // plain ramps: accel 0.02, decel 0.04 m/s per cycle
    iface_ = CommsInterface(config_);
    in_.has_status = true;
  }
  // One cycle; a fresh command (when `command`) and fresh status (when `status`).
  CommsOutput tick(bool command = true, bool status = true) {
    in_.now = now_;
    if (command) {
      in_.has_command = true;
      in_.command.mode = msg::DriveMode::kVelocity;
      in_.command.speed_mps = speed_;
      in_.command_received = now_;
    }
    if (status)
      in_.status_received = now_;
    CommsOutput out = iface_.cycle(in_);
    now_ += kStep;
    return out;
  }
  void drive_to(double speed) {
    speed_ = speed;
    for (int i = 0; i < 200 && iface_.wheels().left_mps != speed; ++i)
      tick();
    ASSERT_EQ(iface_.wheels().left_mps, speed);
  }

  CommsConfig config_;
  CommsInterface iface_;
  CommsInputs in_;
  rcs::Nanos now_ = 1 * rcs::kNanosPerSecond;
  double speed_ = 0.0;
};

TEST_F(Comms, AcceleratesAtTheLimit) {
  speed_ = 1.0;
  // The first cycle has no previous one to measure dt from, so it holds still.
  EXPECT_EQ(tick().wheels.left_mps, 0.0);
  for (int i = 1; i <= 10; ++i) {
    const CommsOutput out = tick();
    EXPECT_EQ(out.state, CommsState::kDriving);
    EXPECT_NEAR(out.wheels.left_mps, 0.02 * i, 1e-9);
    EXPECT_EQ(out.wheels.mode, WheelMode::kVelocity);
    EXPECT_NEAR(out.status.commanded_left_mps, 0.02 * i, 1e-9);
  }
}

TEST_F(Comms, WatchdogStopsWithinItsDeadline) {
  drive_to(1.0);
  const rcs::Nanos last_command = in_.command_received;
  // Age 20..100 ms: still driving (the limit is "more than 100 ms").
  for (int i = 0; i < 5; ++i)
    EXPECT_EQ(tick(false).state, CommsState::kDriving);
  const rcs::Nanos trip = now_;
  CommsOutput out = tick(false);
  EXPECT_EQ(out.state, CommsState::kStoppingWatchdog);
  EXPECT_EQ(trip - last_command, 120 * rcs::kNanosPerMilli);
  EXPECT_NEAR(out.wheels.left_mps, 0.96, 1e-9);
  EXPECT_NE(out.status.fault_flags & msg::kFaultNoCommand, 0u);
  // Known answer: 1 m/s at 2 m/s^2 is 0.5 s, i.e. zero in the 25th cycle from the trip.
  double previous = out.wheels.left_mps;
  int cycles = 1;
  while (out.wheels.left_mps > 0.0 && cycles < 100) {
    out = tick(false);
    EXPECT_GE(previous - out.wheels.left_mps, 0.0);
    EXPECT_LE(previous - out.wheels.left_mps, 0.04 + 1e-9);
    previous = out.wheels.left_mps;
    ++cycles;
  }
  EXPECT_LE(cycles, 26);  // 25 steps of 0.04, one more for rounding of 1 - 25 * 0.04
  EXPECT_LE(now_ - kStep - trip, rcs::Nanos{520} * rcs::kNanosPerMilli);
  EXPECT_EQ(out.wheels.mode, WheelMode::kBrake);
  EXPECT_EQ(iface_.counters().watchdog_trips, 1u);
  // Commands resume: driving again, ramping up from zero.
  out = tick(true);
  EXPECT_EQ(out.state, CommsState::kDriving);
  EXPECT_NEAR(out.wheels.left_mps, 0.02, 1e-9);
}

TEST_F(Comms, EstopZeroesInTheSameCycleAndLatches) {
  drive_to(1.0);
  in_.estop = true;
  CommsOutput out = tick();
  EXPECT_EQ(out.state, CommsState::kEstop);
  EXPECT_EQ(out.wheels.left_mps, 0.0);
  EXPECT_EQ(out.wheels.right_mps, 0.0);
  EXPECT_EQ(out.wheels.mode, WheelMode::kBrake);
  EXPECT_NE(out.status.fault_flags & msg::kFaultEstop, 0u);
  // Released, but the last command came before the release: still latched.
  in_.estop = false;
  out = tick(false);
  EXPECT_EQ(out.state, CommsState::kEstop);
  out = tick(false);
  EXPECT_EQ(out.state, CommsState::kEstop);
  // A command received after the release clears it; the wheels ramp up from zero.
  out = tick(true);
  EXPECT_EQ(out.state, CommsState::kDriving);
  EXPECT_NEAR(out.wheels.left_mps, 0.02, 1e-9);
  EXPECT_EQ(iface_.counters().estops, 1u);
  EXPECT_EQ(iface_.counters().estop_clears, 1u);
}

// The operator's e-stop (operator.state, docs/security.md): zero in the same cycle, latched as the
// drive base's is, until a command received after the release.
TEST_F(Comms, OperatorEstopZeroesInTheSameCycleAndLatches) {
  drive_to(1.0);
  in_.operator_estop = true;
  CommsOutput out = tick();
  EXPECT_EQ(out.state, CommsState::kEstop);
  EXPECT_EQ(out.wheels.left_mps, 0.0);
  EXPECT_EQ(out.wheels.right_mps, 0.0);
  EXPECT_NE(out.status.fault_flags & msg::kFaultEstop, 0u);
  EXPECT_EQ(tick(true).state, CommsState::kEstop);  // commands do not clear it while engaged
  in_.operator_estop = false;
  EXPECT_EQ(tick(false).state, CommsState::kEstop);
  out = tick(true);
  EXPECT_EQ(out.state, CommsState::kDriving);
  EXPECT_NEAR(out.wheels.left_mps, 0.02, 1e-9);
}

TEST_F(Comms, OperatorPauseHoldsZeroAndResumesWithoutANewCommand) {
  drive_to(1.0);
  in_.operator_pause = true;
  CommsOutput out = tick(true);
  EXPECT_EQ(out.state, CommsState::kOperatorPause);
  EXPECT_EQ(out.wheels.left_mps, 0.0);
  EXPECT_EQ(out.status.comms_state, CommsState::kOperatorPause);
  for (int i = 0; i < 10; ++i)
    EXPECT_EQ(tick(true).wheels.left_mps, 0.0);
  in_.operator_pause = false;
  out = tick(true);
  EXPECT_EQ(out.state, CommsState::kDriving);
  EXPECT_NEAR(out.wheels.left_mps, 0.02, 1e-9);
  EXPECT_STREQ(to_string(CommsState::kOperatorPause), "paused (operator)");
}

TEST_F(Comms, StatusTimeoutFaultsAndStops) {
  drive_to(1.0);
  for (int i = 0; i < 5; ++i)
    EXPECT_EQ(tick(true, false).state, CommsState::kDriving);
  CommsOutput out = tick(true, false);
  EXPECT_EQ(out.state, CommsState::kFaultNoStatus);
  EXPECT_NE(out.status.fault_flags & msg::kFaultNoStatus, 0u);
  EXPECT_EQ(out.status.status_age_ns, 120 * rcs::kNanosPerMilli);
  EXPECT_NEAR(out.wheels.left_mps, 0.96, 1e-9);
  for (int i = 0; i < 30; ++i)
    out = tick(true, false);
  EXPECT_EQ(out.wheels.left_mps, 0.0);
  EXPECT_EQ(iface_.counters().status_faults, 1u);
  out = tick(true, true);
  EXPECT_EQ(out.state, CommsState::kDriving);
}

TEST_F(Comms, NoStatusEverFaultsAfterTheTimeout) {
  in_.has_status = false;
  for (int i = 0; i < 6; ++i)
    EXPECT_NE(tick(true, false).state, CommsState::kFaultNoStatus);
  EXPECT_EQ(tick(true, false).state, CommsState::kFaultNoStatus);
}

TEST_F(Comms, SupervisorStopRampsDownAndResumes) {
  drive_to(0.4);
  in_.stop_requested = true;
  CommsOutput out = tick();
  EXPECT_EQ(out.state, CommsState::kStoppingSupervisor);
  EXPECT_NEAR(out.wheels.left_mps, 0.36, 1e-9);
  for (int i = 0; i < 10; ++i)
    out = tick();
  EXPECT_EQ(out.wheels.left_mps, 0.0);
  in_.stop_requested = false;
  EXPECT_EQ(tick().state, CommsState::kDriving);
}

// Bus-off: no command reaches the base (its own watchdog stops it), so the wheels go to zero in
// the same cycle, whatever the commands say, and the drive resumes from zero when it ends.
TEST_F(Comms, BusOffHoldsZeroAtOnceAsItsOwnFaultAndResumesFromZero) {
  drive_to(1.0);
  in_.bus_off = true;
  CommsOutput out = tick(true, false);
  EXPECT_EQ(out.state, CommsState::kFaultBusOff);
  EXPECT_EQ(out.wheels.left_mps, 0.0);
  EXPECT_EQ(out.wheels.right_mps, 0.0);
  EXPECT_NE(out.status.fault_flags & msg::kFaultBusOff, 0u);
  for (int i = 0; i < 50; ++i)
    out = tick(true, false);  // a second: still bus-off, not the no-status fault
  EXPECT_EQ(out.state, CommsState::kFaultBusOff);
  EXPECT_EQ(out.wheels.mode, WheelMode::kBrake);
  EXPECT_EQ(iface_.counters().bus_offs, 1u);
  EXPECT_EQ(iface_.counters().status_faults, 0u);
  in_.bus_off = false;
  out = tick();
  EXPECT_EQ(out.state, CommsState::kDriving);
  EXPECT_EQ(out.status.fault_flags & msg::kFaultBusOff, 0u);
  EXPECT_NEAR(out.wheels.left_mps, 0.02, 1e-12);  // from zero, at the acceleration limit
}

TEST_F(Comms, NoAllocationsPerCycle) {
  int i = 0;
  speed_ = 1.0;
  EXPECT_EQ(test::allocations_in_steady_state(5, 500, [&] { tick(++i % 40 < 30); }), 0u);
}

}  // namespace
}  // namespace traverse::planning::comms
