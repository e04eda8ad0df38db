// FollowerNode in lockstep (DESIGN.md sections 1, 3 and 7; paper section 5): waypoints straight
// ahead on a free WM1 grid drive forward, an obstacle ahead makes it turn, no waypoints or a
// stale pose or grid stop it, a bumper hit backs up (REVERSE_FROM_BUMPER, negative speed) and
// returns to NORMAL once it has backed far enough, as the module status shows; a cycle allocates
// nothing.
#include "planning/bg1_follower/follower_node.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>

#include "tests/support/alloc_guard.hpp"
#include "tests/support/local_channel.hpp"

namespace traverse::planning::nodes {
namespace {

using behaviours::Behaviour;
using traverse::test::LocalChannel;
constexpr rcs::Nanos kStep = 100 * rcs::kNanosPerMilli;
constexpr int kN = msg::kLocalGridSize;

class FollowerLockstep : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(node_.ok());
    node_.bind_command(command_.reader());
    node_.bind(waypoints_.reader(), grid_.reader(), pose_.reader(), vehicle_.reader(),
               drive_.writer());
    drive_reader_ = drive_.reader();
    grid_msg_->origin_x_m = -20.0;  // the vehicle at the centre
    grid_msg_->origin_y_m = -20.0;
    grid_msg_->cell_size_m = 0.2;
  }
  void start() {
    command_.writer().write(rcs::NodeCommand{++serial_, rcs::CommandVerb::kStart, 0, {}});
  }
  // Waypoints 0.6 m apart from the vehicle straight along +x, 12 m.
  void straight_waypoints() {
    msg::WaypointList list;
    list.generation = ++list_generation_;
    list.count = 21;
    for (std::size_t i = 0; i < list.count; ++i)
      list.points[i] = {static_cast<float>(0.6 * static_cast<double>(i)), 0.0f};
    list.goal_x_m = 12.0f;
    list.goal_y_m = 0.0f;
    waypoints_.writer().write(list);
  }
  void obstacle(double x0, double x1, double y0, double y1) {
    for (int row = 0; row < kN; ++row)
      for (int col = 0; col < kN; ++col) {
        const double x = -20.0 + (col + 0.5) * 0.2, y = -20.0 + (row + 0.5) * 0.2;
        if (x >= x0 && x <= x1 && y >= y0 && y <= y1)
          grid_msg_->cells[row * kN + col] = mapping::kCostLethal;
      }
  }

  void cycle() {
    if (send_pose_) {
      msg::LocalPose p;
      p.stamp_ns = now_;
      p.x_m = x_;
      p.speed_mps = speed_;
      p.valid = 1;
      pose_.writer().write(p);
    }
    if (send_grid_) {
      grid_msg_->stamp_ns = now_;
      grid_.writer().write(*grid_msg_);
    }
    msg::VehicleStatus v;
    v.stamp_ns = now_;
    v.bumper_bits = bumper_;
    v.motor_current_left_a = 2.0;
    v.motor_current_right_a = 2.0;
    v.wheel_speed_left_mps = speed_;
    v.wheel_speed_right_mps = speed_;
    vehicle_.writer().write(v);
    node_.run_cycle(rcs::CycleContext{now_, kStep, now_ + kStep, cycle_});
    now_ += kStep;
    ++cycle_;
  }
  msg::DriveCommand last() {
    msg::DriveCommand c;
    EXPECT_TRUE(drive_reader_.read(c).is_new());
    return c;
  }
  Behaviour status_behaviour() const {
    return static_cast<Behaviour>(node_.last_status().module[0]);
  }

  FollowerNode node_;
  LocalChannel<rcs::NodeCommand> command_;
  LocalChannel<msg::WaypointList> waypoints_;
  LocalChannel<msg::LocalCostGrid> grid_;
  LocalChannel<msg::LocalPose> pose_;
  LocalChannel<msg::VehicleStatus> vehicle_;
  LocalChannel<msg::DriveCommand> drive_;
  rcs::ChannelReader<msg::DriveCommand> drive_reader_;
  std::unique_ptr<msg::LocalCostGrid> grid_msg_ = std::make_unique<msg::LocalCostGrid>();
  std::uint32_t serial_ = 0;
  std::uint64_t list_generation_ = 0;
  rcs::Nanos now_ = 3 * rcs::kNanosPerSecond;
  std::uint64_t cycle_ = 0;
  double x_ = 0.0;
  double speed_ = 0.0;
  std::uint8_t bumper_ = 0;
  bool send_pose_ = true;
  bool send_grid_ = true;
};

