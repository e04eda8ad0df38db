// Sp1Node's labelled points for SP2 (paper sections 3.1.1 and 3.2: "labeled pixels with associated
// (x, y, z) positions", with "registered color data and pixel locations in the reference image"):
// on the synthetic tinted BGR pair (box on textured ground) the node publishes one
// msg::LabelledPoints per frame on its points channel. Every point carries the label the labeler
// gave its pixel, the reprojected position of that pixel, the colour of that pixel in the left
// image (channel order checked: B, G and R differ), and falls into a published stereo cost cell
// whose cost matches its label; the message carries the frame's pose, stamp and sequence. A frame
// with the points channel bound allocates nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <numbers>
#include <vector>

#include "perception/sp1/sp1_node.hpp"
#include "tests/perception/sp1/synthetic_pair.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/support/local_channel.hpp"

namespace traverse::perception {
namespace {

using namespace synthetic;

class Sp1Points : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(node_.ready()) << node_.why();
    node_.bind_command(commands_.reader());
    node_.bind(pose_.reader(), stereo_.writer(), negative_.writer());
    node_.bind_points(points_.writer());
    stereo_reader_ = stereo_.reader();
    points_reader_ = points_.reader();
    commands_.writer().write(rcs::NodeCommand{1, rcs::CommandVerb::kStart, 0, {}});
    pose_msg_.x_m = 10.0;
    pose_msg_.y_m = 5.0;
    pose_msg_.yaw_rad = std::numbers::pi / 2.0;
    pose_msg_.valid = 1;
  }
  void cycle() {
    pose_msg_.stamp_ns = now_;
    pose_.writer().write(pose_msg_);
    node_.run_cycle(rcs::CycleContext{now_, kStep, now_ + kStep, cycle_});
    now_ += kStep;
    ++cycle_;
  }

  PairSource source_{render(false, true), render(true, true), true, true};
  PassThroughRectifyStage rectify_{kWidth, kHeight};
  Sp1Node node_{"sp1_left", test_config(), source_, rectify_};
  test::LocalChannel<rcs::NodeCommand> commands_;
  test::LocalChannel<msg::LocalPose> pose_;
  test::LocalChannel<msg::CostCellBatch> stereo_{rcs::ChannelMode::kQueued, 4};
  test::LocalChannel<msg::CostCellBatch> negative_{rcs::ChannelMode::kQueued, 4};
  test::LocalChannel<msg::LabelledPoints> points_;  // latest, as in config/controller
  rcs::ChannelReader<msg::CostCellBatch> stereo_reader_;
  rcs::ChannelReader<msg::LabelledPoints> points_reader_;
  msg::LocalPose pose_msg_;
  rcs::Nanos now_ = 1 * rcs::kNanosPerSecond;
  std::uint64_t cycle_ = 0;
};

