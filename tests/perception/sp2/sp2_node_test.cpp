// Sp2Node in lockstep (paper section 3.2; DESIGN.md section 1): labelled points from an eye and a
// pose become models, and once the vehicle drives through grass stereo calls an obstacle, one
// terrain-learning batch of the cells that changed; a bumper cell from SPc counts
// against the obstacle-class model under it (not the ground's); nothing is learned while the
// vehicle stands still; "clear maps" forgets the map and keeps the models; the status carries the
// counts; a cycle allocates nothing.
#include "perception/sp2/sp2_node.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <memory>

#include "perception/contact/contact_detector.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/support/local_channel.hpp"

namespace traverse::perception {
namespace {

constexpr rcs::Nanos kStep = 200 * rcs::kNanosPerMilli;  // 5 Hz

class Sp2Lockstep : public ::testing::Test {
 protected:
  void SetUp() override {
    node_.bind_command(commands_.reader());
    node_.bind_status(status_.writer());
    node_.bind({left_.reader(), rcs::ChannelReader<msg::LabelledPoints>{}}, pose_.reader(),
               contact_.reader(), terrain_.writer());
    terrain_reader_ = terrain_.reader();
    status_reader_ = status_.reader();
    commands_.writer().write(rcs::NodeCommand{1, rcs::CommandVerb::kStart, 0, {}});
    pose_msg_.valid = 1;
    pose_msg_.speed_mps = 1.0;
    // Ground 1..3 m ahead, 32 points per 0.2 m cell, in the simulator's short-grass colour.
    points_ = std::make_unique<msg::LabelledPoints>();
    points_->has_colour = 1;
    for (int col = 5; col < 15; ++col) {
      for (int row = -5; row < 5; ++row) {
        for (int k = 0; k < 32; ++k) {
          msg::LabelledPoint& p = points_->points[points_->count++];
          p.x_m = static_cast<float>((col + 0.5) * 0.2);
          p.y_m = static_cast<float>((row + 0.5) * 0.2);
          p.r = 70;
          p.g = 120;
          p.b = 45;
          p.label = msg::PointLabel::kGround;
        }
      }
    }
  }

  // Every point tall grass, labelled an obstacle by stereo.
  void make_grass() {
    for (std::uint32_t i = 0; i < points_->count; ++i) {
      msg::LabelledPoint& p = points_->points[i];
      p.label = msg::PointLabel::kObstacle;
      p.r = 120;
      p.g = 140;
      p.b = 60;
    }
  }

  void cycle(bool with_points) {
    pose_msg_.stamp_ns = now_;
    pose_.writer().write(pose_msg_);
    if (with_points) {
      points_->stamp_ns = now_;
      left_.writer().write(*points_);
    }
    node_.run_cycle(rcs::CycleContext{now_, kStep, now_ + kStep, cycle_});
    now_ += kStep;
    ++cycle_;
  }

