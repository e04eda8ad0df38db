// Cost cells and labelled points with known answers: the obstacle fraction and its rounding
// (3 obstacle + 1 ground -> 187.5 -> 188), which labels count, cell centres moved into the local
// frame by a hand-computed transform, the negative-obstacle batch (borders, then withdrawals),
// overflow counting, colour and decimation of the labelled points, and no allocation per frame.
#include "perception/obstacles/cost_cells.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <vector>

#include "tests/support/alloc_guard.hpp"

namespace traverse::perception {
namespace {

CostCellParams test_params() {
  CostCellParams p;
  p.cell_size_m = 0.2;
  p.min_x_m = 0.0;
  p.max_x_m = 16.0;
  p.half_width_m = 10.0;
  p.min_points = 2;
  p.negative_cost = 250;
  return p;
}

VehiclePoint at(double x, double y, double z) {
  return {static_cast<float>(x), static_cast<float>(y), static_cast<float>(z), 0, 0};
}

TEST(CostCells, ObstacleFractionRoundsHalvesUp) {
  EXPECT_EQ(obstacle_fraction_cost(3, 1), 188);  // 187.5
  EXPECT_EQ(obstacle_fraction_cost(1, 3), 63);   // 62.5
  EXPECT_EQ(obstacle_fraction_cost(1, 2), 83);   // 83.33
  EXPECT_EQ(obstacle_fraction_cost(2, 1), 167);  // 166.67
  EXPECT_EQ(obstacle_fraction_cost(1, 1), 125);
  EXPECT_EQ(obstacle_fraction_cost(5, 0), 250);
  EXPECT_EQ(obstacle_fraction_cost(0, 5), 0);
  EXPECT_EQ(obstacle_fraction_cost(0, 0), 0);
  EXPECT_EQ(obstacle_fraction_cost(65535, 65535), 125);
}

TEST(VehicleToLocal, HandComputedTransform) {
  // yaw 30 degrees: cos = 0.8660254, sin = 0.5.
  const VehicleToLocal t(PlanarPose{2.0, -1.0, std::numbers::pi / 6.0});
  const PlanarPoint a = t(1.0, 0.0);
  EXPECT_NEAR(a.x_m, 2.8660254, 1e-7);
  EXPECT_NEAR(a.y_m, -0.5, 1e-12);
  const PlanarPoint b = t(0.0, 1.0);
  EXPECT_NEAR(b.x_m, 1.5, 1e-12);
  EXPECT_NEAR(b.y_m, -0.1339746, 1e-7);
  const PlanarPoint c = t(3.0, -2.0);  // 2 + 2.5980762 + 1, -1 + 1.5 - 1.7320508
  EXPECT_NEAR(c.x_m, 5.5980762, 1e-7);
  EXPECT_NEAR(c.y_m, -1.2320508, 1e-7);
  msg::LocalPose pose;
  pose.x_m = 10.0;
  pose.y_m = 5.0;
  pose.yaw_rad = std::numbers::pi / 2.0;
  const PlanarPoint d = VehicleToLocal(pose)(1.1, 0.1);
  EXPECT_NEAR(d.x_m, 9.9, 1e-12);
  EXPECT_NEAR(d.y_m, 6.1, 1e-12);
}

TEST(CostCells, CellsFromAKnownPointSet) {
  std::vector<VehiclePoint> points;
  std::vector<PointLabel> labels;
  auto add = [&](double x, double y, double z, PointLabel l) {
    points.push_back(at(x, y, z));
    labels.push_back(l);
  };
  // Cell x [1.0, 1.2), y [0.0, 0.2): 3 obstacle + 1 ground -> 188, centre (1.1, 0.1).
  add(1.05, 0.05, 0.30, PointLabel::kObstacle);
  add(1.15, 0.15, 0.40, PointLabel::kObstacle);
  add(1.10, 0.10, 0.50, PointLabel::kObstacle);
  add(1.01, 0.01, 0.00, PointLabel::kGround);
  // Cover and invalid points in the same cell are not counted.
  add(1.10, 0.10, 2.50, PointLabel::kCover);
  add(1.10, 0.10, 9.00, PointLabel::kInvalid);
  // Cell x [2.0, 2.2), y [-0.2, 0.0): 1 obstacle + 1 short obstacle (counts as ground) -> 125.
  add(2.10, -0.10, 0.20, PointLabel::kObstacle);
  add(2.10, -0.10, 0.04, PointLabel::kShortObstacle);
  // Cell x [3.0, 3.2), y [0.4, 0.6): one point only, below min_points: no cell.
  add(3.10, 0.50, 0.00, PointLabel::kGround);
  // Outside the window: ignored.
  add(-0.1, 0.0, 0.0, PointLabel::kObstacle);
  add(16.0, 0.0, 0.0, PointLabel::kObstacle);
  add(5.0, 10.0, 0.0, PointLabel::kObstacle);

  ObstacleCostMapper mapper(test_params());
  ASSERT_EQ(mapper.cells_x(), 80);
  ASSERT_EQ(mapper.cells_y(), 100);
  msg::CostCellBatch batch;
  msg::LocalPose pose;  // identity
  ASSERT_EQ(mapper.build(points, labels, pose, 1234, batch), 2);
  EXPECT_EQ(batch.source, msg::CostSource::kStereo);
  EXPECT_EQ(batch.frame, msg::MapFrame::kLocal);
  EXPECT_EQ(batch.stamp_ns, 1234);
  EXPECT_EQ(batch.dropped, 0u);
  // Row-major window order: y row -0.2..0 (iy 49) comes before 0..0.2 (iy 50).
  EXPECT_NEAR(batch.cells[0].x_m, 2.1, 1e-6);
  EXPECT_NEAR(batch.cells[0].y_m, -0.1, 1e-6);
  EXPECT_EQ(batch.cells[0].cost, 125);
  EXPECT_EQ(batch.cells[0].evidence, 2);
  EXPECT_NEAR(batch.cells[0].height_m, 0.12, 1e-6);
  EXPECT_NEAR(batch.cells[1].x_m, 1.1, 1e-6);
  EXPECT_NEAR(batch.cells[1].y_m, 0.1, 1e-6);
  EXPECT_EQ(batch.cells[1].cost, 188);
  EXPECT_EQ(batch.cells[1].evidence, 4);
  EXPECT_NEAR(batch.cells[1].height_m, 0.3, 1e-6);

  // The same points from a pose at (10, 5) facing +y: (1.1, 0.1) -> (9.9, 6.1).
  pose.x_m = 10.0;
  pose.y_m = 5.0;
  pose.yaw_rad = std::numbers::pi / 2.0;
  ASSERT_EQ(mapper.build(points, labels, pose, 1300, batch), 2);
  EXPECT_NEAR(batch.cells[1].x_m, 9.9, 1e-5);
  EXPECT_NEAR(batch.cells[1].y_m, 6.1, 1e-5);
  EXPECT_NEAR(batch.cells[0].x_m, 10.1, 1e-5);  // (2.1, -0.1) -> (10 + 0.1, 5 + 2.1)
  EXPECT_NEAR(batch.cells[0].y_m, 7.1, 1e-5);
  EXPECT_EQ(batch.sequence, 1u);
}

TEST(CostCells, CellsBeyondTheBatchCapacityAreCounted) {
  CostCellParams p = test_params();
  p.min_points = 1;
  std::vector<VehiclePoint> points;
  for (int iy = 0; iy < 30; ++iy)
    for (int ix = 0; ix < 80; ++ix)
      points.push_back(at(0.1 + 0.2 * ix, -9.9 + 0.2 * iy, 0.0));
  const std::vector<PointLabel> labels(points.size(), PointLabel::kGround);
  ObstacleCostMapper mapper(p);
  msg::CostCellBatch batch;
  EXPECT_EQ(mapper.build(points, labels, msg::LocalPose{}, 0, batch),
            static_cast<int>(msg::kCostCellBatchCapacity));
  EXPECT_EQ(batch.dropped, 2400u - msg::kCostCellBatchCapacity);
}

// At 512x384 a frame fills three to four batches: with a sink, every cell arrives, in order, the
// full batches through the sink and the rest in `out`, none dropped (without one, the window's
// left part was lost: cells go x outward, then y leftward).
TEST(CostCells, WithASinkAFramesCellsFillAsManyBatchesAsTheyNeed) {
  CostCellParams p = test_params();
  p.min_points = 1;
  std::vector<VehiclePoint> points;
  for (int iy = 0; iy < 70; ++iy)
    for (int ix = 0; ix < 80; ++ix)
      points.push_back(at(0.1 + 0.2 * ix, -9.9 + 0.2 * iy, 0.0));
  const std::vector<PointLabel> labels(points.size(), PointLabel::kGround);
  struct Collect final : CostCellSink {
    std::vector<msg::CostCell> cells;
    std::vector<std::uint64_t> sequences;
    void emit(const msg::CostCellBatch& b) override {
      EXPECT_EQ(b.count, msg::kCostCellBatchCapacity);
      EXPECT_EQ(b.dropped, 0u);
      EXPECT_EQ(b.stamp_ns, 77);
      cells.insert(cells.end(), b.cells, b.cells + b.count);
      sequences.push_back(b.sequence);
    }
  } sink;
  ObstacleCostMapper mapper(p);
  auto batch = std::make_unique<msg::CostCellBatch>();
  EXPECT_EQ(mapper.build(points, labels, msg::LocalPose{}, 77, *batch, nullptr, &sink), 5600);
  ASSERT_EQ(sink.sequences.size(), 2u);  // 2 x 2048, then 1504 in the last
  EXPECT_EQ(batch->count, 5600u - 2u * msg::kCostCellBatchCapacity);
  EXPECT_EQ(batch->dropped, 0u);
  EXPECT_EQ(batch->sequence, sink.sequences[1] + 1);
  sink.cells.insert(sink.cells.end(), batch->cells, batch->cells + batch->count);
  // Every window cell once, the leftmost row last.
  ASSERT_EQ(sink.cells.size(), 5600u);
  EXPECT_NEAR(sink.cells.front().y_m, -9.9, 1e-4);
  EXPECT_NEAR(sink.cells.back().y_m, -9.9 + 0.2 * 69, 1e-4);
  const std::uint64_t allocations = test::allocations_in_steady_state(1, 3, [&] {
    sink.cells.clear();
    sink.sequences.clear();
    sink.cells.reserve(8192);
    sink.sequences.reserve(8);
    mapper.build(points, labels, msg::LocalPose{}, 77, *batch, nullptr, &sink);
  });
  EXPECT_EQ(allocations, 0u);
}

// One strip of the negative detector's fine ground map (shipped window: x 0.5..6, y -3..3, 0.1 m),
// at y = 0.05: ground at z = 0 for x 0.55..2.95, a ditch's bottom at -0.4 for x 3.35..3.55. So one
// border, at (2.95, 0.05) (negative_obstacles_test has the detector's rules).
struct DitchEdge {
  std::vector<VehiclePoint> points;
  std::vector<PointLabel> labels;
  NegativeObstacleDetector detector{NegativeObstacleParams{}};
  DitchEdge() {
    for (int ix = 0; ix <= 30; ++ix) {
      if (ix > 24 && ix < 28)
        continue;  // hidden by the edge
      points.push_back(at(0.5 + (ix + 0.5) * 0.1, 0.05, ix <= 24 ? 0.0 : -0.4));
      labels.push_back(PointLabel::kGround);
    }
    detector.detect(points, labels);
  }
};

TEST(CostCells, NegativeObstacleBatchHasTheBordersThenTheWithdrawals) {
  DitchEdge scene;
  ASSERT_EQ(scene.detector.borders().size(), 1u);
  msg::LocalPose pose;
  pose.x_m = -3.0;
  pose.y_m = 4.0;
  pose.yaw_rad = std::numbers::pi;  // facing -x: (x, y) -> (-3 - x, 4 - y)
  CostCellParams p = test_params();
  p.negative_cost = 240;
  p.withdraw_negative = true;
  ObstacleCostMapper mapper(p);
  msg::CostCellBatch batch;
  // The border, then one withdrawal per 0.2 m cell with ground and no border: x cells 2..13 (the
  // ground up to x 2.8; cell 14, 2.8..3.0, holds the border) and 16, 17 (the ditch's bottom).
  ASSERT_EQ(mapper.build_negative(scene.detector, pose, 77, batch), 1 + 12 + 2);
  EXPECT_EQ(batch.source, msg::CostSource::kNegativeObstacle);
  EXPECT_EQ(batch.frame, msg::MapFrame::kLocal);
  EXPECT_EQ(batch.stamp_ns, 77);
  EXPECT_NEAR(batch.cells[0].x_m, -5.95, 1e-5);
  EXPECT_NEAR(batch.cells[0].y_m, 3.95, 1e-5);
  EXPECT_FLOAT_EQ(batch.cells[0].height_m, 0.0f);
  EXPECT_EQ(batch.cells[0].cost, 240);
  EXPECT_EQ(batch.cells[0].evidence, 1);
  EXPECT_EQ(batch.cells[0].withdraw, 0);
  const int withdrawn_x_cells[] = {2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 16, 17};
  for (int k = 0; k < 14; ++k) {
    const msg::CostCell& c = batch.cells[1 + k];
    EXPECT_EQ(c.withdraw, 1) << k;
    EXPECT_EQ(c.cost, 0) << k;
    EXPECT_EQ(c.evidence, 0) << k;  // no height sample
    EXPECT_NEAR(c.x_m, -3.0 - (withdrawn_x_cells[k] + 0.5) * 0.2, 1e-5) << k;
    EXPECT_NEAR(c.y_m, 4.0 - 0.1, 1e-5) << k;  // the cell y 0..0.2
  }

  // Without withdraw_negative (the default) the batch is the borders alone.
  p.withdraw_negative = false;
  ObstacleCostMapper borders_only(p);
  EXPECT_EQ(borders_only.build_negative(scene.detector, pose, 78, batch), 1);
  EXPECT_EQ(batch.cells[0].cost, 240);
}

TEST(CostCells, HolesOverrideStereosGroundAndWithdrawItsReports) {
  // The ditch edge with the hole filled 1 m behind it: borders at x 2.95 (the edge) and every
  // 0.1 m cell from 3.05 to 3.95. Two obstacle points (a far bank) in the 0.2 m cell 3.4..3.6.
  DitchEdge scene;
  scene.points.push_back(at(3.45, 0.05, -0.2));
  scene.points.push_back(at(3.55, 0.05, -0.1));
  scene.labels.insert(scene.labels.end(), 2, PointLabel::kObstacle);
  NegativeObstacleParams np;
  np.fill_m = 1.0;
  NegativeObstacleDetector detector(np);
  ASSERT_EQ(detector.detect(scene.points, scene.labels), 11);
  const msg::LocalPose pose;  // vehicle frame = local frame
  CostCellParams p = test_params();
  msg::CostCellBatch batch;

  // Off (the default): the ground cells of x 0.6..3.0 (cells 3..14, two points each) are free,
  // the cell 3.4..3.6 has 2 ground and 2 obstacle points (125).
  ObstacleCostMapper plain(p);
  ASSERT_EQ(plain.build(scene.points, scene.labels, pose, 1, batch, &detector), 13);
  EXPECT_NEAR(batch.cells[11].x_m, 2.9, 1e-5);
  EXPECT_EQ(batch.cells[11].withdraw, 0);
  EXPECT_EQ(batch.cells[12].cost, 125);

  // On: cells 3..13 as before; the border cells 14 (2.8..3.0) to 19 (3.8..4.0) lose their ground
  // points: cell 17 is its obstacle points alone (250), the others withdraw stereo's reports.
  p.holes_override_stereo = true;
  ObstacleCostMapper holes(p);
  ASSERT_EQ(holes.build(scene.points, scene.labels, pose, 2, batch, &detector), 11 + 6);
  for (int k = 0; k < 11; ++k) {
    EXPECT_EQ(batch.cells[k].withdraw, 0) << k;
    EXPECT_EQ(batch.cells[k].cost, 0) << k;
    EXPECT_NEAR(batch.cells[k].x_m, (3 + k + 0.5) * 0.2, 1e-5) << k;
  }
  for (int k = 11; k < 17; ++k) {
    const msg::CostCell& c = batch.cells[k];
    EXPECT_NEAR(c.x_m, (14 + (k - 11) + 0.5) * 0.2, 1e-5) << k;
    if (k == 14) {
      EXPECT_EQ(c.withdraw, 0);
      EXPECT_EQ(c.cost, 250);
      EXPECT_EQ(c.evidence, 2);
    } else {
      EXPECT_EQ(c.withdraw, 1) << k;
      EXPECT_EQ(c.cost, 0) << k;
      EXPECT_EQ(c.evidence, 0) << k;
    }
  }
  // Without the detector the switch changes nothing.
  ASSERT_EQ(holes.build(scene.points, scene.labels, pose, 3, batch), 13);
  EXPECT_EQ(batch.cells[12].cost, 125);
}

TEST(LabelledPoints, ColourPixelAndLabelGoWithEachPoint) {
  // A 4 x 2 RGB image with a 16-byte stride; pixel (u, v) = (10u + v, 100 + u, 200 + v).
  std::uint8_t image[2 * 16] = {};
  for (int v = 0; v < 2; ++v) {
    for (int u = 0; u < 4; ++u) {
      image[v * 16 + u * 3 + 0] = static_cast<std::uint8_t>(10 * u + v);
      image[v * 16 + u * 3 + 1] = static_cast<std::uint8_t>(100 + u);
      image[v * 16 + u * 3 + 2] = static_cast<std::uint8_t>(200 + v);
    }
  }
  const VehiclePoint points[] = {{1.0f, 2.0f, 3.0f, 3, 1},
                                 {4.0f, 5.0f, 6.0f, 2, 0},
                                 {7.0f, 8.0f, 9.0f, 1, 1},
                                 {1.5f, 0.0f, 0.0f, 9, 9}};  // outside the image: black
  const PointLabel labels[] = {PointLabel::kObstacle, PointLabel::kInvalid, PointLabel::kGround,
                               PointLabel::kCover};
  msg::LocalPose pose;
  pose.x_m = 1.0;
  pose.y_m = 2.0;
  pose.yaw_rad = 0.5;
  auto out = std::make_unique<LabelledPointBuffer>();
  ASSERT_EQ(fill_labelled_points(points, labels, RgbView{image, 4, 2, 16}, pose, 99, *out), 3);
  EXPECT_EQ(out->stamp_ns, 99);
  EXPECT_EQ(out->pose_yaw_rad, 0.5);
  EXPECT_EQ(out->stride, 1u);
  EXPECT_EQ(out->skipped, 0u);
  const LabelledPoint& a = out->points[0];
  EXPECT_EQ(a.label, PointLabel::kObstacle);
  EXPECT_EQ(a.u, 3);
  EXPECT_EQ(a.v, 1);
  EXPECT_EQ(a.r, 31);
  EXPECT_EQ(a.g, 103);
  EXPECT_EQ(a.b, 201);
  EXPECT_FLOAT_EQ(a.z_m, 3.0f);
  const LabelledPoint& b = out->points[1];
  EXPECT_EQ(b.label, PointLabel::kGround);
  EXPECT_EQ(b.r, 11);
  EXPECT_EQ(b.g, 101);
  EXPECT_EQ(b.b, 201);
  EXPECT_EQ(out->points[2].label, PointLabel::kCover);
  EXPECT_EQ(out->points[2].r, 0);
  EXPECT_EQ(out->has_colour, 1);
  // The same bytes read as B, G, R (camera frames): red and blue swap.
  ASSERT_EQ(fill_labelled_points(points, labels, RgbView{image, 4, 2, 16, true}, pose, 99, *out),
            3);
  EXPECT_EQ(out->points[0].r, 201);
  EXPECT_EQ(out->points[0].g, 103);
  EXPECT_EQ(out->points[0].b, 31);
  // No image: every colour black.
  ASSERT_EQ(fill_labelled_points(points, labels, RgbView{}, pose, 100, *out), 3);
  EXPECT_EQ(out->points[0].r, 0);
  EXPECT_EQ(out->has_colour, 0);
}

TEST(LabelledPoints, TextureIsTheLocalBinaryPatternAndContrastOfThe3x3Intensity) {
  // A 3 x 3 grey patch (R = G = B) with intensities, row by row:
  //   10 50 90
  //   20 40 60
  //   30 40 70
  // Clockwise from the top-left against the centre 40: 10 no, 50 yes, 90 yes, 60 yes, 70 yes,
  // 40 yes (equal counts), 30 no, 20 no -> 0b01111100 = 124; contrast 90 - 10 = 80.
  const int grey[3][3] = {{10, 50, 90}, {20, 40, 60}, {30, 40, 70}};
  std::uint8_t image[3 * 12] = {};
  for (int v = 0; v < 3; ++v)
    for (int u = 0; u < 3; ++u)
      for (int c = 0; c < 3; ++c)
        image[v * 12 + u * 3 + c] = static_cast<std::uint8_t>(grey[v][u]);
  std::uint8_t lbp = 0, contrast = 0;
  texture_at(image + 12 + 3, 12, lbp, contrast);
  EXPECT_EQ(lbp, 124);
  EXPECT_EQ(contrast, 80);
  // Intensity is the mean of the three channels: a centre of (30, 40, 50) is 40 too.
  image[12 + 3] = 30;
  image[12 + 5] = 50;
  texture_at(image + 12 + 3, 12, lbp, contrast);
  EXPECT_EQ(lbp, 124);

  // fill_labelled_points measures it at the point's pixel, and gives 0 on the image border.
  const VehiclePoint points[] = {{1.0f, 0.0f, 0.0f, 1, 1}, {1.0f, 0.0f, 0.0f, 0, 1}};
  const PointLabel labels[] = {PointLabel::kGround, PointLabel::kGround};
  auto out = std::make_unique<LabelledPointBuffer>();
  ASSERT_EQ(
      fill_labelled_points(points, labels, RgbView{image, 3, 3, 12}, msg::LocalPose{}, 0, *out), 2);
  EXPECT_EQ(out->points[0].texture, 124);
  EXPECT_EQ(out->points[0].contrast, 80);
  EXPECT_EQ(out->points[1].texture, 0);
  EXPECT_EQ(out->points[1].contrast, 0);
}

TEST(LabelledPoints, DecimatedToFitTheCapacity) {
  const std::size_t n = 40000;  // stride ceil(40000 / 16384) = 3
  std::vector<VehiclePoint> points(n);
  for (std::size_t i = 0; i < n; ++i)
    points[i].x = static_cast<float>(i);
  const std::vector<PointLabel> labels(n, PointLabel::kGround);
  auto out = std::make_unique<LabelledPointBuffer>();
  ASSERT_EQ(fill_labelled_points(points, labels, RgbView{}, msg::LocalPose{}, 0, *out), 13334);
  EXPECT_EQ(out->stride, 3u);
  EXPECT_EQ(out->skipped, 40000u - 13334u);
  EXPECT_FLOAT_EQ(out->points[1].x_m, 3.0f);
  EXPECT_FLOAT_EQ(out->points[13333].x_m, 39999.0f);
}

TEST(CostCells, ParameterChecks) {
  EXPECT_EQ(check_cost_cell_params(test_params()), nullptr);
  CostCellParams p = test_params();
  p.negative_cost = 251;
  EXPECT_STREQ(check_cost_cell_params(p), "negative_cost must be in 0..250");
  p = test_params();
  p.min_points = 0;
  EXPECT_STREQ(check_cost_cell_params(p), "min_points must be at least 1");
}

TEST(CostCells, AFrameAllocatesNothing) {
  std::vector<VehiclePoint> points;
  std::vector<PointLabel> labels;
  for (int i = 0; i < 20000; ++i) {
    points.push_back(at(0.5 + 0.0007 * i, -5.0 + 0.0005 * i, 0.1));
    labels.push_back(i % 3 == 0 ? PointLabel::kObstacle : PointLabel::kGround);
  }
  DitchEdge scene;
  CostCellParams p = test_params();
  p.withdraw_negative = true;
  ObstacleCostMapper mapper(p);
  auto batch = std::make_unique<msg::CostCellBatch>();
  auto negative = std::make_unique<msg::CostCellBatch>();
  auto labelled = std::make_unique<LabelledPointBuffer>();
  msg::LocalPose pose;
  pose.yaw_rad = 0.3;
  int cells = 0;
  const auto allocations = test::allocations_in_steady_state(3, 20, [&] {
    cells = mapper.build(points, labels, pose, 1, *batch);
    mapper.build_negative(scene.detector, pose, 1, *negative);
    fill_labelled_points(points, labels, RgbView{}, pose, 1, *labelled);
  });
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(cells, 0);
  EXPECT_EQ(negative->count, 15);
  EXPECT_EQ(labelled->count, 10000u);  // 20000 labelled points, stride 2
}

}  // namespace
}  // namespace traverse::perception