TEST_F(FollowerLockstep, StraightAheadOnAFreeGridDrivesForward) {
  straight_waypoints();
  start();
  cycle();
  const msg::DriveCommand c = last();
  EXPECT_EQ(c.mode, msg::DriveMode::kVelocity);
  EXPECT_NEAR(c.speed_mps, 1.2, 1e-9);  // the fastest straight arc of the normal set
  EXPECT_NEAR(c.turn_rate_rad_s, 0.0, 1e-9);
  EXPECT_EQ(c.stamp_ns, now_ - kStep);
  EXPECT_EQ(node_.stop_reason(), StopReason::kNone);
  EXPECT_EQ(status_behaviour(), Behaviour::kNormal);
  EXPECT_EQ(node_.last_status().module[2] & kFollowerBlocked, 0);
  EXPECT_EQ(node_.waypoint_generation(), 1u);
  cycle();
  EXPECT_EQ(last().sequence, c.sequence + 1);
}

TEST_F(FollowerLockstep, ObstacleAheadMakesItTurn) {
  obstacle(1.4, 3.0, -0.8, 0.8);
  straight_waypoints();
  start();
  cycle();
  const msg::DriveCommand c = last();
  EXPECT_EQ(c.mode, msg::DriveMode::kVelocity);
  EXPECT_GT(std::abs(c.turn_rate_rad_s), 0.2);
  EXPECT_FALSE(node_.last_follower().blocked);
  EXPECT_GT(node_.last_follower().rejected_lethal, 0u);  // the straight arcs hit the block
}

TEST_F(FollowerLockstep, NoWaypointsStops) {
  start();
  cycle();
  msg::DriveCommand c = last();
  EXPECT_EQ(c.mode, msg::DriveMode::kStop);
  EXPECT_EQ(c.speed_mps, 0.0);
  EXPECT_EQ(node_.stop_reason(), StopReason::kNoWaypoints);
  EXPECT_EQ(node_.last_status().module[3], static_cast<std::uint8_t>(StopReason::kNoWaypoints));
  straight_waypoints();
  cycle();
  EXPECT_EQ(last().mode, msg::DriveMode::kVelocity);
  // An empty plan (the planner found no path) stops again.
  msg::WaypointList empty;
  empty.generation = ++list_generation_;
  waypoints_.writer().write(empty);
  cycle();
  EXPECT_EQ(last().mode, msg::DriveMode::kStop);
  EXPECT_EQ(node_.stop_reason(), StopReason::kNoWaypoints);
}

TEST_F(FollowerLockstep, StalePoseOrGridStops) {
  straight_waypoints();
  start();
  cycle();
  ASSERT_EQ(last().mode, msg::DriveMode::kVelocity);
  send_pose_ = false;
  cycle();  // 100 ms
  cycle();  // 200 ms
  cycle();  // 300 ms: still within the timeout
  EXPECT_EQ(last().mode, msg::DriveMode::kVelocity);
  cycle();  // 400 ms
  EXPECT_EQ(last().mode, msg::DriveMode::kStop);
  EXPECT_EQ(node_.stop_reason(), StopReason::kStalePose);
  send_pose_ = true;
  cycle();
  EXPECT_EQ(last().mode, msg::DriveMode::kVelocity);
  send_grid_ = false;
  for (int i = 0; i < 11; ++i)
    cycle();
  EXPECT_EQ(last().mode, msg::DriveMode::kStop);
  EXPECT_EQ(node_.stop_reason(), StopReason::kStaleGrid);
}

TEST_F(FollowerLockstep, NotStartedOrStoppedSendsStop) {
  straight_waypoints();
  cycle();
  EXPECT_EQ(last().mode, msg::DriveMode::kStop);
  EXPECT_EQ(node_.stop_reason(), StopReason::kNotExecuting);
  start();
  cycle();
  EXPECT_EQ(last().mode, msg::DriveMode::kVelocity);
  command_.writer().write(rcs::NodeCommand{++serial_, rcs::CommandVerb::kStop, 0, {}});
  cycle();
  EXPECT_EQ(last().mode, msg::DriveMode::kStop);
  EXPECT_EQ(node_.last_status().state, rcs::NodeState::kDone);
}

