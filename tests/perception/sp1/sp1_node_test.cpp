// Sp1Node in lockstep on a synthetic rectified pair (paper section 3.1.1; DESIGN.md sections 1
// and 3): both views of a flat textured ground with a box on it are ray-cast exactly (so every
// disparity is known), passed through the pass-through rectification stage, and the node must put
// the box into high-cost stereo cells at its position in the local frame (pose turned 90
// degrees) and the ground into low-cost ones. With POSE's history bound, a frame is placed with the
// pose interpolated at its exposure time, not the latest one, and falls back to the latest
// (counted) when its stamp is outside the history. A bad frame is counted and publishes nothing, a
// frame before any pose publishes nothing, and a cycle allocates nothing.
#include "perception/sp1/sp1_node.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <numbers>
#include <vector>

#include "tests/perception/sp1/synthetic_pair.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/support/local_channel.hpp"

namespace traverse::perception {
namespace {

using namespace synthetic;

// Local to vehicle frame for the test's pose (the inverse of VehicleToLocal).
PlanarPoint to_vehicle(const msg::LocalPose& pose, double x, double y) {
  const double c = std::cos(pose.yaw_rad), s = std::sin(pose.yaw_rad);
  const double dx = x - pose.x_m, dy = y - pose.y_m;
  return {c * dx + s * dy, -s * dx + c * dy};
}

class Sp1Lockstep : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(node_.ready()) << node_.why();
    node_.bind_command(commands_.reader());
    node_.bind(pose_.reader(), stereo_.writer(), negative_.writer());
    stereo_reader_ = stereo_.reader();
    commands_.writer().write(rcs::NodeCommand{1, rcs::CommandVerb::kStart, 0, {}});
    pose_msg_.x_m = 10.0;
    pose_msg_.y_m = 5.0;
    pose_msg_.yaw_rad = std::numbers::pi / 2.0;  // facing local +y
    pose_msg_.valid = 1;
  }
  void cycle(bool publish_pose = true) {
    if (publish_pose) {
      pose_msg_.stamp_ns = now_;
      pose_.writer().write(pose_msg_);
    }
    node_.run_cycle(rcs::CycleContext{now_, kStep, now_ + kStep, cycle_});
    now_ += kStep;
    ++cycle_;
  }

  PairSource source_{render(false, true), render(true, true)};
  PassThroughRectifyStage rectify_{kWidth, kHeight};
  Sp1Node node_{"sp1_left", test_config(), source_, rectify_};
  test::LocalChannel<rcs::NodeCommand> commands_;
  test::LocalChannel<msg::LocalPose> pose_;
  test::LocalChannel<msg::CostCellBatch> stereo_{rcs::ChannelMode::kQueued, 4};
  test::LocalChannel<msg::CostCellBatch> negative_{rcs::ChannelMode::kQueued, 4};
  rcs::ChannelReader<msg::CostCellBatch> stereo_reader_;
  msg::LocalPose pose_msg_;
  rcs::Nanos now_ = 1 * rcs::kNanosPerSecond;
  std::uint64_t cycle_ = 0;
};

TEST_F(Sp1Lockstep, DisparitiesMatchTheRenderedGeometry) {
  cycle();
  ASSERT_EQ(node_.counters().frames, 1u);
  // Ground straight ahead at image row v: the ray meets z = 0 at depth Z, d = f B / Z.
  const Reprojector frame(kCamera, kMount, 1, 1, 100.0);
  int checked = 0, close = 0;
  for (int v = 150; v < 230; v += 10) {
    const Point3 o = frame.to_vehicle({0, 0, 0});
    const Point3 p = frame.to_vehicle({0.0, (v - kCamera.cy) / kCamera.focal_px, 1.0});
    const double t = -o.z / (p.z - o.z);  // along the optical-frame ray with unit Z
    const double want = kCamera.focal_px * kCamera.baseline_m / t;
    for (int u = 60; u < 100; u += 5) {  // left of the box, right of the invalid border
      const std::int16_t got = node_.disparity().row(v)[u];
      if (got == kInvalidDisparity)
        continue;
      ++checked;
      close += std::fabs(got / static_cast<double>(kDisparityScale) - want) < 0.5 ? 1 : 0;
    }
  }
  EXPECT_GT(checked, 50);
  EXPECT_GE(close, checked * 95 / 100);
  EXPECT_GT(node_.last_report().valid_fraction, 0.5);
}

