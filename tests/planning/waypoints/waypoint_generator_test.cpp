// The waypoint generator on crafted maps: resampling with hand-computed points, the path price as
// length x (weight + cell cost), and the choice between A* path and remembered route.
#include "planning/waypoints/waypoint_generator.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

#include "tests/support/alloc_guard.hpp"

namespace traverse::planning::waypoints {
namespace {

using mapping::Point2d;

void expect_points(const WaypointList& got, std::vector<Point2d> want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_NEAR(got[i].x, want[i].x, 1e-9) << "point " << i;
    EXPECT_NEAR(got[i].y, want[i].y, 1e-9) << "point " << i;
  }
}

// A 20 x 20 grid of 1 m cells, origin at (0, 0), all `fill`.
struct Grid {
  explicit Grid(mapping::Cost fill) { cells.fill(fill); }
  void set(int col, int row, mapping::Cost c) {
    cells[static_cast<std::size_t>(row * 20 + col)] = c;
  }
  mapping::CostGridView view() const { return {cells.data(), 20, 20, 1.0, 0.0, 0.0}; }
  std::array<mapping::Cost, 400> cells{};
};

TEST(Resample, StraightLineEvery0p6) {
  const std::array<Point2d, 2> path{{{0, 0}, {3, 0}}};
  WaypointList out;
  ASSERT_TRUE(resample(path, 0.6, out));
  expect_points(out, {{0, 0}, {0.6, 0}, {1.2, 0}, {1.8, 0}, {2.4, 0}, {3.0, 0}});
}

TEST(Resample, AroundACornerAndKeepsTheEnd) {
  // Arc lengths 0, 0.6, 1.2, 1.8, then the end at 2.0.
  const std::array<Point2d, 3> path{{{0, 0}, {1, 0}, {1, 1}}};
  WaypointList out;
  ASSERT_TRUE(resample(path, 0.6, out));
  expect_points(out, {{0, 0}, {0.6, 0}, {1, 0.2}, {1, 0.8}, {1, 1}});
}

TEST(Resample, DuplicatePointsAndEmptyPaths) {
  const std::array<Point2d, 4> path{{{0, 0}, {0, 0}, {0, 1}, {0, 1}}};
  WaypointList out;
  ASSERT_TRUE(resample(path, 0.6, out));
  expect_points(out, {{0, 0}, {0, 0.6}, {0, 1}});
  ASSERT_TRUE(resample(std::span<const Point2d>(), 0.6, out));
  EXPECT_TRUE(out.empty());
}

TEST(Resample, TooLongFillsAndSaysSo) {
  const std::array<Point2d, 2> path{{{0, 0}, {1000, 0}}};
  WaypointList out;
  EXPECT_FALSE(resample(path, 0.6, out));
  ASSERT_EQ(out.size(), kMaxWaypoints);
  EXPECT_NEAR(out.back().x, 0.6 * (kMaxWaypoints - 1), 1e-6);
}

TEST(PathCost, LengthTimesWeightPlusCost) {
  Grid g(10);
  const std::array<Point2d, 2> path{{{0.5, 0.5}, {2.5, 0.5}}};
  const PathCost c = path_cost(g.view(), path, {});
  EXPECT_NEAR(c.cost, 2.0 * (1.0 + 10.0), 1e-9);
  EXPECT_NEAR(c.length_m, 2.0, 1e-12);
  EXPECT_FALSE(c.blocked());
  // Unknown cells at the configured price: half the line over one unknown cell.
  g.set(2, 0, mapping::kCostUnknown);
  PathCostParams p;
  p.unknown_cost = 50.0;
  const PathCost u = path_cost(g.view(), path, p);
  EXPECT_NEAR(u.cost, 1.5 * 11.0 + 0.5 * 51.0, 1e-9);
  EXPECT_EQ(u.unknown_samples, 1);  // 0.5 m steps: samples at 0.75 ... 2.25; one in column 2
  g.set(1, 0, mapping::kCostLethal);
  EXPECT_TRUE(path_cost(g.view(), path, p).blocked());
}

TEST(PathCost, DistanceToPolyline) {
  const std::array<Point2d, 3> path{{{0, 0}, {4, 0}, {4, 4}}};
  EXPECT_DOUBLE_EQ(distance_to_polyline({2, 1}, path), 1.0);
  EXPECT_DOUBLE_EQ(distance_to_polyline({6, 2}, path), 2.0);
  EXPECT_DOUBLE_EQ(distance_to_polyline({-3, -4}, path), 5.0);
}

// Planner goes straight along row 0; the route detours by row 2 (4 m longer).
const std::array<Point2d, 2> kPlanner{{{0.5, 0.5}, {10.5, 0.5}}};
const std::array<Point2d, 4> kRoute{{{0.5, 0.5}, {0.5, 2.5}, {10.5, 2.5}, {10.5, 0.5}}};

TEST(WaypointGenerator, CheaperRouteWinsOverCostlyPlannerPath) {
  Grid g(0);
  for (int c = 3; c <= 7; ++c)
    g.set(c, 0, 200);  // a high-cost strip across the planner's line, 5 m of it
  WaypointGenerator gen;
  WaypointResult r;
  gen.generate(g.view(), kPlanner, kRoute, {0.5, 0.5}, {}, r);
  EXPECT_NEAR(r.planner_cost.cost, 10.0 + 5.0 * 200.0, 1e-9);
  // The route joined from the vehicle: (0.5,0.5) again, then the route: 14 m of free ground.
  EXPECT_NEAR(r.route_cost.cost, 14.0, 1e-9);
  EXPECT_EQ(r.source, PathSource::kRoute);
  ASSERT_FALSE(r.global.empty());
  EXPECT_NEAR(r.global[1].y, 0.5 + 0.6, 1e-9);  // heads up the route's first leg
}

TEST(WaypointGenerator, ShorterPlannerPathWinsOnFreeGround) {
  Grid g(0);
  WaypointGenerator gen;
  WaypointResult r;
  gen.generate(g.view(), kPlanner, kRoute, {0.5, 0.5}, {}, r);
  // 14 x 0.9 = 12.6 > 10: the planner path.
  EXPECT_EQ(r.source, PathSource::kPlanner);
  ASSERT_EQ(r.global.size(), 18u);  // 0 .. 9.6 every 0.6 (17 points) and the end at 10
  EXPECT_NEAR(r.global.back().x, 10.5, 1e-9);
  // The preference decides near-ties: at 0.7 the route (9.8) wins.
  WaypointConfig cfg;
  cfg.route_preference = 0.7;
  WaypointGenerator biased(cfg);
  biased.generate(g.view(), kPlanner, kRoute, {0.5, 0.5}, {}, r);
  EXPECT_EQ(r.source, PathSource::kRoute);
}

TEST(WaypointGenerator, BlockedCandidateLoses) {
  Grid g(0);
  g.set(5, 2, mapping::kCostLethal);  // on the route's long leg
  WaypointConfig cfg;
  cfg.route_preference = 0.1;  // would otherwise pick the route
  WaypointGenerator gen(cfg);
  WaypointResult r;
  gen.generate(g.view(), kPlanner, kRoute, {0.5, 0.5}, {}, r);
  EXPECT_TRUE(r.route_cost.blocked());
  EXPECT_EQ(r.source, PathSource::kPlanner);
  // Only a route: it is used even when it is the only thing there is.
  gen.generate(g.view(), {}, kRoute, {0.5, 0.5}, {}, r);
  EXPECT_EQ(r.source, PathSource::kRoute);
  gen.generate(g.view(), {}, {}, {0.5, 0.5}, {}, r);
  EXPECT_EQ(r.source, PathSource::kNone);
  EXPECT_TRUE(r.local.empty());
}

TEST(WaypointGenerator, RouteJoinedAtItsNearestPoint) {
  Grid g(0);
  WaypointGenerator gen;
  WaypointResult r;
  // Vehicle beside the route's third point: the first two are behind it and dropped.
  gen.generate(g.view(), {}, kRoute, {10.5, 3.5}, {}, r);
  ASSERT_EQ(r.source, PathSource::kRoute);
  expect_points(r.global,
                {{10.5, 3.5}, {10.5, 2.9}, {10.5, 2.3}, {10.5, 1.7}, {10.5, 1.1}, {10.5, 0.5}});
  EXPECT_NEAR(r.route_cost.length_m, 3.0, 1e-12);
}

TEST(WaypointGenerator, ConvertsToLocalFrame) {
  Grid g(0);
  // Local frame rotated 90 degrees left and offset: global = R(90) * local + (0.5, 0.5).
  mapping::FrameTransform tf;
  tf.x = 0.5;
  tf.y = 0.5;
  tf.yaw = M_PI / 2.0;
  WaypointGenerator gen;
  WaypointResult r;
  gen.generate(g.view(), kPlanner, {}, {0.5, 0.5}, tf, r);
  ASSERT_EQ(r.local.size(), r.global.size());
  // Global (6.5, 0.5) is 6 m east of the origin, which is local -y.
  EXPECT_NEAR(r.local[10].x, 0.0, 1e-9);
  EXPECT_NEAR(r.local[10].y, -6.0, 1e-9);
}

TEST(WaypointGenerator, NoAllocations) {
  Grid g(0);
  g.set(4, 0, 100);
  WaypointGenerator gen;
  WaypointResult r;
  mapping::FrameTransform tf;
  tf.yaw = 0.3;
  EXPECT_EQ(test::allocations_in_steady_state(
                2, 200,
                [&] {
                  gen.generate(g.view(), kPlanner, kRoute, {0.5, 0.5}, tf, r);
                }),
            0u);
}

}  // namespace
}  // namespace traverse::planning::waypoints
