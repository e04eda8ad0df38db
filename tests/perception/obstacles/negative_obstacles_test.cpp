// Negative obstacles from the fine ground map, with known answers: a ditch (a gap, then ground
// below the level) gives exactly one border per strip at the near edge; ground missing over a
// hole's length gives a hole border; short gaps, gentle downhills and non-ground points give none;
// the labeler's output of a ditch leads to the same border; detection allocates nothing.
#include "perception/obstacles/negative_obstacles.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "tests/support/alloc_guard.hpp"

namespace traverse::perception {
namespace {

NegativeObstacleParams test_params() {
  NegativeObstacleParams p;
  p.cell_size_m = 0.1;
  p.min_x_m = 0.5;
  p.max_x_m = 6.0;
  p.half_width_m = 3.0;
  p.depth_m = 0.15;
  p.max_gap_m = 0.5;
  p.min_hole_m = 0.5;
  p.min_points = 1;
  return p;
}

// Cell centres of the fine map: x = 0.5 + (ix + 0.5) * 0.1, y = -3 + (iy + 0.5) * 0.1.
double cx(int ix) {
  return 0.5 + (ix + 0.5) * 0.1;
}
double cy(int iy) {
  return -3.0 + (iy + 0.5) * 0.1;
}

struct Frame {
  std::vector<VehiclePoint> points;
  std::vector<PointLabel> labels;
  void add(int ix, int iy, double z, PointLabel label = PointLabel::kGround) {
    points.push_back(
        {static_cast<float>(cx(ix)), static_cast<float>(cy(iy)), static_cast<float>(z), 0, 0});
    labels.push_back(label);
  }
};

// Strips iy 25..34 (y -0.5..0.5): ground at 0 for ix 0..24 (x < 3.0), nothing for 25..27, the
// ditch bottom at -0.4 for 28..30, nothing for 31..34, ground at 0 again from 35 (x >= 4.0).
Frame ditch() {
  Frame f;
  for (int iy = 25; iy <= 34; ++iy) {
    for (int ix = 0; ix <= 24; ++ix)
      f.add(ix, iy, 0.0);
    for (int ix = 28; ix <= 30; ++ix)
      f.add(ix, iy, -0.4);
    for (int ix = 35; ix < 55; ++ix)
      f.add(ix, iy, 0.0);
  }
  return f;
}

// The ditch's borders, strip after strip: `per_strip` drop cells from the edge (ix 24) outward,
// each of the hole's depth (every cell of a band says how deep the hole is).
void expect_ditch_bands(const NegativeObstacleDetector& detector, int per_strip) {
  for (int strip = 0; strip < 10; ++strip) {
    for (int k = 0; k < per_strip; ++k) {
      const NegativeBorderCell& b = detector.borders()[strip * per_strip + k];
      EXPECT_EQ(b.iy, 25 + strip);
      EXPECT_EQ(b.ix, 24 + k);
      EXPECT_EQ(b.kind, BorderKind::kDrop);
      EXPECT_NEAR(b.depth_m, 0.4, 1e-6);
    }
  }
}

TEST(NegativeObstacles, DitchBordersAreTheNearEdgeCells) {
  NegativeObstacleDetector detector(test_params());
  ASSERT_EQ(detector.cells_x(), 55);
  ASSERT_EQ(detector.cells_y(), 60);
  const Frame f = ditch();
  ASSERT_EQ(detector.detect(f.points, f.labels), 10);
  for (int k = 0; k < 10; ++k) {
    const NegativeBorderCell& b = detector.borders()[k];
    EXPECT_EQ(b.ix, 24);
    EXPECT_EQ(b.iy, 25 + k);
    EXPECT_NEAR(b.x_m, 2.95, 1e-6);
    EXPECT_NEAR(b.y_m, -0.45 + 0.1 * k, 1e-6);
    EXPECT_NEAR(b.depth_m, 0.4, 1e-6);
    EXPECT_FLOAT_EQ(b.height_m, 0.0f);
    EXPECT_EQ(b.kind, BorderKind::kDrop);
  }
  EXPECT_EQ(detector.points_in(24, 25), 1);
  EXPECT_NEAR(detector.mean_height(29, 30), -0.4, 1e-6);
  EXPECT_EQ(detector.points_in(26, 30), 0);
}

TEST(NegativeObstacles, DepthIsTheDeepestCellBeyondTheEdge) {
  Frame f;
  for (int ix = 0; ix <= 10; ++ix)
    f.add(ix, 5, 0.1);
  f.add(11, 5, -0.1);  // 0.2 below the edge
  f.add(12, 5, -0.5);  // deeper
  f.add(13, 5, -0.3);
  NegativeObstacleDetector detector(test_params());
  ASSERT_EQ(detector.detect(f.points, f.labels), 1);
  EXPECT_EQ(detector.borders()[0].ix, 10);
  EXPECT_NEAR(detector.borders()[0].depth_m, 0.6, 1e-6);
  EXPECT_NEAR(detector.borders()[0].height_m, 0.1, 1e-6);
}

TEST(NegativeObstacles, GroundMissingOverAHoleLengthIsAHoleBorder) {
  Frame f;
  // Strip 10: 7 empty cells (0.7 m) between ground at the same level: a hole.
  // Strip 11: 3 empty cells (0.3 m < 0.5 m): a stereo gap, no border.
  for (int ix = 0; ix <= 20; ++ix)
    f.add(ix, 10, 0.0);
  for (int ix = 28; ix <= 40; ++ix)
    f.add(ix, 10, 0.0);
  for (int ix = 0; ix <= 20; ++ix)
    f.add(ix, 11, 0.0);
  for (int ix = 24; ix <= 40; ++ix)
    f.add(ix, 11, 0.0);
  NegativeObstacleDetector detector(test_params());
  ASSERT_EQ(detector.detect(f.points, f.labels), 1);
  EXPECT_EQ(detector.borders()[0].ix, 20);
  EXPECT_EQ(detector.borders()[0].iy, 10);
  EXPECT_EQ(detector.borders()[0].kind, BorderKind::kHole);
  EXPECT_FLOAT_EQ(detector.borders()[0].depth_m, 0.0f);

  // With the hole rule off, neither strip has a border.
  NegativeObstacleParams p = test_params();
  p.min_hole_m = 0.0;
  NegativeObstacleDetector off(p);
  EXPECT_EQ(off.detect(f.points, f.labels), 0);
}

TEST(NegativeObstacles, AnObstacleInTheGapCastsAShadowNotAHole) {
  // Every strip: ground at 0 for ix 0..20, nothing seen on the ground for 21..27, ground at 0
  // from 28 (a hole's length, 0.7 m), and in strips 12..14 also ground at -0.5 at 24 (a drop).
  // Strips 10 and 12 have a bush standing in the gap (obstacle points up to 0.6 m at ix 21);
  // strips 11 and 13 a low one (0.2 m, under shadow_height_m 0.3); strip 14 none.
  Frame f;
  for (int iy = 10; iy <= 14; ++iy) {
    for (int ix = 0; ix <= 20; ++ix)
      f.add(ix, iy, 0.0);
    for (int ix = 28; ix <= 40; ++ix)
      f.add(ix, iy, 0.0);
    if (iy >= 12)
      f.add(24, iy, -0.5);
  }
  for (int iy : {10, 12})
    for (double z : {0.1, 0.3, 0.6})
      f.add(21, iy, z, PointLabel::kObstacle);
  for (int iy : {11, 13})
    f.add(21, iy, 0.2, PointLabel::kObstacle);
  NegativeObstacleParams p = test_params();
  p.shadow_height_m = 0.3;
  NegativeObstacleDetector detector(p);
  ASSERT_EQ(detector.detect(f.points, f.labels), 3);
  const std::span<const NegativeBorderCell> b = detector.borders();
  EXPECT_EQ(b[0].iy, 11);
  EXPECT_EQ(b[0].kind, BorderKind::kHole);
  EXPECT_EQ(b[1].iy, 13);
  EXPECT_EQ(b[1].kind, BorderKind::kDrop);
  EXPECT_EQ(b[2].iy, 14);
  EXPECT_EQ(b[2].kind, BorderKind::kDrop);
  for (const NegativeBorderCell& c : b)
    EXPECT_EQ(c.ix, 20);

  // With the check off (the default) the bushes' strips have their borders too.
  NegativeObstacleDetector off(test_params());
  EXPECT_EQ(off.detect(f.points, f.labels), 5);
}

TEST(NegativeObstacles, FillMarksTheHoleBehindTheEdgeUpToTheNextGround) {
  // The ditch: edge at ix 24, hidden 25..27, bottom 28..30, hidden 31..34, ground from 35.
  NegativeObstacleParams p = test_params();
  p.fill_m = 0.5;  // 5 cells
  NegativeObstacleDetector half(p);
  const Frame f = ditch();
  ASSERT_EQ(half.detect(f.points, f.labels), 10 * 6);
  expect_ditch_bands(half, 6);  // the edge, then 25..29
  // 2 m would reach past the far side: the band stops before the ground at 35.
  p.fill_m = 2.0;
  NegativeObstacleDetector wide(p);
  ASSERT_EQ(wide.detect(f.points, f.labels), 10 * 11);
  EXPECT_EQ(wide.borders()[10].ix, 34);
  EXPECT_EQ(wide.borders()[11].ix, 24);  // the next strip's edge

  // A hole's band covers the cells where the ground was missing (21..27 in the hole strip).
  Frame h;
  for (int ix = 0; ix <= 20; ++ix)
    h.add(ix, 10, 0.0);
  for (int ix = 28; ix <= 40; ++ix)
    h.add(ix, 10, 0.0);
  NegativeObstacleDetector hole(p);
  ASSERT_EQ(hole.detect(h.points, h.labels), 8);
  EXPECT_EQ(hole.borders()[0].ix, 20);
  EXPECT_EQ(hole.borders()[7].ix, 27);
  EXPECT_EQ(hole.borders()[7].kind, BorderKind::kHole);
}

TEST(NegativeObstacles, FillLowMarksTheSeenBottomAndNotMissingGround) {
  // The ditch: edge at ix 24, hidden 25..27, bottom at -0.4 for 28..30, hidden 31..34, ground
  // from 35. Filling to the low ground marks 24..30 in each strip: the edge, the part it hides
  // and the bottom seen, not the hidden far side 31..34 (no low ground measured there).
  NegativeObstacleParams p = test_params();
  p.fill_low = true;
  NegativeObstacleDetector detector(p);
  const Frame f = ditch();
  ASSERT_EQ(detector.detect(f.points, f.labels), 10 * 7);
  expect_ditch_bands(detector, 7);
  // With fill_m as well, the longer of the two reaches: 1.0 m is ix 34, the low ground ix 30.
  p.fill_m = 1.0;
  NegativeObstacleDetector both(p);
  EXPECT_EQ(both.detect(f.points, f.labels), 10 * 11);
  p.fill_m = 0.2;
  NegativeObstacleDetector low_wins(p);
  EXPECT_EQ(low_wins.detect(f.points, f.labels), 10 * 7);

  // Ground only missing (a hole, no low ground seen): the edge alone, as without fill_low.
  Frame h;
  for (int ix = 0; ix <= 20; ++ix)
    h.add(ix, 10, 0.0);
  for (int ix = 28; ix <= 40; ++ix)
    h.add(ix, 10, 0.0);
  p.fill_m = 0.0;
  NegativeObstacleDetector hole(p);
  ASSERT_EQ(hole.detect(h.points, h.labels), 1);
  EXPECT_EQ(hole.borders()[0].ix, 20);
  EXPECT_EQ(hole.borders()[0].kind, BorderKind::kHole);
}

TEST(NegativeObstacles, LateralScanFindsADitchAlongside) {
  // A ditch alongside the vehicle, on its left: in every strip along x (iy) the ground is all at
  // one level, so the strips find nothing. Across them: ground at 0 for iy 30..39 (y 0..1), the
  // edge's lip hiding iy 40..42, the bottom at -0.4 for iy 43..45.
  Frame f;
  for (int ix = 0; ix < 55; ++ix) {
    for (int iy = 30; iy <= 39; ++iy)
      f.add(ix, iy, 0.0);
    for (int iy = 43; iy <= 45; ++iy)
      f.add(ix, iy, -0.4);
  }
  NegativeObstacleParams p = test_params();
  NegativeObstacleDetector along_x(p);
  EXPECT_EQ(along_x.detect(f.points, f.labels), 0);
  p.lateral = true;
  NegativeObstacleDetector sideways(p);
  ASSERT_EQ(sideways.detect(f.points, f.labels), 55);
  for (int ix = 0; ix < 55; ++ix) {
    const NegativeBorderCell& b = sideways.borders()[ix];
    EXPECT_EQ(b.ix, ix);
    EXPECT_EQ(b.iy, 39);  // the last ground cell before the ditch, going left
    EXPECT_NEAR(b.y_m, 0.95, 1e-6);
    EXPECT_NEAR(b.depth_m, 0.4, 1e-6);
  }
  // With fill_low the band reaches the bottom seen: iy 39..45 in each row.
  p.fill_low = true;
  NegativeObstacleDetector band(p);
  EXPECT_EQ(band.detect(f.points, f.labels), 55 * 7);
  // A pit (ix 20..29, iy 35..44 at -0.4, ground all round) is found by both scans: the strips
  // along x give its near edge (ix 19) and bottom, 10 x 11 cells; the rows sideways its edge on
  // the centre line's side (iy 34) and the same bottom again. Each cell is sent once: 120.
  Frame pit;
  for (int ix = 0; ix < 55; ++ix)
    for (int iy = 0; iy < 60; ++iy)
      pit.add(ix, iy, ix >= 20 && ix <= 29 && iy >= 35 && iy <= 44 ? -0.4 : 0.0);
  NegativeObstacleDetector both(p);
  EXPECT_EQ(both.detect(pit.points, pit.labels), 120);
  p.lateral = false;
  NegativeObstacleDetector strips_only(p);
  EXPECT_EQ(strips_only.detect(pit.points, pit.labels), 110);
}

TEST(NegativeObstacles, EndOfTheDataIsNotAHole) {
  Frame f;
  for (int ix = 0; ix <= 20; ++ix)
    f.add(ix, 3, 0.0);
  NegativeObstacleDetector detector(test_params());
  EXPECT_EQ(detector.detect(f.points, f.labels), 0);
}

TEST(NegativeObstacles, GentleDownhillShallowDipsAndOtherLabelsGiveNoBorders) {
  Frame f;
  for (int ix = 0; ix < 55; ++ix)
    f.add(ix, 20, -0.03 * ix);  // slope -0.3, 3 cm per cell
  for (int ix = 0; ix < 55; ++ix)
    f.add(ix, 21, ix == 30 ? -0.14 : 0.0);  // 14 cm: not deeper than 15 cm
  for (int ix = 0; ix < 55; ++ix)
    f.add(ix, 22, ix > 30 ? -1.0 : 0.0, ix > 30 ? PointLabel::kObstacle : PointLabel::kGround);
  NegativeObstacleDetector detector(test_params());
  EXPECT_EQ(detector.detect(f.points, f.labels), 0);
  // The same dip 1 cm deeper is a drop.
  f.points[55 + 30].z = -0.16f;
  ASSERT_EQ(detector.detect(f.points, f.labels), 1);
  EXPECT_EQ(detector.borders()[0].ix, 29);
  EXPECT_EQ(detector.borders()[0].iy, 21);
}

TEST(NegativeObstacles, PointsOutsideTheWindowAreIgnored) {
  Frame f;
  f.points.push_back({0.4f, 0.0f, -1.0f, 0, 0});  // behind min_x
  f.points.push_back({6.0f, 0.0f, -1.0f, 0, 0});  // at max_x
  f.points.push_back({3.0f, 3.0f, -1.0f, 0, 0});  // at +half_width
  f.labels.assign(3, PointLabel::kGround);
  NegativeObstacleDetector detector(test_params());
  EXPECT_EQ(detector.detect(f.points, f.labels), 0);
  int total = 0;
  for (int iy = 0; iy < detector.cells_y(); ++iy)
    for (int ix = 0; ix < detector.cells_x(); ++ix)
      total += detector.points_in(ix, iy);
  EXPECT_EQ(total, 0);
}

TEST(NegativeObstacles, LabellerOutputOfADitchGivesTheBorder) {
  // One image column straight ahead (y = 0.05: strip 30): ground every 5 cm to 2.95 m, the ditch
  // bottom at -0.4 m from 3.3 to 3.55 m, the far side from 4.0 m.
  std::vector<VehiclePoint> points;
  int v = 99;
  auto add = [&](double x, double z) {
    points.push_back(
        {static_cast<float>(x), 0.05f, static_cast<float>(z), 0, static_cast<std::uint16_t>(v--)});
  };
  for (int i = 0; i < 50; ++i)
    add(0.52 + 0.05 * i, 0.0);
  for (int i = 0; i < 6; ++i)
    add(3.32 + 0.05 * i, -0.4);
  for (int i = 0; i < 20; ++i)
    add(4.02 + 0.05 * i, 0.0);
  ObstacleParams lp;
  lp.contact_x_m = 0.25;
  ObstacleLabeler labeler(lp, 1, 100);
  const LabelCounts counts = labeler.label(points);
  ASSERT_EQ(counts.ground, static_cast<int>(points.size()));
  NegativeObstacleDetector detector(test_params());
  ASSERT_EQ(detector.detect(points, labeler.labels()), 1);
  EXPECT_EQ(detector.borders()[0].ix, 24);  // 2.9 .. 3.0 m
  EXPECT_EQ(detector.borders()[0].iy, 30);
  EXPECT_NEAR(detector.borders()[0].depth_m, 0.4, 1e-6);
}

TEST(NegativeObstacles, ParameterChecks) {
  EXPECT_EQ(check_negative_obstacle_params(test_params()), nullptr);
  NegativeObstacleParams p = test_params();
  p.max_x_m = p.min_x_m;
  EXPECT_STREQ(check_negative_obstacle_params(p), "max_x_m must be above min_x_m");
  p = test_params();
  p.cell_size_m = 0.01;
  p.half_width_m = 30.0;
  EXPECT_STREQ(check_negative_obstacle_params(p),
               "the window has too many cells (at most 4000 a side and 1000000 in all)");
  p = test_params();
  p.fill_m = -0.1;
  EXPECT_STREQ(check_negative_obstacle_params(p),
               "max_gap_m, min_hole_m and fill_m must not be negative");
}

TEST(NegativeObstacles, DetectionAllocatesNothing) {
  NegativeObstacleDetector detector(test_params());
  const Frame f = ditch();
  int borders = 0;
  const auto allocations = test::allocations_in_steady_state(
      3, 50, [&] { borders = detector.detect(f.points, f.labels); });
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(borders, 10);
}

}  // namespace
}  // namespace traverse::perception