TEST_F(Sp1Lockstep, BoxBecomesStereoCostCellsAtItsLocalPosition) {
  cycle();
  msg::CostCellBatch batch;
  ASSERT_TRUE(stereo_reader_.read(batch).is_new());
  EXPECT_EQ(batch.source, msg::CostSource::kStereo);
  EXPECT_EQ(batch.frame, msg::MapFrame::kLocal);
  EXPECT_EQ(batch.stamp_ns, now_ - kStep);
  ASSERT_GT(batch.count, 100u);
  int box_cells = 0, ground_cells = 0, high_outside_box = 0;
  double best_x = 0.0, best_y = 0.0;
  int best = -1;
  for (std::uint16_t i = 0; i < batch.count; ++i) {
    const msg::CostCell& c = batch.cells[i];
    const PlanarPoint v = to_vehicle(pose_msg_, c.x_m, c.y_m);
    const bool in_box =
        v.x_m > kBoxX0 - 0.2 && v.x_m < kBoxX1 + 0.2 && std::fabs(v.y_m) < kBoxY + 0.2;
    if (in_box && c.cost >= 200)
      ++box_cells;
    if (!in_box && c.cost >= 125)
      ++high_outside_box;
    if (v.x_m > 2.0 && v.x_m < 3.6 && std::fabs(v.y_m) < 1.5) {
      EXPECT_LE(c.cost, 25) << "ground cell at vehicle (" << v.x_m << ", " << v.y_m << ")";
      ++ground_cells;
    }
    if (c.cost > best) {
      best = c.cost;
      best_x = c.x_m;
      best_y = c.y_m;
    }
  }
  // The box's front is 0.8 m wide: four 0.2 m cells across, lethal-looking in at least three.
  EXPECT_GE(box_cells, 3);
  EXPECT_EQ(high_outside_box, 0);
  EXPECT_GT(ground_cells, 20);
  // In the local frame the box is ahead along +y: vehicle (4..4.6, -0.4..0.4) at pose (10, 5,
  // 90 degrees) is local x in [9.6, 10.4], y in [9.0, 9.6].
  EXPECT_GE(best, 200);
  EXPECT_NEAR(best_x, 10.0, 0.6);
  EXPECT_NEAR(best_y, 9.3, 0.6);
  EXPECT_GT(node_.last_report().labels.obstacle, 500);
  EXPECT_GT(node_.last_report().labels.ground, 5000);
  EXPECT_EQ(node_.counters().cells, batch.count);
}

TEST_F(Sp1Lockstep, BadFrameIsCountedAndPublishesNothing) {
  cycle();
  const std::uint64_t generation = stereo_.writer().generation();
  source_.fail_next();
  cycle();
  EXPECT_EQ(node_.counters().frames, 1u);
  EXPECT_EQ(node_.counters().bad_frames, 1u);
  EXPECT_EQ(node_.last_error(), Sp1FrameError::kGrab);
  EXPECT_EQ(stereo_.writer().generation(), generation);
  std::uint32_t bad = 0;
  std::memcpy(&bad, node_.last_status().module + 4, 4);
  EXPECT_EQ(bad, 1u);
  cycle();
  EXPECT_EQ(node_.counters().frames, 2u);
  EXPECT_EQ(stereo_.writer().generation(), generation + 1);
  std::uint32_t frames = 0;
  std::uint16_t valid = 0;
  std::memcpy(&frames, node_.last_status().module, 4);
  std::memcpy(&valid, node_.last_status().module + 8, 2);
  EXPECT_EQ(frames, 2u);
  EXPECT_NEAR(valid / 10000.0, node_.last_report().valid_fraction, 1e-4);
}