TEST_F(FollowerLockstep, BumperHitReversesThenReturnsToNormal) {
  straight_waypoints();
  start();
  speed_ = 0.5;
  cycle();
  ASSERT_EQ(status_behaviour(), Behaviour::kNormal);
  bumper_ = msg::kBumperFront;
  cycle();
  bumper_ = 0;
  msg::DriveCommand c = last();
  EXPECT_EQ(status_behaviour(), Behaviour::kReverseFromBumper);
  EXPECT_EQ(c.mode, msg::DriveMode::kVelocity);
  EXPECT_NEAR(c.speed_mps, -0.4, 1e-9);
  EXPECT_NEAR(c.turn_rate_rad_s, 0.0, 1e-9);
  EXPECT_NE(node_.last_status().module[2] & kFollowerOverridden, 0);
  // The vehicle backs at 0.4 m/s: 0.6 m takes 15 cycles of 100 ms.
  speed_ = -0.4;
  int cycles = 0;
  while (status_behaviour() == Behaviour::kReverseFromBumper && cycles < 40) {
    x_ -= 0.04;
    cycle();
    ++cycles;
    const msg::DriveCommand backing = last();
    if (status_behaviour() == Behaviour::kReverseFromBumper) {
      EXPECT_LT(backing.speed_mps, 0.0);
    }
  }
  EXPECT_GE(cycles, 14);
  EXPECT_LE(cycles, 16);
  EXPECT_EQ(status_behaviour(), Behaviour::kNormal);
  EXPECT_EQ(node_.behaviour_status().reason, behaviours::TransitionReason::kReversedEnough);
  EXPECT_EQ(
      node_.behaviour_status().entries[static_cast<std::size_t>(Behaviour::kReverseFromBumper)],
      1u);
  speed_ = 0.0;
  cycle();
  EXPECT_GT(last().speed_mps, 0.0);  // forward again
}

// Both cameras lost (docs/faults.md): with the eyes' status bound, no new pair from either eye
// for longer than [perception] max_pair_age_s stops the drive (kStop: BG0 ramps down), one eye
// is enough to go on, and pairs again drive on. The age counts from the start of driving.
TEST_F(FollowerLockstep, NoFreshStereoPairFromEitherEyeStopsUntilPairsReturn) {
  LocalChannel<rcs::NodeStatus> left, right;
  node_.bind_perception(left.reader(), right.reader());
  rcs::NodeStatus eye[2];
  const auto pair = [&](int e) {
    std::uint32_t frames = 0;
    std::memcpy(&frames, eye[e].module, sizeof frames);
    ++frames;
    std::memcpy(eye[e].module, &frames, sizeof frames);
    ++eye[e].heartbeat;
    (e == 0 ? left : right).writer().write(eye[e]);
  };
  const auto status_only = [&](int e) {  // a heartbeat with no new pair
    ++eye[e].heartbeat;
    (e == 0 ? left : right).writer().write(eye[e]);
  };
  straight_waypoints();
  start();
  for (int i = 0; i < 11; ++i) {  // 0 to 1.0 s from the start with no pair: not over the limit
    status_only(0);
    status_only(1);
    cycle();
  }
  EXPECT_EQ(node_.stop_reason(), StopReason::kNone);
  EXPECT_EQ(last().mode, msg::DriveMode::kVelocity);
  status_only(0);
  cycle();  // 1.1 s
  EXPECT_EQ(node_.stop_reason(), StopReason::kNoPerception);
  EXPECT_EQ(last().mode, msg::DriveMode::kStop);
  EXPECT_EQ(node_.last_status().module[3], static_cast<std::uint8_t>(StopReason::kNoPerception));
  pair(1);  // the right eye alone is enough
  cycle();
  EXPECT_EQ(node_.stop_reason(), StopReason::kNone);
  for (int i = 0; i < 10; ++i) {
    pair(1);
    status_only(0);
    cycle();
  }
  EXPECT_EQ(node_.stop_reason(), StopReason::kNone);
  for (int i = 0; i < 11; ++i) {  // both silent 1.1 s
    status_only(0);
    status_only(1);
    cycle();
  }
  EXPECT_EQ(node_.stop_reason(), StopReason::kNoPerception);
  pair(0);
  cycle();
  EXPECT_EQ(node_.stop_reason(), StopReason::kNone);
  EXPECT_EQ(last().mode, msg::DriveMode::kVelocity);
}

// Without the eyes bound (a vehicle with no cameras), the rule is off.
TEST_F(FollowerLockstep, UnboundEyesNeverStopTheDrive) {
  straight_waypoints();
  start();
  for (int i = 0; i < 30; ++i)
    cycle();
  EXPECT_EQ(node_.stop_reason(), StopReason::kNone);
}

TEST_F(FollowerLockstep, NoAllocationsPerCycle) {
  obstacle(3.0, 4.0, -0.4, 0.4);
  straight_waypoints();
  start();
  int i = 0;
  EXPECT_EQ(traverse::test::allocations_in_steady_state(10, 200,
                                                        [&] {
                                                          if (++i % 10 == 0)
                                                            straight_waypoints();
                                                          bumper_ = i % 50 == 0 ? 1 : 0;
                                                          cycle();
                                                        }),
            0u);
}

}  // namespace
}  // namespace traverse::planning::nodes