  Sp2Node node_{TerrainLearnerParams{}};
  test::LocalChannel<rcs::NodeCommand> commands_{rcs::ChannelMode::kQueued, 8};
  test::LocalChannel<rcs::NodeStatus> status_;
  test::LocalChannel<msg::LabelledPoints> left_;
  test::LocalChannel<msg::LocalPose> pose_;
  test::LocalChannel<msg::CostCellBatch> contact_{rcs::ChannelMode::kQueued, 4};
  test::LocalChannel<msg::CostCellBatch> terrain_{rcs::ChannelMode::kQueued, 4};
  rcs::ChannelReader<msg::CostCellBatch> terrain_reader_;
  rcs::ChannelReader<rcs::NodeStatus> status_reader_;
  std::unique_ptr<msg::LabelledPoints> points_;
  msg::LocalPose pose_msg_;
  rcs::Nanos now_ = 1 * rcs::kNanosPerSecond;
  std::uint64_t cycle_ = 0;
};

TEST_F(Sp2Lockstep, DrivingIntoTheGrassSendsItsCellsOnce) {
  make_grass();
  cycle(true);
  EXPECT_EQ(node_.learner().models().count, 1);
  auto batch = std::make_unique<msg::CostCellBatch>();
  EXPECT_FALSE(terrain_reader_.read(*batch).is_new()) << "what stereo says, stereo has sent";
  // The vehicle 1.5 m ahead: its whole footprint on the grass, one pass: 250 * 20 / 21 = 238.
  pose_msg_.x_m = 1.5;
  cycle(true);
  ASSERT_TRUE(terrain_reader_.read(*batch).is_new());
  EXPECT_EQ(batch->source, msg::CostSource::kTerrainLearning);
  EXPECT_EQ(batch->count, 100);
  EXPECT_EQ(batch->cells[0].cost, 238);
  // Standing there with the same frame changes nothing: no batch.
  cycle(true);
  EXPECT_FALSE(terrain_reader_.read(*batch).is_new());
  EXPECT_EQ(node_.counters().frames, 3u);

  rcs::NodeStatus status;
  ASSERT_TRUE(status_reader_.read(status).is_new());
  std::uint32_t words[7];
  std::memcpy(words, status.module, sizeof words);
  EXPECT_EQ(words[0], 1u);    // models
  EXPECT_EQ(words[1], 3u);    // frames
  EXPECT_EQ(words[2], 100u);  // examples
  EXPECT_EQ(words[5], 100u);  // cells sent
}

TEST_F(Sp2Lockstep, ABumperCellCountsAgainstTheObstacleModelUnderIt) {
  // The cell at x 1.4..1.6 m, y 0..0.2 m is tall grass labelled obstacle: a model of its own.
  for (std::uint32_t i = 0; i < points_->count; ++i) {
    msg::LabelledPoint& p = points_->points[i];
    if (p.x_m > 1.4f && p.x_m < 1.6f && p.y_m > 0.0f && p.y_m < 0.2f) {
      p.label = msg::PointLabel::kObstacle;
      p.r = 120;
      p.g = 140;
      p.b = 60;
    }
  }
  cycle(true);
  ASSERT_EQ(node_.learner().models().count, 2);
  auto bump = std::make_unique<msg::CostCellBatch>();
  bump->source = msg::CostSource::kContact;
  bump->count = 3;
  bump->cells[0].x_m = 1.5f;  // on the grass model
  bump->cells[0].y_m = 0.1f;
  bump->cells[0].cost = kContactLethalCost;
  bump->cells[1].x_m = 1.7f;
  bump->cells[1].cost = 120;  // a slip cell, not a bump
  bump->cells[2].x_m = 2.5f;  // on the ground model: not charged to it
  bump->cells[2].cost = kContactLethalCost;
  contact_.writer().write(*bump);
  cycle(false);
  EXPECT_EQ(node_.counters().bumps, 2u);
  const TerrainModelSet& set = node_.learner().models();
  const int grass = set.models[0].obstacle_class ? 0 : 1;
  EXPECT_FLOAT_EQ(set.models[static_cast<std::size_t>(grass)].bumped,
                  TerrainLearnerParams{}.bump_vote);
  EXPECT_FLOAT_EQ(set.models[static_cast<std::size_t>(1 - grass)].bumped, 0.0f);
}

TEST_F(Sp2Lockstep, StandingStillLearnsNothing) {
  pose_msg_.speed_mps = 0.0;
  cycle(true);
  EXPECT_EQ(node_.learner().models().count, 0);
  EXPECT_EQ(node_.learner().counters().frames_not_learned, 1u);
}

TEST_F(Sp2Lockstep, ClearMapsForgetsTheMapAndKeepsTheModels) {
  make_grass();
  cycle(true);
  pose_msg_.x_m = 1.5;  // one pass: the grass model's cells go out at 238
  cycle(true);
  ASSERT_EQ(node_.learner().models().count, 1);
  commands_.writer().write(rcs::NodeCommand{2, msg::kClearMap, 0, {}});
  cycle(false);
  EXPECT_EQ(node_.state(), rcs::NodeState::kDone);
  EXPECT_EQ(node_.learner().models().count, 1);
  EXPECT_EQ(node_.learner().map().cell(7, 0)->obstacle, 0);
  // Still learning after the verb: the same frame fills the map again, and the model it joins has
  // its experience, so its cells are sent again.
  auto batch = std::make_unique<msg::CostCellBatch>();
  while (terrain_reader_.read(*batch).is_new()) {
  }
  cycle(true);
  ASSERT_TRUE(terrain_reader_.read(*batch).is_new());
  EXPECT_EQ(batch->count, 100);
}

TEST_F(Sp2Lockstep, ACycleAllocatesNothing) {
  auto bump = std::make_unique<msg::CostCellBatch>();
  bump->count = 1;
  bump->cells[0].x_m = 1.5f;
  bump->cells[0].cost = kContactLethalCost;
  const std::uint64_t allocations = test::allocations_in_steady_state(3, 20, [&] {
    contact_.writer().write(*bump);
    pose_msg_.x_m += 0.25;
    cycle(true);
  });
  EXPECT_EQ(allocations, 0u);
}

}  // namespace
}  // namespace traverse::perception