TEST_F(Sp1Lockstep, RectificationRefusalIsABadFrame) {
  PairSource small(std::vector<std::uint8_t>(kWidth * kHeight),
                   std::vector<std::uint8_t>(kWidth * kHeight));
  PassThroughRectifyStage wrong(kWidth / 2, kHeight / 2);  // a calibration of another size
  Sp1Node node("sp1_right", test_config(), small, wrong);
  test::LocalChannel<rcs::NodeCommand> commands;
  test::LocalChannel<msg::CostCellBatch> out{rcs::ChannelMode::kQueued, 2};
  node.bind_command(commands.reader());
  node.bind(pose_.reader(), out.writer(), out.writer());
  commands.writer().write(rcs::NodeCommand{1, rcs::CommandVerb::kStart, 0, {}});
  pose_.writer().write(pose_msg_);
  node.run_cycle(rcs::CycleContext{now_, kStep, now_ + kStep, 0});
  EXPECT_EQ(node.counters().bad_frames, 1u);
  EXPECT_EQ(node.last_error(), Sp1FrameError::kRectify);
  EXPECT_EQ(out.writer().generation(), 0u);
}

// The box's highest-cost cell of the newest stereo batch, in the local frame.
PlanarPoint box_cell(rcs::ChannelReader<msg::CostCellBatch>& reader, msg::CostCellBatch& batch) {
  EXPECT_TRUE(reader.read(batch).is_new());
  int best = -1;
  PlanarPoint at{0.0, 0.0};
  for (std::uint16_t i = 0; i < batch.count; ++i) {
    if (batch.cells[i].cost > best) {
      best = batch.cells[i].cost;
      at = {batch.cells[i].x_m, batch.cells[i].y_m};
    }
  }
  EXPECT_GE(best, 200);
  return at;
}

TEST_F(Sp1Lockstep, FramesArePlacedWithThePoseAtTheirExposureTime) {
  test::LocalChannel<msg::PoseHistory> history_channel;
  node_.bind_history(history_channel.reader());
  // The source stamps pair n at n x 200 ms; the cycles run from 1 s on. The history brackets
  // the first pair's 200 ms: halfway between (10, 4, 90 - 11.5 degrees) at 150 ms and
  // (10, 6, 90 + 11.5 degrees) at 250 ms is the fixture's pose (10, 5, 90 degrees), which puts
  // the box at local (10, 9.3). The latest pose says (0, 0, 0 degrees), where the box would be
  // at (4.3, 0).
  auto history = std::make_unique<msg::PoseHistory>();
  msg::LocalPose a = pose_msg_, b = pose_msg_;
  a.stamp_ns = 150 * rcs::kNanosPerMilli;
  a.y_m = 4.0;
  a.yaw_rad -= 0.2;
  b.stamp_ns = 250 * rcs::kNanosPerMilli;
  b.y_m = 6.0;
  b.yaw_rad += 0.2;
  history->samples[0] = a;
  history->samples[1] = b;
  history->count = 2;
  history_channel.writer().write(*history);
  pose_msg_ = msg::LocalPose{};
  pose_msg_.valid = 1;
  cycle();
  msg::CostCellBatch batch;
  PlanarPoint box = box_cell(stereo_reader_, batch);
  EXPECT_NEAR(box.x_m, 10.0, 0.6);
  EXPECT_NEAR(box.y_m, 9.3, 0.6);
  EXPECT_EQ(batch.stamp_ns, 200 * rcs::kNanosPerMilli);  // the exposure time, not the cycle's
  EXPECT_EQ(node_.last_report().pose_lookup, PoseLookup::kInterpolated);
  EXPECT_EQ(node_.last_report().placed_at_ns, 200 * rcs::kNanosPerMilli);
  EXPECT_EQ(node_.counters().pose_at_exposure, 1u);
  EXPECT_EQ(node_.counters().pose_outside_history, 0u);

  // The second pair (400 ms) is newer than the history by more than the tolerance: the latest
  // pose places it, at the cycle's time, and the fallback is counted.
  cycle();
  box = box_cell(stereo_reader_, batch);
  EXPECT_NEAR(box.x_m, 4.3, 0.6);
  EXPECT_NEAR(box.y_m, 0.0, 0.6);
  EXPECT_EQ(batch.stamp_ns, now_ - kStep);
  EXPECT_EQ(node_.last_report().pose_lookup, PoseLookup::kAfterHistory);
  EXPECT_EQ(node_.counters().pose_at_exposure, 1u);
  EXPECT_EQ(node_.counters().pose_outside_history, 1u);
  // Reading and searching the history allocates nothing either: 32 samples 100 ms apart cover the
  // next pairs' stamps (600 to 1400 ms).
  for (std::uint32_t i = 0; i < msg::kPoseHistoryLength; ++i) {
    history->samples[i] = pose_msg_;
    history->samples[i].stamp_ns = static_cast<rcs::Nanos>(i) * 100 * rcs::kNanosPerMilli;
  }
  history->count = static_cast<std::uint32_t>(msg::kPoseHistoryLength);
  history_channel.writer().write(*history);
  EXPECT_EQ(test::allocations_in_steady_state(1, 4, [&] { cycle(); }), 0u);
  EXPECT_EQ(node_.counters().pose_at_exposure, 6u);
  EXPECT_EQ(node_.counters().pose_outside_history, 1u);
}

