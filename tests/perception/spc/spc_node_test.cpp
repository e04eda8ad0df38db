// SpcNode in lockstep at 20 Hz (paper section 3.1; DESIGN.md sections 1 and 3): a bumper hit in
// VehicleStatus becomes one contact batch of lethal cells just ahead of the pose (worked out by
// hand for a pose turned 90 degrees), the event shows in the module status, a cycle without a
// new status publishes nothing, and a cycle allocates nothing.
#include "perception/spc/spc_node.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>

#include "tests/support/alloc_guard.hpp"
#include "tests/support/local_channel.hpp"

namespace traverse::perception {
namespace {

constexpr rcs::Nanos kStep = 50 * rcs::kNanosPerMilli;  // 20 Hz

class SpcLockstep : public ::testing::Test {
 protected:
  void SetUp() override {
    node_.bind_command(commands_.reader());
    node_.bind_status(node_status_.writer());
    node_.bind(status_.reader(), pose_.reader(), contact_.writer());
    contact_reader_ = contact_.reader();
    commands_.writer().write(rcs::NodeCommand{1, rcs::CommandVerb::kStart, 0, {}});
    pose_msg_.x_m = 2.0;
    pose_msg_.y_m = 3.0;
    pose_msg_.yaw_rad = std::numbers::pi / 2.0;  // facing local +y
    pose_msg_.valid = 1;
    vehicle_.range_left_m = 10.0;  // infrared sees nothing
    vehicle_.range_right_m = 10.0;
  }

  // One cycle: POSE and BG0 publish first (they run faster), then SPc.
  void cycle(bool publish_status = true) {
    pose_msg_.stamp_ns = now_;
    pose_.writer().write(pose_msg_);
    if (publish_status) {
      vehicle_.stamp_ns = now_;
      status_.writer().write(vehicle_);
    }
    node_.run_cycle(rcs::CycleContext{now_, kStep, now_ + kStep, cycle_});
    now_ += kStep;
    ++cycle_;
  }

  SpcNode node_{ContactParams{}};
  test::LocalChannel<rcs::NodeCommand> commands_;
  test::LocalChannel<rcs::NodeStatus> node_status_;
  test::LocalChannel<msg::VehicleStatus> status_;
  test::LocalChannel<msg::LocalPose> pose_;
  test::LocalChannel<msg::CostCellBatch> contact_{rcs::ChannelMode::kQueued, 8};
  rcs::ChannelReader<msg::CostCellBatch> contact_reader_;
  msg::LocalPose pose_msg_;
  msg::VehicleStatus vehicle_;
  rcs::Nanos now_ = 1 * rcs::kNanosPerSecond;
  std::uint64_t cycle_ = 0;
};

TEST_F(SpcLockstep, BumperHitGivesLethalCellsAheadOfThePose) {
  for (int i = 0; i < 5; ++i)
    cycle();
  msg::CostCellBatch batch;
  EXPECT_FALSE(contact_reader_.read(batch).is_new()) << "no contact, no batch";
  EXPECT_EQ(node_.counters().cycles_run, 5u);

  vehicle_.bumper_bits = msg::kBumperFront;
  cycle();
  ASSERT_TRUE(contact_reader_.read(batch).is_new());
  EXPECT_EQ(batch.source, msg::CostSource::kContact);
  EXPECT_EQ(batch.frame, msg::MapFrame::kLocal);
  EXPECT_EQ(batch.stamp_ns, now_ - kStep);
  // Defaults: bumper at x = 0.5, 0.6 m wide, one 0.2 m row of cells 0.2 m deep, so centres at
  // vehicle (0.6, -0.2), (0.6, 0), (0.6, 0.2). Turned 90 degrees left at (2, 3):
  // local = (2 - y, 3 + x), i.e. (2.2, 3.6), (2.0, 3.6), (1.8, 3.6).
  ASSERT_EQ(batch.count, 3u);
  const double want_x[3] = {2.2, 2.0, 1.8};
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(batch.cells[i].cost, kContactLethalCost);
    EXPECT_NEAR(batch.cells[i].x_m, want_x[i], 1e-5);
    EXPECT_NEAR(batch.cells[i].y_m, 3.6, 1e-5);
  }
  EXPECT_TRUE(node_.last_events().bumper_hit);
  EXPECT_EQ(node_.counters().bumper_hits, 1u);
  const rcs::NodeStatus& status = node_.last_status();
  EXPECT_EQ(status.module[0] & kSpcBumperHit, kSpcBumperHit);
  EXPECT_EQ(status.module[1], msg::kBumperFront);
  std::uint32_t hits = 0;
  std::memcpy(&hits, status.module + 4, 4);
  EXPECT_EQ(hits, 1u);

  // Still pressed: lethal cells again, but not a new hit.
  cycle();
  ASSERT_TRUE(contact_reader_.read(batch).is_new());
  EXPECT_EQ(batch.count, 3u);
  EXPECT_FALSE(node_.last_events().bumper_hit);
  EXPECT_EQ(node_.counters().bumper_hits, 1u);
  EXPECT_EQ(node_.last_status().module[0] & kSpcBumperHit, 0);

  // No new VehicleStatus this cycle: nothing is run or published.
  cycle(false);
  EXPECT_FALSE(contact_reader_.read(batch).is_new());
  EXPECT_EQ(node_.counters().cycles_run, 7u);

  // Released: no cells.
  vehicle_.bumper_bits = 0;
  cycle();
  EXPECT_FALSE(contact_reader_.read(batch).is_new());
  EXPECT_EQ(node_.counters().batches, 2u);
}

TEST_F(SpcLockstep, NoPoseNoCells) {
  pose_msg_.valid = 0;
  vehicle_.bumper_bits = msg::kBumperLeft;
  for (int i = 0; i < 3; ++i)
    cycle();
  msg::CostCellBatch batch;
  EXPECT_FALSE(contact_reader_.read(batch).is_new());
  EXPECT_EQ(node_.counters().cycles_run, 0u);
}

TEST_F(SpcLockstep, NoAllocationsPerCycle) {
  int i = 0;
  EXPECT_EQ(test::allocations_in_steady_state(5, 200,
                                              [&] {
                                                vehicle_.bumper_bits =
                                                    (++i % 10 < 3) ? msg::kBumperRight : 0;
                                                cycle();
                                              }),
            0u);
  EXPECT_GT(node_.counters().bumper_hits, 10u);
}

}  // namespace
}  // namespace traverse::perception
