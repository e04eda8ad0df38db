// Inserting frames into a scrolling grid of map cells, learning by experience under the vehicle's
// footprint, fusing rectangles and whole grids, and no allocations on any of it (DESIGN.md
// sections 3 and 6).
#include "mapping/cells/map_update.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <set>
#include <utility>

#include "tests/support/alloc_guard.hpp"

namespace traverse::mapping::cells {
namespace {

const FusionParams kParams;

TEST(InsertCostPoints, CountsInsertedOutsideAndRejected) {
  CellGrid<20> grid(0.5, 0.0, 0.0);  // world cells -10..9: x, y in [-5, 5)
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const CostPoint points[] = {
      {0.2, 0.2, 100, Source::kStereo},             // cell (0, 0)
      {0.3, 0.4, 110, Source::kStereo},             // same cell, agrees
      {-4.9, 2.6, 30, Source::kColour},             // cell (-10, 5)
      {-5.1, 0.0, 30, Source::kColour},             // outside, west
      {nan, 0.0, 30, Source::kColour},              // not a number
      {1.0, 1.0, kCostUnknown, Source::kStereo},    // no evidence
      {1.0, 1.0, 10, static_cast<Source>(200)},     // corrupt source
      {4.99, -5.0, kCostLethal, Source::kContact},  // cell (9, -10): a bumper hit
  };
  const InsertStats stats = insert_cost_points(grid, std::span<const CostPoint>(points), kParams);
  EXPECT_EQ(stats.inserted, 4);
  EXPECT_EQ(stats.outside, 2);
  EXPECT_EQ(stats.rejected, 2);
  EXPECT_EQ(stats.touched.col0, -10);
  EXPECT_EQ(stats.touched.row0, -10);
  EXPECT_EQ(stats.touched.col1, 10);
  EXPECT_EQ(stats.touched.row1, 6);
  const MapCell& c = *grid.cell(0, 0);
  EXPECT_EQ(c.evidence(Source::kStereo).cost, 105);
  EXPECT_EQ(c.evidence(Source::kStereo).confidence, 80);
  EXPECT_EQ(c.fused, kCostUnknown);  // not fused until asked
  fuse_rect(grid, stats.touched, kParams);
  EXPECT_EQ(grid.cell(0, 0)->fused, 105);
  EXPECT_EQ(grid.cell(-10, 5)->fused, 30);
  EXPECT_EQ(grid.cell(9, -10)->fused, kCostLethal);
  EXPECT_EQ(grid.cell(1, 1)->fused, kCostUnknown);
}

TEST(InsertHeightPoints, StatisticsPerCell) {
  CellGrid<10> grid(1.0, 0.0, 0.0);
  const HeightPoint points[] = {{0.5, 0.5, 0.0f, false},
                                {0.6, 0.1, 0.2f, false},
                                {0.9, 0.9, 1.2f, true},
                                {2.5, 0.5, std::numeric_limits<float>::infinity(), false},
                                {100.0, 0.0, 0.0f, false}};
  const InsertStats stats =
      insert_height_points(grid, std::span<const HeightPoint>(points), kParams);
  EXPECT_EQ(stats.inserted, 3);
  EXPECT_EQ(stats.rejected, 1);
  EXPECT_EQ(stats.outside, 1);
  const MapCell& c = *grid.cell(0, 0);
  EXPECT_FLOAT_EQ(c.ground.mean, 0.1f);
  EXPECT_FLOAT_EQ(c.ground.variance(), 0.01f);
  EXPECT_FLOAT_EQ(c.obstacle.max, 1.2f);
  EXPECT_EQ(c.elevation_confidence, 12);
}

std::set<std::pair<int, int>> voted_cells(CellGrid<20>& grid) {
  std::set<std::pair<int, int>> out;
  grid.for_each_cell(grid.window(), [&](int col, int row, MapCell& c) {
    if (c.evidence(Source::kContact).confidence > 0)
      out.emplace(col, row);
  });
  return out;
}

TEST(FootprintGate, AVehicleStandingStillVotesOnce) {
  Footprint f;
  f.min_travel_m = 0.3;
  FootprintGate gate;
  EXPECT_TRUE(gate.should_vote(10.0, 5.0, f));   // the first pose always votes
  EXPECT_FALSE(gate.should_vote(10.0, 5.0, f));  // standing still (pressed against a wall)
  EXPECT_FALSE(gate.should_vote(10.2, 5.0, f));  // 0.2 m on: not yet
  EXPECT_TRUE(gate.should_vote(10.0, 5.35, f));  // 0.35 m from the last vote
  EXPECT_FALSE(gate.should_vote(10.1, 5.35, f));
  f.min_travel_m = 0.0;  // the built-in default: every cycle
  EXPECT_TRUE(gate.should_vote(10.1, 5.3, f));
  EXPECT_TRUE(gate.should_vote(10.1, 5.3, f));
}

TEST(DriveOver, VotesFreeForTheCellsUnderTheFootprint) {
  // 0.2 m cells, 0.9 x 0.7 m body at (0.1, 0.1) facing east: cell centres within 0.45 m along
  // and 0.35 m across are x = -0.3..0.5 (cols -2..2) and y = -0.1..0.3 (rows -1..1).
  auto grid = std::make_unique<CellGrid<20>>(0.2, 0.0, 0.0);
  const Footprint body{0.9, 0.7};
  EXPECT_EQ(drive_over(*grid, body, 0.1, 0.1, 0.0, kParams), 15);
  std::set<std::pair<int, int>> expected;
  for (int col = -2; col <= 2; ++col)
    for (int row = -1; row <= 1; ++row)
      expected.emplace(col, row);
  EXPECT_EQ(voted_cells(*grid), expected);

  // Facing north the same body covers 3 columns by 5 rows.
  grid = std::make_unique<CellGrid<20>>(0.2, 0.0, 0.0);
  EXPECT_EQ(drive_over(*grid, body, 0.1, 0.1, std::numbers::pi / 2, kParams), 15);
  expected.clear();
  for (int col = -1; col <= 1; ++col)
    for (int row = -2; row <= 2; ++row)
      expected.emplace(col, row);
  EXPECT_EQ(voted_cells(*grid), expected);
  EXPECT_EQ(drive_over(*grid, body, std::nan(""), 0.0, 0.0, kParams), 0);
}

TEST(DriveOver, LearningByExperienceLowersTheFusedCostOnlyWhereDriven) {
  CellGrid<20> grid(0.2, 0.0, 0.0);
  // Stereo sees the whole window as tall-grass "obstacle" at 200.
  grid.for_each_cell(grid.window(),
                     [](int, int, MapCell& c) { observe(c, Source::kStereo, 200, kParams); });
  drive_over(grid, Footprint{0.9, 0.7}, 0.1, 0.1, 0.0, kParams);
  fuse_grid(grid, kParams);
  EXPECT_EQ(grid.cell(0, 0)->fused, 50);  // (200*1 + 0*3) / 4
  EXPECT_EQ(grid.cell(2, 1)->fused, 50);
  EXPECT_EQ(grid.cell(3, 0)->fused, 200);
  EXPECT_EQ(grid.cell(0, 2)->fused, 200);
}

TEST(MapUpdate, FullFrameAndRasterRoundTrip) {
  auto grid = std::make_unique<CellGrid<200>>(0.2, 0.0, 0.0);
  auto points = std::make_unique<std::array<CostPoint, 400>>();
  for (int i = 0; i < 400; ++i) {
    (*points)[i] = {-19.95 + 0.1 * i, 3.05, static_cast<Cost>(i % 251), Source::kTerrainLearning};
  }
  const InsertStats stats = insert_cost_points(*grid, std::span<const CostPoint>(*points), kParams);
  EXPECT_EQ(stats.inserted, 400);
  fuse_rect(*grid, stats.touched, kParams);
  auto raster = std::make_unique<std::array<Cost, 200 * 200>>();
  const CostGridView view = grid->write_raster(std::span<Cost, 200 * 200>(*raster), fused_cost);
  // Points 0 and 1 (costs 0 and 1, x = -19.95 and -19.85) share world cell (-100, 15): raster
  // column 0, row 115; equal votes of 30 mix to (0*30 + 1*30 + 30) / 60 = 1.
  EXPECT_EQ(view.at(0, 115), 1);
  EXPECT_EQ(view.at_point(-19.95, 3.05), 1);
  EXPECT_EQ(view.at(199, 115), 148);  // points 398, 399: costs 147, 148 mix to 148
  EXPECT_EQ(view.at(0, 114), kCostUnknown);
}

TEST(MapUpdate, InsertFuseDriveAndScrollAllocateNothing) {
  ASSERT_TRUE(test::allocation_counting_active());  // else a zero below would prove nothing
  auto grid = std::make_unique<CellGrid<200>>(0.2, 0.0, 0.0);
  auto points = std::make_unique<std::array<CostPoint, 20000>>();
  auto heights = std::make_unique<std::array<HeightPoint, 2000>>();
  for (int i = 0; i < 20000; ++i) {
    const double a = i * 0.013;
    (*points)[i] = {std::cos(a) * (i % 97) * 0.2, std::sin(a) * (i % 89) * 0.2,
                    static_cast<Cost>((i * 37) % 251), static_cast<Source>(i % kSourceCount)};
  }
  for (int i = 0; i < 2000; ++i)
    (*heights)[i] = {(*points)[i].x, (*points)[i].y, 0.01f * static_cast<float>(i % 50),
                     i % 3 == 0};
  double x = 0.0;
  int inserted = 0;
  const auto allocations = test::allocations_in_steady_state(2, 10, [&] {
    x += 0.25;
    grid->scroll_to(x, 0.1 * x);
    const InsertStats s = insert_cost_points(*grid, std::span<const CostPoint>(*points), kParams);
    insert_height_points(*grid, std::span<const HeightPoint>(*heights), kParams);
    inserted += s.inserted;
    drive_over(*grid, Footprint{}, x, 0.1 * x, 0.3, kParams);
    fuse_rect(*grid, s.touched, kParams);
    fuse_grid(*grid, kParams);
  });
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(inserted, 100000);
}

}  // namespace
}  // namespace traverse::mapping::cells