// On the vehicle the cameras stamp CLOCK_MONOTONIC at exposure: a pair older than the oldest pose
// in the history came too late to be placed truthfully, so it is dropped as stale and counted,
// never placed with a pose it was not taken at.
TEST(Sp1StaleFrames, APairOlderThanThePoseHistoryIsDroppedNotMisplaced) {
  PairSource source{render(false, true), render(true, true)};
  PassThroughRectifyStage rectify{kWidth, kHeight};
  Sp1Config config = test_config();
  config.drop_stale_frames = true;
  Sp1Node node{"sp1_left", config, source, rectify};
  ASSERT_TRUE(node.ready()) << node.why();
  test::LocalChannel<rcs::NodeCommand> commands;
  test::LocalChannel<msg::LocalPose> pose;
  test::LocalChannel<msg::CostCellBatch> stereo{rcs::ChannelMode::kQueued, 4};
  test::LocalChannel<msg::CostCellBatch> negative{rcs::ChannelMode::kQueued, 4};
  test::LocalChannel<msg::PoseHistory> history_channel;
  node.bind_command(commands.reader());
  node.bind(pose.reader(), stereo.writer(), negative.writer());
  node.bind_history(history_channel.reader());
  rcs::ChannelReader<msg::CostCellBatch> stereo_reader = stereo.reader();
  commands.writer().write(rcs::NodeCommand{1, rcs::CommandVerb::kStart, 0, {}});
  // The source's first pair is exposed at 200 ms; the history holds 500..800 ms.
  auto history = std::make_unique<msg::PoseHistory>();
  msg::LocalPose p;
  p.valid = 1;
  for (std::uint32_t i = 0; i < 4; ++i) {
    history->samples[i] = p;
    history->samples[i].stamp_ns = static_cast<rcs::Nanos>(500 + 100 * i) * rcs::kNanosPerMilli;
  }
  history->count = 4;
  history_channel.writer().write(*history);
  p.stamp_ns = 800 * rcs::kNanosPerMilli;
  pose.writer().write(p);
  const rcs::Nanos now = 1 * rcs::kNanosPerSecond;
  node.run_cycle(rcs::CycleContext{now, kStep, now + kStep, 0});
  msg::CostCellBatch batch;
  EXPECT_FALSE(stereo_reader.read(batch).is_new());
  EXPECT_EQ(node.last_error(), Sp1FrameError::kStale);
  EXPECT_STREQ(to_string(node.last_error()), "stale");
  EXPECT_EQ(node.counters().bad_frames, 1u);
  EXPECT_EQ(node.counters().frames, 0u);
  EXPECT_EQ(node.counters().pose_outside_history, 0u);
}

TEST_F(Sp1Lockstep, NoPoseNoBatch) {
  cycle(false);
  EXPECT_EQ(node_.counters().no_pose, 1u);
  EXPECT_EQ(stereo_.writer().generation(), 0u);
  cycle();
  EXPECT_EQ(stereo_.writer().generation(), 1u);
}

// Two fixed pairs, switched on demand: a camera that repeats its image, then shows a new one.
class SwitchingSource final : public camera::FrameSource {
 public:
  bool open(camera::OpenError&) override { return true; }
  camera::GrabResult grab(camera::StereoFrame& out) override {
    return (second_ ? b_ : a_).grab(out);
  }
  void close() override {}
  const camera::ImageFormat& format() const override { return a_.format(); }
  const camera::FrameCounters& counters() const override { return a_.counters(); }
  void show_second() { second_ = true; }