TEST_F(Sp1Points, EachPointCarriesItsLabelPositionColourAndCell) {
  cycle();
  ASSERT_EQ(node_.counters().frames, 1u);
  auto got = std::make_unique<msg::LabelledPoints>();
  ASSERT_TRUE(points_reader_.read(*got).is_new());
  auto cells = std::make_unique<msg::CostCellBatch>();
  ASSERT_TRUE(stereo_reader_.read(*cells).is_new());

  // The frame's pose, stamp and pair sequence.
  EXPECT_EQ(got->stamp_ns, now_ - kStep);
  EXPECT_EQ(got->pose_x_m, 10.0);
  EXPECT_EQ(got->pose_y_m, 5.0);
  EXPECT_EQ(got->pose_yaw_rad, std::numbers::pi / 2.0);
  EXPECT_EQ(got->sequence, 1u);
  EXPECT_EQ(got->has_colour, 1);

  // Every labelled point of the frame, decimated evenly to the capacity.
  const auto points = node_.reprojector().points();
  const auto labels = node_.labeler().labels();
  ASSERT_EQ(labels.size(), points.size());
  std::size_t labelled = 0;
  for (const PointLabel l : labels)
    labelled += l != PointLabel::kInvalid ? 1 : 0;
  ASSERT_GT(got->count, 1000u);
  EXPECT_EQ(got->count + got->skipped, labelled);
  EXPECT_EQ(got->count, (labelled + got->stride - 1) / got->stride);
  EXPECT_LE(got->count, msg::kLabelledPointCapacity);
  EXPECT_EQ(node_.last_report().labelled_points, static_cast<int>(got->count));

  // Pixel to the labeler's point: one point per pixel.
  std::vector<int> at_pixel(static_cast<std::size_t>(kWidth) * kHeight, -1);
  for (std::size_t i = 0; i < points.size(); ++i)
    at_pixel[static_cast<std::size_t>(points[i].v) * kWidth + points[i].u] = static_cast<int>(i);

  // The cells by centre (vehicle-aligned 0.2 m grid, moved into the local frame by the pose).
  const CostCellParams& cp = test_config().obstacles.cells;
  const double c = std::cos(pose_msg_.yaw_rad), s = std::sin(pose_msg_.yaw_rad);
  const auto cell_of = [&](const msg::LabelledPoint& p) -> const msg::CostCell* {
    const double cx =
        cp.min_x_m + (std::floor((p.x_m - cp.min_x_m) / cp.cell_size_m) + 0.5) * cp.cell_size_m;
    const double cy =
        -cp.half_width_m +
        (std::floor((p.y_m + cp.half_width_m) / cp.cell_size_m) + 0.5) * cp.cell_size_m;
    const double lx = pose_msg_.x_m + c * cx - s * cy, ly = pose_msg_.y_m + s * cx + c * cy;
    for (std::uint16_t k = 0; k < cells->count; ++k)
      if (std::fabs(cells->cells[k].x_m - lx) < 1e-3 && std::fabs(cells->cells[k].y_m - ly) < 1e-3)
        return &cells->cells[k];
    return nullptr;
  };

  const std::uint8_t* left = source_.left_image().data();
  int obstacles = 0, grounds = 0, in_cells = 0, counted = 0, obstacle_high = 0, ground_low = 0;
  int red_not_blue = 0, obstacles_in_cells = 0, grounds_in_cells = 0;
  for (std::uint32_t k = 0; k < got->count; ++k) {
    const msg::LabelledPoint& q = got->points[k];
    ASSERT_LT(q.u, kWidth);
    ASSERT_LT(q.v, kHeight);
    const int i = at_pixel[static_cast<std::size_t>(q.v) * kWidth + q.u];
    ASSERT_GE(i, 0) << "no point at pixel " << q.u << ", " << q.v;
    const VehiclePoint& p = points[static_cast<std::size_t>(i)];
    EXPECT_EQ(q.label, labels[static_cast<std::size_t>(i)]) << k;
    EXPECT_NE(q.label, PointLabel::kInvalid);
    EXPECT_EQ(q.x_m, p.x);
    EXPECT_EQ(q.y_m, p.y);
    EXPECT_EQ(q.z_m, p.z);
    // The left image's pixel, B G R in memory.
    const std::uint8_t* px = left + (static_cast<std::size_t>(q.v) * kWidth + q.u) * 3;
    EXPECT_EQ(q.b, px[0]) << k;
    EXPECT_EQ(q.g, px[1]) << k;
    EXPECT_EQ(q.r, px[2]) << k;
    red_not_blue += q.r != q.b ? 1 : 0;
    if (q.label != PointLabel::kObstacle && q.label != PointLabel::kGround)
      continue;
    (q.label == PointLabel::kObstacle ? obstacles : grounds) += 1;
    if (q.x_m < cp.min_x_m || q.x_m >= cp.max_x_m || std::fabs(q.y_m) >= cp.half_width_m)
      continue;
    ++counted;
    const msg::CostCell* cell = cell_of(q);
    if (cell == nullptr)
      continue;
    ++in_cells;
    (q.label == PointLabel::kObstacle ? obstacles_in_cells : grounds_in_cells) += 1;
    if (q.label == PointLabel::kObstacle && cell->cost >= 125)
      ++obstacle_high;
    if (q.label == PointLabel::kGround && cell->cost <= 50)
      ++ground_low;
  }
  // The tint makes B and R differ (but for the darkest pixels), so a swapped channel order cannot
  // pass.
  EXPECT_GE(red_not_blue, static_cast<int>(got->count) * 95 / 100);
  EXPECT_GT(obstacles, 100);
  EXPECT_GT(grounds, 1000);
  // Points and cells agree: each ground or obstacle point in the window lies in a published cell
  // (a cell needs two points; a lone point can miss), obstacle points in costly cells, ground
  // points in cheap ones (but for cells on the box's edge, which hold both).
  EXPECT_GE(in_cells, counted * 99 / 100);
  EXPECT_GE(obstacle_high, obstacles_in_cells * 90 / 100);
  EXPECT_GE(ground_low, grounds_in_cells * 95 / 100);
  std::printf(
      "points %u of %zu labelled (stride %u); %d obstacle, %d ground; %d of %d in cells; "
      "%d obstacle points in cells >= 125, %d ground points in cells <= 50\n",
      got->count, labelled, got->stride, obstacles, grounds, in_cells, counted, obstacle_high,
      ground_low);
}

