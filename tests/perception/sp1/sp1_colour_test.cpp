// Sp1Node with the colour-model classifier plugged in as its ColourStage (paper sections 3.1.1
// and 3.1.2; DESIGN.md section 1): on the synthetic BGR pair the node publishes colour cost cells
// (source kColour, local frame, on the ground ahead of the pose) next to the same stereo cells it
// finds in the grey pair, and a frame with colour still allocates nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "perception/sp1/colour_stage.hpp"
#include "perception/sp1/sp1_node.hpp"
#include "tests/perception/sp1/synthetic_pair.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/support/local_channel.hpp"

namespace traverse::perception {
namespace {

using namespace synthetic;

ColourModelConfig colour_config() {
  ColourModelConfig c;
  c.camera.width = kWidth;
  c.camera.height = kHeight;
  c.camera.focal_px = kCamera.focal_px;
  c.camera.cx = kCamera.cx;
  c.camera.cy = kCamera.cy;
  c.camera.z_m = kMount.z_m;
  c.camera.pitch_rad = kMount.pitch_rad;
  c.max_range_m = 8.0;
  return c;
}

TEST(Sp1Colour, ColourCellsArePublishedBesideTheStereoCells) {
  PairSource source(render(false, true), render(true, true), true);
  PassThroughRectifyStage rectify(kWidth, kHeight);
  Sp1Node node("sp1_left", test_config(), source, rectify);
  ASSERT_TRUE(node.ready()) << node.why();
  ColourClassifier classifier(colour_config());
  ClassifierColourStage stage(classifier);
  traverse::test::LocalChannel<rcs::NodeCommand> commands;
  traverse::test::LocalChannel<msg::LocalPose> pose;
  traverse::test::LocalChannel<msg::CostCellBatch> stereo{rcs::ChannelMode::kQueued, 4};
  traverse::test::LocalChannel<msg::CostCellBatch> negative{rcs::ChannelMode::kQueued, 4};
  traverse::test::LocalChannel<msg::CostCellBatch> colour{rcs::ChannelMode::kQueued, 4};
  node.bind_command(commands.reader());
  node.bind(pose.reader(), stereo.writer(), negative.writer());
  node.bind_colour(&stage, colour.writer());
  rcs::ChannelReader<msg::CostCellBatch> colour_reader = colour.reader();
  commands.writer().write(rcs::NodeCommand{1, rcs::CommandVerb::kStart, 0, {}});
  msg::LocalPose p;
  p.x_m = 10.0;
  p.y_m = 5.0;
  p.yaw_rad = std::numbers::pi / 2.0;
  p.speed_mps = 0.5;
  p.valid = 1;
  rcs::Nanos now = rcs::kNanosPerSecond;
  std::uint64_t n = 0;
  const auto cycle = [&] {
    p.stamp_ns = now;
    pose.writer().write(p);
    node.run_cycle(rcs::CycleContext{now, 200 * rcs::kNanosPerMilli, now, n++});
    now += 200 * rcs::kNanosPerMilli;
  };
  cycle();
  ASSERT_TRUE(stage.last_report().ok);
  msg::CostCellBatch batch;
  ASSERT_TRUE(colour_reader.read(batch).is_new());
  EXPECT_EQ(batch.source, msg::CostSource::kColour);
  EXPECT_EQ(batch.frame, msg::MapFrame::kLocal);
  ASSERT_GT(batch.count, 10u);
  EXPECT_EQ(node.last_report().colour_cells, batch.count);
  for (std::uint16_t i = 0; i < batch.count; ++i) {
    // Ahead of a pose facing local +y: every ground cell is north of it, within 8 m (+ a cell).
    EXPECT_GT(batch.cells[i].y_m, 5.0f);
    EXPECT_LT(std::hypot(batch.cells[i].x_m - 10.0, batch.cells[i].y_m - 5.0), 8.3);
  }
  // The grey stereo path is unchanged by the colour input: the box is still found.
  EXPECT_GT(node.last_report().labels.obstacle, 500);
  EXPECT_EQ(traverse::test::allocations_in_steady_state(2, 6, cycle), 0u);
  EXPECT_EQ(node.counters().frames, 9u);
}

}  // namespace
}  // namespace traverse::perception