 private:
  PairSource a_{render(false, true), render(true, true)};
  PairSource b_{render(false, false), render(true, false)};
  bool second_ = false;
};

// One camera frozen (docs/faults.md): identical pixels while the vehicle moves are refused as
// kFrozen and place nothing; standing still, a repeated (noise-free) image is honest and used;
// a changed image ends it. The check allocates nothing.
TEST(Sp1FrozenCamera, IdenticalPixelsAfterTheVehicleMovedAreRefusedUntilTheImageChanges) {
  SwitchingSource source;
  PassThroughRectifyStage rectify{kWidth, kHeight};
  Sp1Config config = test_config();
  config.frozen_check = true;
  Sp1Node node{"sp1_left", config, source, rectify};
  ASSERT_TRUE(node.ready()) << node.why();
  test::LocalChannel<rcs::NodeCommand> commands;
  test::LocalChannel<msg::LocalPose> pose;
  test::LocalChannel<msg::CostCellBatch> stereo{rcs::ChannelMode::kQueued, 4};
  test::LocalChannel<msg::CostCellBatch> negative{rcs::ChannelMode::kQueued, 4};
  node.bind_command(commands.reader());
  node.bind(pose.reader(), stereo.writer(), negative.writer());
  commands.writer().write(rcs::NodeCommand{1, rcs::CommandVerb::kStart, 0, {}});
  msg::LocalPose p;
  p.x_m = 10.0;
  p.y_m = 5.0;
  p.valid = 1;
  rcs::Nanos now = rcs::kNanosPerSecond;
  std::uint64_t n = 0;
  const auto cycle = [&] {
    p.stamp_ns = now;
    pose.writer().write(p);
    node.run_cycle(rcs::CycleContext{now, kStep, now + kStep, n++});
    now += kStep;
  };
  cycle();
  cycle();  // standing still: the same pixels are what a noise-free camera sees
  EXPECT_EQ(node.counters().frames, 2u);
  EXPECT_FALSE(node.frozen());
  const std::uint64_t generation = stereo.writer().generation();
  p.y_m += 0.3;  // moved 0.3 m, and the image did not change
  std::uint64_t allocations = test::allocations_in_steady_state(0, 1, cycle);
  EXPECT_TRUE(node.frozen());
  EXPECT_EQ(node.last_error(), Sp1FrameError::kFrozen);
  EXPECT_EQ(node.counters().frames, 2u);
  EXPECT_EQ(node.counters().bad_frames, 1u);
  EXPECT_EQ(stereo.writer().generation(), generation);  // nothing placed
  cycle();  // stopped now, still the same pixels: still frozen
  EXPECT_TRUE(node.frozen());
  EXPECT_EQ(node.counters().frozen_pairs, 2u);
  EXPECT_EQ(node.counters().frozen_episodes, 1u);
  EXPECT_EQ(node.last_status().module[17], 1u);
  std::uint32_t frozen_pairs = 0;
  std::memcpy(&frozen_pairs, node.last_status().module + 20, 4);
  EXPECT_EQ(frozen_pairs, 2u);
  source.show_second();
  allocations += test::allocations_in_steady_state(0, 1, cycle);
  EXPECT_FALSE(node.frozen());
  EXPECT_EQ(node.counters().frames, 3u);
  EXPECT_GT(stereo.writer().generation(), generation);
  EXPECT_EQ(allocations, 0u);
}

TEST_F(Sp1Lockstep, NoAllocationsPerFrame) {
  int i = 0;
  EXPECT_EQ(test::allocations_in_steady_state(3, 12,
                                              [&] {
                                                if (++i % 4 == 0)
                                                  source_.fail_next();
                                                cycle();
                                              }),
            0u);
  EXPECT_EQ(node_.counters().frames + node_.counters().bad_frames, 15u);
  EXPECT_GT(node_.counters().bad_frames, 2u);
}

}  // namespace
}  // namespace traverse::perception
