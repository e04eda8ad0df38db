// The mission supervisor in virtual time at 1 Hz with a mock vehicle closing on the goal:
// success, time-out and stuck at exact times, faults that stop the vehicle, GPS loss that
// degrades, the commands issued (with serials), and no allocations per cycle.
#include "planning/mission/mission_supervisor.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "tests/support/alloc_guard.hpp"

namespace traverse::planning::supervisor {
namespace {

constexpr rcs::Nanos kSecond = rcs::kNanosPerSecond;

MissionGoal test_goal() {
  MissionGoal g;
  g.utm_zone = 17;
  g.north = true;
  g.easting_m = 500'000.0;
  g.northing_m = 4'000'000.0;
  g.tolerance_m = 2.0;
  g.time_limit_s = 240.0;
  return g;
}

std::vector<CommandType> types(const SupervisorOutput& out) {
  std::vector<CommandType> v;
  for (const SupervisorCommand& c : out.commands)
    v.push_back(c.type);
  return v;
}

// The vehicle starts 100 m west of the goal; `speed` m/s toward it (a function of time).
class Mission : public ::testing::Test {
 protected:
  explicit Mission(SupervisorConfig config = {}) : sup_(test_goal(), config) {}
  SupervisorOutput tick() {
    in_.now = now_;
    in_.has_global_pose = true;
    in_.utm_zone = 17;
    in_.north = true;
    in_.global_position = {500'000.0 - distance_, 4'000'000.0};
    if (gps_ok_)
      in_.gps_fix_at = now_;
    for (std::size_t i = 0; i < kModuleCount; ++i) {
      if (!(silent_ >= 0 && static_cast<std::size_t>(silent_) == i))
        in_.modules[i].updated_at = now_;
    }
    const SupervisorOutput out = sup_.cycle(in_);
    now_ += kSecond;
    distance_ -= speed_;
    return out;
  }
  // Runs until the mission ends (or `limit` s); returns the time of the final state.
  rcs::Nanos run_to_end(int limit = 400) {
    for (int i = 0; i < limit; ++i) {
      const rcs::Nanos at = now_;
      last_ = tick();
      if (is_final(last_.state))
        return at;
    }
    return -1;
  }

  MissionSupervisor sup_;
  SupervisorInputs in_;
  SupervisorOutput last_;
  rcs::Nanos now_ = 0;
  double distance_ = 100.0;
  double speed_ = 1.0;
  bool gps_ok_ = true;
  int silent_ = -1;
};

TEST_F(Mission, IdleUntilStartedThenStartAndGoalCommands) {
  SupervisorOutput out = tick();
  EXPECT_EQ(out.state, MissionState::kIdle);
  EXPECT_TRUE(out.commands.empty());
  ASSERT_TRUE(sup_.start(now_));
  EXPECT_FALSE(sup_.start(now_));
  out = tick();
  EXPECT_EQ(out.state, MissionState::kRunning);
  EXPECT_EQ(types(out), (std::vector{CommandType::kStart, CommandType::kSendGoal}));
  EXPECT_EQ(out.commands[0].serial, 1u);
  EXPECT_EQ(out.commands[1].serial, 2u);
  EXPECT_TRUE(tick().commands.empty());
}

// The operator's set_goal (docs/security.md): idle, the goal is replaced and sent at the start;
// running, it is sent at the next cycle; the mission then succeeds at the new goal, not the old.
TEST_F(Mission, OperatorGoalIsSentAtTheNextCycleAndDecidesSuccess) {
  ASSERT_TRUE(sup_.set_goal(500'010.0, 4'000'000.0, 17, true));
  EXPECT_TRUE(tick().commands.empty());  // idle: nothing sent yet
  sup_.start(now_);
  EXPECT_EQ(types(tick()), (std::vector{CommandType::kStart, CommandType::kSendGoal}));
  EXPECT_EQ(sup_.goal().easting_m, 500'010.0);
  EXPECT_EQ(sup_.goal().tolerance_m, 2.0);                       // tolerance and time limit stay
  ASSERT_TRUE(sup_.set_goal(499'950.0, 4'000'000.0, 17, true));  // 50 m west of the old goal
  const SupervisorOutput sent = tick();
  EXPECT_EQ(types(sent), (std::vector{CommandType::kSendGoal}));
  EXPECT_TRUE(tick().commands.empty());  // once
  // The vehicle starts 100 m west of 500 000 at 1 m/s: within the 2 m tolerance of 499 950 at
  // 48 s (the old goal would have taken 98 s).
  const rcs::Nanos end = run_to_end();
  EXPECT_EQ(last_.state, MissionState::kSucceeded);
  EXPECT_EQ(rcs::to_seconds(end), 48.0);
  EXPECT_FALSE(sup_.set_goal(500'000.0, 4'000'000.0, 17, true));  // the mission has ended
}

TEST_F(Mission, SucceedsWithinToleranceAndSavesMaps) {
  sup_.start(0);
  // 100 m at 1 m/s: 2 m from the goal at 98 s.
  EXPECT_EQ(run_to_end(), 98 * kSecond);
  EXPECT_EQ(last_.state, MissionState::kSucceeded);
  EXPECT_DOUBLE_EQ(last_.distance_to_goal_m, 2.0);
  EXPECT_DOUBLE_EQ(last_.elapsed_s, 98.0);
  EXPECT_EQ(types(last_), (std::vector{CommandType::kStopVehicle, CommandType::kSaveMaps}));
  EXPECT_EQ(last_.commands[0].serial, 3u);  // after start (1) and goal (2)
  EXPECT_EQ(last_.commands[1].stamp, 98 * kSecond);
  // Final: nothing more is sent.
  EXPECT_TRUE(tick().commands.empty());
  EXPECT_EQ(sup_.state(), MissionState::kSucceeded);
}

TEST_F(Mission, TimesOutAtTheLimit) {
  speed_ = 0.1;  // 2 m every 20 s: progress enough not to be stuck, too slow to arrive
  sup_.start(0);
  EXPECT_EQ(run_to_end(), 240 * kSecond);
  EXPECT_EQ(last_.state, MissionState::kFailedTimeout);
  EXPECT_EQ(types(last_), (std::vector{CommandType::kStopVehicle}));
}

class MissionSavingFailures : public Mission {
 protected:
  static SupervisorConfig config() {
    SupervisorConfig c;
    c.save_maps_on_failure = true;
    return c;
  }
  MissionSavingFailures() : Mission(config()) {}
};

TEST_F(MissionSavingFailures, TimeOutSavesTheMapNotTheRouteWhenConfigured) {
  speed_ = 0.1;
  sup_.start(0);
  EXPECT_EQ(run_to_end(), 240 * kSecond);
  EXPECT_EQ(types(last_), (std::vector{CommandType::kStopVehicle, CommandType::kSaveWorldMap}));
}

TEST_F(Mission, StuckWhenNoProgressOverTheWindow) {
  sup_.start(0);
  for (int i = 0; i < 30; ++i)
    tick();      // t = 0..29: 100 m down to 71 m; the last 2 m step recorded at 28 s (72 m)
  speed_ = 0.0;  // t = 30 on: stopped at 70 m, which is itself 2 m less: anchored at 30 s
  EXPECT_EQ(run_to_end(), 90 * kSecond);
  EXPECT_EQ(last_.state, MissionState::kFailedStuck);
  EXPECT_EQ(types(last_), (std::vector{CommandType::kStopVehicle}));
}

TEST_F(Mission, WanderingBackAndForthIsStuck) {
  sup_.start(0);
  // Oscillating between 100 and 99 m never makes 2 m of progress: running through 59 s, stuck
  // at exactly the 60 s window.
  for (int i = 0; i < 60; ++i) {
    speed_ = i % 2 == 0 ? 1.0 : -1.0;
    ASSERT_EQ(tick().state, MissionState::kRunning) << i;
  }
  EXPECT_EQ(now_, 60 * kSecond);
  EXPECT_EQ(tick().state, MissionState::kFailedStuck);
}

class MissionCountingTravel : public Mission {
 protected:
  static SupervisorConfig config() {
    SupervisorConfig c;
    c.stuck_min_travel_m = 5.0;
    return c;
  }
  MissionCountingTravel() : Mission(config()) {}
};

TEST_F(MissionCountingTravel, BackingOutOfATrapIsNotStuckButWanderingStillIs) {
  sup_.start(0);
  // 100 s driving away from the goal at 1 m/s (out of a cul-de-sac): travel, not stuck.
  speed_ = -1.0;
  for (int i = 0; i < 100; ++i) {
    last_ = tick();
    ASSERT_EQ(last_.state, MissionState::kRunning) << i;
  }
  // Then back and forth within a metre: stuck one window after the last 5 m of travel.
  for (int i = 0; i < 100 && last_.state == MissionState::kRunning; ++i) {
    speed_ = i % 2 == 0 ? 1.0 : -1.0;
    last_ = tick();
  }
  EXPECT_EQ(last_.state, MissionState::kFailedStuck);
  EXPECT_LE(now_, 100 * kSecond + 62 * kSecond);
}

TEST_F(Mission, FatalModuleStopsTheVehicle) {
  sup_.start(0);
  for (int i = 0; i < 10; ++i)
    tick();
  in_.modules[static_cast<std::size_t>(ModuleId::kFollower)].health = Health::kFatal;
  const SupervisorOutput out = tick();
  EXPECT_EQ(out.state, MissionState::kFailedFault);
  EXPECT_EQ(out.fault, FaultReason::kModuleFatal);
  EXPECT_EQ(out.fault_module, ModuleId::kFollower);
  EXPECT_EQ(types(out), (std::vector{CommandType::kStopVehicle}));  // no save: maps suspect
}

TEST_F(Mission, SilentCriticalModuleFailsSilentOtherDegrades) {
  sup_.start(0);
  silent_ = static_cast<int>(ModuleId::kSp1Left);  // last heard at t = 0
  for (int i = 0; i < 3; ++i)
    EXPECT_EQ(tick().degraded & kDegradedModule, 0u) << i;  // 0, 1, 2 s: not over 2 s yet
  const SupervisorOutput degraded = tick();                 // 3 s
  EXPECT_EQ(degraded.state, MissionState::kRunning);
  EXPECT_NE(degraded.degraded & kDegradedModule, 0u);
  silent_ = static_cast<int>(ModuleId::kComms);     // last heard at 3 s
  EXPECT_EQ(tick().state, MissionState::kRunning);  // 4 s
  EXPECT_EQ(tick().state, MissionState::kRunning);  // 5 s
  const SupervisorOutput out = tick();              // 6 s: 3 s > 2 s
  EXPECT_EQ(out.state, MissionState::kFailedFault);
  EXPECT_EQ(out.fault, FaultReason::kModuleStale);
  EXPECT_EQ(out.fault_module, ModuleId::kComms);
}

TEST_F(Mission, StaleGpsDegradesToLocalPoseAndRecovers) {
  sup_.start(0);
  for (int i = 0; i < 11; ++i)
    tick();  // GPS fixes up to t = 10
  gps_ok_ = false;
  EXPECT_TRUE(tick().commands.empty());  // 11 s
  EXPECT_TRUE(tick().commands.empty());  // 12 s: exactly 2 s old, not stale yet
  SupervisorOutput out = tick();         // 13 s
  EXPECT_EQ(types(out), (std::vector{CommandType::kUseLocalPose}));
  EXPECT_NE(out.degraded & kDegradedGps, 0u);
  EXPECT_EQ(out.state, MissionState::kRunning);
  EXPECT_TRUE(tick().commands.empty());  // said once
  gps_ok_ = true;
  out = tick();
  EXPECT_EQ(types(out), (std::vector{CommandType::kUseGlobalPose}));
  EXPECT_EQ(out.degraded & kDegradedGps, 0u);
  // And the mission still ends in success on the POSE estimate.
  EXPECT_EQ(run_to_end(), 98 * kSecond);
}

TEST_F(Mission, WrongUtmZoneIsAFault) {
  sup_.start(0);
  tick();
  in_.utm_zone = 18;  // tick() resets it; use the supervisor directly
  in_.now = now_;
  const SupervisorOutput out = sup_.cycle(in_);
  EXPECT_EQ(out.state, MissionState::kFailedFault);
  EXPECT_EQ(out.fault, FaultReason::kZoneMismatch);
}

TEST_F(Mission, ClearsMapsAtStartWhenConfigured) {
  SupervisorConfig c;
  c.clear_maps_at_start = true;
  MissionSupervisor s(test_goal(), c);
  s.start(0);
  SupervisorInputs in;
  in.gps_fix_at = 0;
  const SupervisorOutput out = s.cycle(in);
  EXPECT_EQ(types(out),
            (std::vector{CommandType::kClearMaps, CommandType::kStart, CommandType::kSendGoal}));
}

TEST_F(Mission, CycleAllocatesNothing) {
  sup_.start(0);
  speed_ = 0.1;
  int i = 0;
  EXPECT_EQ(test::allocations_in_steady_state(2, 200,
                                              [&] {
                                                gps_ok_ = ++i % 10 < 5;
                                                tick();
                                              }),
            0u);
}

}  // namespace
}  // namespace traverse::planning::supervisor
