// The follower on crafted WM1 maps (200 x 200 cells of 0.2 m, vehicle at the centre): open field,
// an obstacle ahead, a wall with a gap, no way out, poor ground, slowing near obstacles, unknown
// ground, corridor mode, side clearance, and no allocations in select().
#include "planning/follower/follower.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <memory>

#include "planning/follower/side_clearance.hpp"
#include "tests/support/alloc_guard.hpp"

namespace traverse::planning::follower {
namespace {

using mapping::Cost;
using mapping::Point2d;
using mapping::Pose2d;

constexpr int kSide = 200;

struct LocalGrid {
  explicit LocalGrid(Cost fill = 0) { cells.fill(fill); }
  mapping::CostGridView view() const { return {cells.data(), kSide, kSide, 0.2, -20.0, -20.0}; }
  // Every cell whose centre lies in [x0, x1] x [y0, y1].
  void fill_rect(double x0, double x1, double y0, double y1, Cost c) {
    const mapping::CostGridView v = view();
    for (int r = 0; r < kSide; ++r)
      for (int col = 0; col < kSide; ++col)
        if (v.center_x(col) >= x0 && v.center_x(col) <= x1 && v.center_y(r) >= y0 &&
            v.center_y(r) <= y1)
          cells[static_cast<std::size_t>(r * kSide + col)] = c;
  }
  std::array<Cost, kSide * kSide> cells{};
};

class FollowerTest : public ::testing::Test {
 protected:
  FollowerResult run(const LocalGrid& g, Point2d goal, Pose2d pose = {},
                     FollowerMode mode = FollowerMode::kNormal) {
    return follower_.select(g.view(), pose, goal, mode);
  }
  const Trajectory& chosen(const FollowerResult& r, FollowerMode mode = FollowerMode::kNormal) {
    return follower_.trajectories(mode)[static_cast<std::size_t>(r.trajectory)];
  }
  Follower follower_;
};

TEST_F(FollowerTest, OpenFieldGoesStraightAtTheGoal) {
  ASSERT_TRUE(follower_.ok());
  const LocalGrid g;
  const FollowerResult r = run(g, {8, 0});
  ASSERT_FALSE(r.blocked);
  EXPECT_DOUBLE_EQ(chosen(r).curvature, 0.0);
  EXPECT_DOUBLE_EQ(r.speed_mps, 1.2);
  EXPECT_DOUBLE_EQ(r.turn_rate_rad_s, 0.0);
  EXPECT_DOUBLE_EQ(r.speed_factor, 1.0);
  // 3 m straight at the goal, full speed bonus, nothing else.
  EXPECT_NEAR(r.score.progress_m, 3.0, 1e-9);
  EXPECT_NEAR(r.score.total, 3.0 + 0.3, 1e-9);
  EXPECT_EQ(r.evaluated, 47);
  EXPECT_EQ(r.rejected_lethal, 0);
  // The vehicle facing north with the goal north of it: straight again (the frame is honoured).
  const FollowerResult north = run(g, {0, 8}, {0, 0, M_PI / 2.0});
  EXPECT_DOUBLE_EQ(chosen(north).curvature, 0.0);
  // A goal to the left turns left.
  EXPECT_GT(run(g, {0, 8}).turn_rate_rad_s, 0.0);
  const msg::DriveCommand cmd = to_drive_command(r, 5, 6);
  EXPECT_EQ(cmd.mode, msg::DriveMode::kVelocity);
  EXPECT_DOUBLE_EQ(cmd.speed_mps, 1.2);
  EXPECT_EQ(cmd.sequence, 6u);
}

TEST_F(FollowerTest, ObstacleAheadTurnsToTheFreeSide) {
  LocalGrid left_heavy;  // covers straight ahead, more of it on the left
  left_heavy.fill_rect(1.95, 2.65, -0.35, 0.95, mapping::kCostLethal);
  const FollowerResult r = run(left_heavy, {8, 0});
  ASSERT_FALSE(r.blocked);
  EXPECT_LT(r.turn_rate_rad_s, 0.0);
  EXPECT_GT(r.score.progress_m, 1.0);
  EXPECT_GT(r.rejected_lethal, 0);
  LocalGrid right_heavy;
  right_heavy.fill_rect(1.95, 2.65, -0.95, 0.35, mapping::kCostLethal);
  const FollowerResult m = run(right_heavy, {8, 0});
  ASSERT_FALSE(m.blocked);
  EXPECT_GT(m.turn_rate_rad_s, 0.0);
  EXPECT_GT(m.score.progress_m, 1.0);
  // (Not exact mirror images: a raster cell edge lies on y = 0 and belongs to the north side.)
}

TEST_F(FollowerTest, WallWithAGapPicksTheGap) {
  for (const double side : {1.0, -1.0}) {
    LocalGrid closed;
    closed.fill_rect(1.6, 2.0, -20, 20, mapping::kCostLethal);
    LocalGrid gap = closed;
    // A 2 m gap whose near edge is on the goal line.
    gap.fill_rect(1.6, 2.0, side > 0 ? 0.0 : -2.0, side > 0 ? 2.0 : 0.0, 0);
    const FollowerResult through = run(gap, {8, 0});
    ASSERT_FALSE(through.blocked) << side;
    EXPECT_GT(through.turn_rate_rad_s * side, 0.0) << side;
    EXPECT_GT(through.score.progress_m, 1.0) << side;
    // Without the gap the best the follower can do makes much less progress.
    const FollowerResult wall = run(closed, {8, 0});
    EXPECT_LT(wall.score.progress_m, 1.0) << side;
  }
}

TEST_F(FollowerTest, NoWayOutStopsAndSaysSo) {
  LocalGrid g(mapping::kCostLethal);
  // Free only within 0.55 m of the centre: less than the footprint's corner radius (0.64 m), so
  // even turning in place sweeps a lethal cell.
  const mapping::CostGridView v = g.view();
  for (int r = 0; r < kSide; ++r)
    for (int c = 0; c < kSide; ++c)
      if (std::hypot(v.center_x(c), v.center_y(r)) < 0.55)
        g.cells[static_cast<std::size_t>(r * kSide + c)] = 0;
  const FollowerResult r = run(g, {8, 0});
  EXPECT_TRUE(r.blocked);
  EXPECT_EQ(r.trajectory, -1);
  EXPECT_DOUBLE_EQ(r.speed_mps, 0.0);
  EXPECT_DOUBLE_EQ(r.turn_rate_rad_s, 0.0);
  EXPECT_EQ(r.rejected_lethal, r.evaluated);
  EXPECT_DOUBLE_EQ(r.rejected_fraction(), 1.0);
  const msg::DriveCommand cmd = to_drive_command(r, 0, 1);
  EXPECT_EQ(cmd.mode, msg::DriveMode::kStop);
  EXPECT_DOUBLE_EQ(cmd.speed_mps, 0.0);
}

TEST_F(FollowerTest, PoorGroundSlowsDown) {
  // Uniform cost: every arc has the same mean cost, so the straight one still wins, slower.
  // Factor = 1 - (c - 60) / (200 - 60) x (1 - 0.3).
  const FollowerResult fair = run(LocalGrid(125), {8, 0});
  ASSERT_FALSE(fair.blocked);
  EXPECT_NEAR(fair.score.mean_cost, 125.0, 1e-9);
  EXPECT_NEAR(fair.speed_factor, 0.675, 1e-12);
  EXPECT_NEAR(fair.speed_mps, 1.2 * 0.675, 1e-12);
  const FollowerResult bad = run(LocalGrid(240), {8, 0});
  EXPECT_NEAR(bad.speed_factor, 0.3, 1e-12);
  EXPECT_NEAR(bad.speed_mps, 0.36, 1e-12);
  EXPECT_DOUBLE_EQ(run(LocalGrid(60), {8, 0}).speed_mps, 1.2);
}

TEST_F(FollowerTest, NearObstaclesSlowsDownWhenAsked) {
  // A corridor of obstacle cells (230: at or above clearance_cost, not lethal) on both sides of
  // the straight arc: it stays the best, its footprint's gap is 0.2 m (the row of the arc's
  // cells has its centre at y = 0.1, the nearest obstacle row at y = 0.7; half width 0.4 m).
  LocalGrid corridor;
  corridor.fill_rect(-20, 20, 0.65, 0.75, 230);
  corridor.fill_rect(-20, 20, -0.75, -0.65, 230);
  const FollowerResult off = run(corridor, {8, 0});
  ASSERT_FALSE(off.blocked);
  EXPECT_DOUBLE_EQ(chosen(off).curvature, 0.0);
  EXPECT_NEAR(off.score.clearance_m, 0.2, 1e-9);
  EXPECT_DOUBLE_EQ(off.speed_factor, 1.0);  // off as default: the gap alone does not slow
  FollowerConfig config;
  config.speed.slow_clearance_m = 0.5;
  const Follower careful(config);
  const FollowerResult on = careful.select(corridor.view(), {}, {8, 0}, FollowerMode::kNormal);
  ASSERT_FALSE(on.blocked);
  EXPECT_EQ(on.trajectory, off.trajectory);  // the same arc, only slower
  // Factor = 1 - (1 - gap / 0.5) x (1 - 0.3) = 0.58.
  EXPECT_NEAR(on.speed_factor, 0.58, 1e-9);
  EXPECT_NEAR(on.speed_mps, 1.2 * 0.58, 1e-9);
  // Open ground: no obstacle within the clearance radius, full speed.
  EXPECT_DOUBLE_EQ(
      careful.select(LocalGrid().view(), {}, {8, 0}, FollowerMode::kNormal).speed_factor, 1.0);
}

TEST_F(FollowerTest, ProgressStopsAtAnObstacleLineWhenAsked) {
  // A ditch's edge as WM1 holds it: one row of 250 cells (blocked, not lethal) across the way at
  // x = 1.8..2.0, with a gap on the left (y 0.4..4). Priced only in the mean cost, the line is
  // cheap to cross: the straight arc at the goal wins. With progress stopping at cells of 250, the
  // straight arc's progress ends before the line, and the follower turns for the gap.
  LocalGrid edge;
  edge.fill_rect(1.85, 1.95, -20, 20, 250);
  edge.fill_rect(1.85, 1.95, 0.45, 4.0, 0);
  const FollowerResult crossing = run(edge, {8, 0});
  ASSERT_FALSE(crossing.blocked);
  EXPECT_DOUBLE_EQ(chosen(crossing).curvature, 0.0);
  EXPECT_NEAR(crossing.score.progress_m, 3.0, 1e-9);

  FollowerConfig config;
  config.scoring.progress_stop_cost = 250;
  const Follower stopping(config);
  const FollowerResult r = stopping.select(edge.view(), {}, {8, 0}, FollowerMode::kNormal);
  ASSERT_FALSE(r.blocked);
  EXPECT_GT(r.turn_rate_rad_s, 0.0);
  // Through the gap it makes more progress than the straight arc is now allowed (1.2 m, below).
  EXPECT_GT(r.score.progress_m, 1.3);
  // The straight arc itself: its progress is what it makes before its footprint meets the line.
  FollowerConfig straight_only = config;
  straight_only.normal.curvature_count = 1;
  straight_only.normal.speed_count = 1;
  straight_only.normal.turn_in_place_rad_s = 0.0;
  const Follower straight(straight_only);
  const FollowerResult s = straight.select(edge.view(), {}, {8, 0}, FollowerMode::kNormal);
  // Poses 0.2 m apart; the front is 0.5 m ahead: the pose at 1.4 m meets the line, 1.2 m counts.
  EXPECT_NEAR(s.score.progress_m, 1.2, 1e-9);
}

TEST_F(FollowerTest, UnknownGroundPricedOrRejected) {
  LocalGrid g(mapping::kCostUnknown);
  const FollowerResult priced = run(g, {8, 0});
  ASSERT_FALSE(priced.blocked);
  EXPECT_NEAR(priced.score.mean_cost, 120.0, 1e-9);
  EXPECT_NEAR(priced.speed_factor, 1.0 - 60.0 / 140.0 * 0.7, 1e-12);
  FollowerConfig strict;
  strict.scoring.reject_unknown = true;
  const Follower cautious(strict);
  const FollowerResult refused = cautious.select(g.view(), {}, {8, 0}, FollowerMode::kNormal);
  EXPECT_TRUE(refused.blocked);
  EXPECT_EQ(refused.rejected_unknown, refused.evaluated);
}

TEST_F(FollowerTest, CorridorModeHasMoreSlowerTrajectories) {
  EXPECT_EQ(follower_.trajectories(FollowerMode::kCorridor).size(), 21u * 2u + 2u);
  const FollowerResult r = run(LocalGrid(), {8, 0}, {}, FollowerMode::kCorridor);
  ASSERT_FALSE(r.blocked);
  EXPECT_DOUBLE_EQ(r.speed_mps, 0.5);
  EXPECT_EQ(r.evaluated, 44);
  // A corridor 1.6 m wide: the normal set's fast arcs leave it; the corridor set drives it.
  LocalGrid corridor(mapping::kCostLethal);
  corridor.fill_rect(-3, 10, -0.8, 0.8, 0);
  const FollowerResult c = run(corridor, {8, 0}, {}, FollowerMode::kCorridor);
  ASSERT_FALSE(c.blocked);
  EXPECT_DOUBLE_EQ(c.turn_rate_rad_s, 0.0);
  EXPECT_LE(c.speed_mps, 0.5);
}

TEST(SideClearanceTest, GapsOnEachSide) {
  LocalGrid g;
  g.fill_rect(-3, 3, 1.0, 1.4, mapping::kCostLethal);    // left wall, first centre at y = 1.1
  g.fill_rect(-3, 3, -2.0, -1.6, mapping::kCostLethal);  // right wall, first centre at -1.7
  const SideClearance s = side_clearance(g.view(), {}, VehicleShape{}, 220, 3.0);
  // Cells start at 1.0 and -1.6; the sides are at +-0.4; half-cell steps of 0.1 m.
  EXPECT_NEAR(s.left_m, 0.6, 1e-9);
  EXPECT_NEAR(s.right_m, 1.2, 1e-9);
  const SideClearance open = side_clearance(LocalGrid().view(), {}, VehicleShape{}, 220, 3.0);
  EXPECT_DOUBLE_EQ(open.left_m, 3.0);
  EXPECT_DOUBLE_EQ(open.right_m, 3.0);
}

TEST_F(FollowerTest, SelectAllocatesNothing) {
  auto g = std::make_unique<LocalGrid>();
  g->fill_rect(1.5, 2.1, -0.5, 1.5, mapping::kCostLethal);
  int i = 0;
  EXPECT_EQ(test::allocations_in_steady_state(2, 50,
                                              [&] {
                                                const auto mode = ++i % 2 == 0
                                                                      ? FollowerMode::kNormal
                                                                      : FollowerMode::kCorridor;
                                                (void)run(*g, {8, 0}, {0.1 * i, 0, 0}, mode);
                                              }),
            0u);
}

}  // namespace
}  // namespace traverse::planning::follower