TEST_F(Sp1Points, OnePointsMessagePerPlacedFrame) {
  cycle();
  cycle();
  EXPECT_EQ(points_.writer().generation(), 2u);
  EXPECT_EQ(node_.counters().point_batches, 2u);
  auto got = std::make_unique<msg::LabelledPoints>();
  ASSERT_TRUE(points_reader_.read(*got).is_new());
  EXPECT_EQ(got->sequence, 2u);
  EXPECT_EQ(node_.counters().labelled_points, 2u * got->count);
}

// Without colour the points still go, black, flagged so.
TEST(Sp1PointsGrey, GreyFramesGiveNoColour) {
  PairSource source(render(false, true), render(true, true));
  PassThroughRectifyStage rectify(kWidth, kHeight);
  Sp1Node node("sp1_right", test_config(), source, rectify);
  ASSERT_TRUE(node.ready()) << node.why();
  test::LocalChannel<rcs::NodeCommand> commands;
  test::LocalChannel<msg::LocalPose> pose;
  test::LocalChannel<msg::CostCellBatch> cells{rcs::ChannelMode::kQueued, 4};
  test::LocalChannel<msg::LabelledPoints> points;
  node.bind_command(commands.reader());
  node.bind(pose.reader(), cells.writer(), cells.writer());
  node.bind_points(points.writer());
  commands.writer().write(rcs::NodeCommand{1, rcs::CommandVerb::kStart, 0, {}});
  msg::LocalPose p;
  p.valid = 1;
  pose.writer().write(p);
  node.run_cycle(rcs::CycleContext{kStep, kStep, 2 * kStep, 0});
  auto got = std::make_unique<msg::LabelledPoints>();
  ASSERT_TRUE(points.reader().read(*got).is_new());
  EXPECT_EQ(got->has_colour, 0);
  ASSERT_GT(got->count, 1000u);
  for (std::uint32_t k = 0; k < got->count; k += 97)
    EXPECT_EQ(got->points[k].r + got->points[k].g + got->points[k].b, 0) << k;
}

TEST_F(Sp1Points, NoAllocationsPerFrameWithThePointsChannelBound) {
  int i = 0;
  EXPECT_EQ(test::allocations_in_steady_state(3, 12,
                                              [&] {
                                                if (++i % 5 == 0)
                                                  source_.fail_next();
                                                cycle();
                                              }),
            0u);
  EXPECT_GT(node_.counters().point_batches, 10u);
  EXPECT_EQ(points_.writer().generation(), node_.counters().point_batches);
}

}  // namespace
}  // namespace traverse::perception
