// TautPath, the any-angle post-pass over GridAStar's paths (issue 30 item 3): the line integral
// worked by hand, an empty grid with the goal at 22.5 degrees pulled to one straight segment of
// the Euclidean length, the taut path round an obstacle's corners, a costly strip that a
// line-of-sight shortcut would cut and this one does not, random grids where every kept segment
// is clear and the whole never costs more than the A* path, and zero allocations per call.
#include "planning/astar/taut_path.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <utility>
#include <vector>

#include "tests/support/alloc_guard.hpp"

namespace traverse::planning::astar {
namespace {

struct TestGrid {
  int width = 0;
  int height = 0;
  std::vector<float> factors;
  TestGrid(int w, int h, float fill = 1.0f)
      : width(w), height(h), factors(static_cast<std::size_t>(w * h), fill) {}
  float& at(int x, int y) { return factors[static_cast<std::size_t>(y * width + x)]; }
  StepCosts costs() const {
    return StepCosts{factors.data(), width, height,
                     min_passable_factor(factors.data(), factors.size())};
  }
};

using Planner = GridAStar<64, 64>;

// A* then the pass; `kept` holds the taut corners, `grid_path` the A* path.
struct Pulled {
  PlanResult search;
  std::vector<GridCell> grid_path;
  std::vector<GridCell> kept;
  TautResult taut;
};

Pulled plan_and_pull(Planner& planner, const TestGrid& g, GridCell s, GridCell t) {
  Pulled p;
  std::vector<GridCell> buffer(Planner::kCells);
  p.search = planner.search(g.costs(), s, t, buffer);
  if (p.search.status != PlanStatus::kFound)
    return p;
  buffer.resize(p.search.path_cells);
  p.grid_path = buffer;
  p.taut = TautPath{}.pull(g.costs(), buffer);
  buffer.resize(p.taut.points);
  p.kept = buffer;
  return p;
}

double polyline_length(const std::vector<GridCell>& cells) {
  double sum = 0.0;
  for (std::size_t i = 1; i < cells.size(); ++i)
    sum += std::hypot(cells[i].x - cells[i - 1].x, cells[i].y - cells[i - 1].y);
  return sum;
}

// The distance from the segment between the centres of a and b to the nearest blocked cell
// (a unit square) no more than a cell beyond the segment's box, worked independently of the
// planner: zero when they meet (Liang-Barsky clipping), else the least of the endpoints'
// distances to the square and the square's corners' distances to the segment.
double clearance(const TestGrid& g, GridCell a, GridCell b) {
  const double ax = a.x + 0.5, ay = a.y + 0.5, bx = b.x + 0.5, by = b.y + 0.5;
  const double vx = bx - ax, vy = by - ay;
  const auto point_to_square = [](double px, double py, int x, int y) {
    const double dx = std::max({x - px, 0.0, px - (x + 1)});
    const double dy = std::max({y - py, 0.0, py - (y + 1)});
    return std::hypot(dx, dy);
  };
  const auto point_to_segment = [&](double px, double py) {
    const double len2 = vx * vx + vy * vy;
    const double t =
        len2 > 0.0 ? std::clamp(((px - ax) * vx + (py - ay) * vy) / len2, 0.0, 1.0) : 0.0;
    return std::hypot(px - (ax + t * vx), py - (ay + t * vy));
  };
  const auto meets = [&](int x, int y) {
    const double p[4] = {-vx, vx, -vy, vy};
    const double q[4] = {ax - x, x + 1 - ax, ay - y, y + 1 - ay};
    double t0 = 0.0, t1 = 1.0;
    for (int i = 0; i < 4; ++i) {
      if (p[i] == 0.0) {
        if (q[i] < 0.0)
          return false;
      } else if (p[i] < 0.0) {
        t0 = std::max(t0, q[i] / p[i]);
      } else {
        t1 = std::min(t1, q[i] / p[i]);
      }
    }
    return t0 <= t1;
  };
  double best = 1e9;
  for (int y = std::max(0, std::min(a.y, b.y) - 1);
       y <= std::min(g.height - 1, std::max(a.y, b.y) + 1); ++y) {
    for (int x = std::max(0, std::min(a.x, b.x) - 1);
         x <= std::min(g.width - 1, std::max(a.x, b.x) + 1); ++x) {
      if (is_passable(g.factors[static_cast<std::size_t>(y * g.width + x)]))
        continue;
      double d = meets(x, y)
                     ? 0.0
                     : std::min(point_to_square(ax, ay, x, y), point_to_square(bx, by, x, y));
      for (const auto& [cx, cy] : {std::pair{x, y}, {x + 1, y}, {x, y + 1}, {x + 1, y + 1}})
        d = std::min(d, point_to_segment(cx, cy));
      best = std::min(best, d);
    }
  }
  return best;
}

TEST(TautPath, AShortcutKeepsHalfACellFromBlockedCellsAsTheGridPathDoes) {
  // One blocked cell at (11,3) beside the line from (1,1) to (21,3): the line misses it by
  // 0.45 cell up (0.448 square to it), less than the grid path's steps keep. Refused: the path
  // bends to keep half a cell.
  const TestGrid open(24, 8);
  EXPECT_TRUE(TautPath::clear_of_blocked(open.costs(), {1, 1}, {21, 3}));
  TestGrid g(24, 8);
  g.at(11, 3) = kBlocked;
  EXPECT_FALSE(std::isinf(TautPath::line_cost(g.costs(), {1, 1}, {21, 3})));
  EXPECT_NEAR(clearance(g, {1, 1}, {21, 3}), 0.45 / std::sqrt(1.01), 1e-9);  // slope 0.1
  EXPECT_FALSE(TautPath::clear_of_blocked(g.costs(), {1, 1}, {21, 3}));
  // Alongside a blocked cell at exactly half a cell, as a straight grid step is: allowed.
  EXPECT_TRUE(TautPath::clear_of_blocked(g.costs(), {1, 2}, {21, 2}));
  EXPECT_NEAR(clearance(g, {1, 2}, {21, 2}), 0.5, 1e-9);
  // Between two rows of blocked cells one cell apart: refused (a grid path steps through).
  TestGrid corridor(24, 8);
  for (int x = 5; x < 10; ++x) {
    corridor.at(x, 1) = kBlocked;
    corridor.at(x, 3) = kBlocked;
  }
  EXPECT_FALSE(TautPath::clear_of_blocked(corridor.costs(), {2, 2}, {12, 2}));
  EXPECT_TRUE(TautPath::clear_of_blocked(corridor.costs(), {2, 4}, {12, 4}));
  auto planner = std::make_unique<Planner>();
  const Pulled p = plan_and_pull(*planner, g, {1, 1}, {21, 3});
  ASSERT_EQ(p.search.status, PlanStatus::kFound);
  ASSERT_GE(p.kept.size(), 3U);
  for (std::size_t i = 1; i < p.kept.size(); ++i)
    EXPECT_GE(clearance(g, p.kept[i - 1], p.kept[i]), 0.5 - 1e-9) << "segment " << i;
}

TEST(TautPath, LineCostIsTheMultiplierIntegratedAlongTheSegment) {
  TestGrid g(4, 4);
  g.at(1, 0) = 5.0f;
  g.at(3, 3) = 3.0f;
  const StepCosts c = g.costs();
  // (0.5,0.5)-(2.5,1.5) crosses x=1 at t=1/4, y=1 at 1/2, x=2 at 3/4: cells (0,0), (1,0) at 5,
  // (1,1), (2,1), a quarter of sqrt(5) each.
  EXPECT_NEAR(TautPath::line_cost(c, {0, 0}, {2, 1}), std::sqrt(5.0) * (0.25 * 8.0), 1e-12);
  EXPECT_NEAR(TautPath::line_cost(c, {2, 1}, {0, 0}), 2.0 * std::sqrt(5.0), 1e-12);
  // One step: half its length in each cell.
  EXPECT_NEAR(TautPath::line_cost(c, {3, 2}, {3, 3}), 0.5 * 1.0 + 0.5 * 3.0, 1e-12);
  EXPECT_NEAR(TautPath::line_cost(c, {2, 2}, {3, 3}), kSqrt2 * 0.5 * (1.0 + 3.0), 1e-12);
  EXPECT_NEAR(TautPath::line_cost(c, {0, 3}, {2, 3}), 2.0, 1e-12);
  EXPECT_EQ(TautPath::line_cost(c, {1, 2}, {1, 2}), 0.0);
  // Through a corner beside a blocked cell: refused, as the search refuses the diagonal.
  g.at(1, 0) = kBlocked;
  EXPECT_TRUE(std::isinf(TautPath::line_cost(g.costs(), {0, 0}, {1, 1})));
  EXPECT_TRUE(std::isinf(TautPath::line_cost(g.costs(), {0, 0}, {2, 2})));
  EXPECT_TRUE(std::isinf(TautPath::line_cost(g.costs(), {0, 0}, {3, 1})));  // enters (1,0)
  EXPECT_FALSE(std::isinf(TautPath::line_cost(g.costs(), {0, 1}, {3, 1})));
  EXPECT_TRUE(std::isinf(TautPath::line_cost(g.costs(), {0, 0}, {4, 0})));  // leaves the grid
}

TEST(TautPath, AnEmptyGridWithTheGoalAt22Point5DegreesIsOneStraightSegment) {
  auto planner = std::make_unique<Planner>();
  const TestGrid g(40, 20);
  // atan(12 / 29) = 22.48 degrees.
  const Pulled p = plan_and_pull(*planner, g, {1, 2}, {30, 14});
  ASSERT_EQ(p.search.status, PlanStatus::kFound);
  EXPECT_NEAR(p.search.cost, 17.0 + 12.0 * kSqrt2, 1e-9);  // straight, then diagonal
  ASSERT_EQ(p.kept.size(), 2U);
  EXPECT_EQ(p.kept.front(), (GridCell{1, 2}));
  EXPECT_EQ(p.kept.back(), (GridCell{30, 14}));
  EXPECT_NEAR(p.taut.cost_after, std::sqrt(29.0 * 29.0 + 12.0 * 12.0), 1e-9);
  EXPECT_NEAR(p.taut.cost_before, 17.0 + 12.0 * kSqrt2, 1e-9);
}

TEST(TautPath, AnObstacleIsPassedTautRoundItsCorners) {
  // A wall of cells x 5..14, y 0..9 between start and goal: the taut path runs to the last
  // cell before its top-left corner, along the row above it, and down to the goal. Every
  // shortest grid path passes (4,10) and (15,10), so the answer does not depend on ties.
  auto planner = std::make_unique<Planner>();
  TestGrid g(20, 20);
  for (int y = 0; y <= 9; ++y)
    for (int x = 5; x <= 14; ++x)
      g.at(x, y) = kBlocked;
  const Pulled p = plan_and_pull(*planner, g, {2, 2}, {17, 2});
  ASSERT_EQ(p.search.status, PlanStatus::kFound);
  EXPECT_NEAR(p.search.cost, 23.0 + 4.0 * kSqrt2, 1e-9);
  const std::vector<GridCell> expected{{2, 2}, {4, 10}, {15, 10}, {17, 2}};
  EXPECT_EQ(p.kept, expected);
  EXPECT_NEAR(p.taut.cost_after, 11.0 + 2.0 * std::sqrt(68.0), 1e-9);
}

TEST(TautPath, ACostlyStripIsNotCutThrough) {
  // A strip at 20x free ground across the straight line, open above: A* goes round it, and so
  // does the taut path. A line-of-sight pull (it is not blocked) would cross it: that line is
  // checked to be clear and dearer, so the test cannot pass by accident.
  auto planner = std::make_unique<Planner>();
  TestGrid g(30, 24);
  for (int y = 0; y <= 12; ++y)
    for (int x = 14; x <= 15; ++x)
      g.at(x, y) = 20.0f;
  const GridCell s{2, 5};
  const GridCell t{27, 5};
  const double through = TautPath::line_cost(g.costs(), s, t);
  EXPECT_NEAR(through, 25.0 + 2.0 * 19.0, 1e-9);
  const Pulled p = plan_and_pull(*planner, g, s, t);
  ASSERT_EQ(p.search.status, PlanStatus::kFound);
  EXPECT_LT(p.search.cost, through);  // round, not through
  ASSERT_GE(p.kept.size(), 3U);
  EXPECT_LE(p.taut.cost_after, p.taut.cost_before);
  EXPECT_LT(polyline_length(p.kept), polyline_length(p.grid_path) - 1.0);
  // No kept segment touches the strip: its cost is exactly its length.
  for (std::size_t i = 1; i < p.kept.size(); ++i) {
    const double cost = TautPath::line_cost(g.costs(), p.kept[i - 1], p.kept[i]);
    const double length = std::hypot(p.kept[i].x - p.kept[i - 1].x, p.kept[i].y - p.kept[i - 1].y);
    EXPECT_NEAR(cost, length, 1e-9) << "segment " << i;
  }
}

TEST(TautPath, ACheapStripThePathCrossesIsCrossedStraight) {
  // A strip at 1.5x over the whole height: every path crosses it, and the straight line costs
  // the least of all, so the pass keeps only start and goal.
  auto planner = std::make_unique<Planner>();
  TestGrid g(40, 30);
  for (int y = 0; y < 30; ++y)
    for (int x = 18; x <= 20; ++x)
      g.at(x, y) = 1.5f;
  const Pulled p = plan_and_pull(*planner, g, {2, 4}, {37, 16});
  ASSERT_EQ(p.search.status, PlanStatus::kFound);
  const std::vector<GridCell> expected{{2, 4}, {37, 16}};
  EXPECT_EQ(p.kept, expected);
  EXPECT_LT(p.taut.cost_after, p.taut.cost_before);
}

TEST(TautPath, CornersLeftByImpatienceAreDropped) {
  // With no patience the greedy pass stops at the first refusal and leaves corners the line past
  // them beats; dropping them never costs more, and on uneven grids it often has work to do.
  std::mt19937 rng(77);
  auto planner = std::make_unique<Planner>();
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::uniform_real_distribution<float> m(1.0f, 6.0f);
  int fewer = 0;
  for (int trial = 0; trial < 100; ++trial) {
    TestGrid g(48, 48);
    for (float& f : g.factors)
      f = u(rng) < 0.1 ? kBlocked : (u(rng) < 0.2 ? m(rng) : 1.0f);
    const GridCell s{1, 1};
    const GridCell t{46, 30};
    g.at(s.x, s.y) = 1.0f;
    g.at(t.x, t.y) = 1.0f;
    std::vector<GridCell> path(Planner::kCells);
    const PlanResult r = planner->search(g.costs(), s, t, path);
    if (r.status != PlanStatus::kFound)
      continue;
    path.resize(r.path_cells);
    std::vector<GridCell> kept = path;
    const TautResult greedy = TautPath(0, false).pull(g.costs(), kept);
    kept = path;
    const TautResult dropped = TautPath(0, true).pull(g.costs(), kept);
    EXPECT_LE(dropped.points, greedy.points);
    EXPECT_LE(dropped.cost_after, greedy.cost_after * (1.0 + 1e-12));
    EXPECT_NEAR(dropped.cost_before, greedy.cost_before, 1e-9 * greedy.cost_before);
    if (dropped.points < greedy.points)
      ++fewer;
  }
  EXPECT_GT(fewer, 40);
}

TEST(TautPath, RandomGridsKeepEndsClearSegmentsAndNeverCostMore) {
  std::mt19937 rng(20261225);
  auto planner = std::make_unique<Planner>();
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::uniform_real_distribution<float> m(1.0f, 6.0f);
  int pulled = 0;
  int shortened = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int w = std::uniform_int_distribution<int>(3, 64)(rng);
    const int h = std::uniform_int_distribution<int>(3, 64)(rng);
    const double p_obstacle = std::uniform_real_distribution<double>(0.0, 0.35)(rng);
    const bool costs = trial % 2 == 1;
    TestGrid g(w, h);
    for (float& f : g.factors)
      f = u(rng) < p_obstacle ? kBlocked : (costs ? m(rng) : 1.0f);
    const GridCell s{std::uniform_int_distribution<int>(0, w - 1)(rng),
                     std::uniform_int_distribution<int>(0, h - 1)(rng)};
    const GridCell t{std::uniform_int_distribution<int>(0, w - 1)(rng),
                     std::uniform_int_distribution<int>(0, h - 1)(rng)};
    g.at(s.x, s.y) = 1.0f;
    g.at(t.x, t.y) = 1.0f;
    const Pulled p = plan_and_pull(*planner, g, s, t);
    if (p.search.status != PlanStatus::kFound)
      continue;
    SCOPED_TRACE(testing::Message() << "trial " << trial << " " << w << "x" << h);
    ++pulled;
    ASSERT_FALSE(p.kept.empty());
    EXPECT_EQ(p.kept.front(), s);
    EXPECT_EQ(p.kept.back(), t);
    double before = 0.0;
    for (std::size_t i = 1; i < p.grid_path.size(); ++i)
      before += TautPath::line_cost(g.costs(), p.grid_path[i - 1], p.grid_path[i]);
    double after = 0.0;
    for (std::size_t i = 1; i < p.kept.size(); ++i) {
      const double c = TautPath::line_cost(g.costs(), p.kept[i - 1], p.kept[i]);
      ASSERT_FALSE(std::isinf(c)) << "segment " << i << " touches a blocked cell";
      EXPECT_GE(clearance(g, p.kept[i - 1], p.kept[i]), 0.5 - 1e-9) << "segment " << i;
      after += c;
    }
    EXPECT_NEAR(p.taut.cost_before, before, 1e-9 * std::max(1.0, before));
    EXPECT_NEAR(p.taut.cost_after, after, 1e-9 * std::max(1.0, after));
    EXPECT_LE(after, before * (1.0 + 1e-9));
    for (std::size_t k = 1; k + 1 < p.kept.size(); ++k) {
      const double legs = TautPath::line_cost(g.costs(), p.kept[k - 1], p.kept[k]) +
                          TautPath::line_cost(g.costs(), p.kept[k], p.kept[k + 1]);
      EXPECT_TRUE(!TautPath::clear_of_blocked(g.costs(), p.kept[k - 1], p.kept[k + 1]) ||
                  TautPath::line_cost(g.costs(), p.kept[k - 1], p.kept[k + 1]) >
                      legs * (1.0 + 1e-12))
          << "corner " << k << " could go";
    }
    if (p.kept.size() < p.grid_path.size())
      ++shortened;
  }
  EXPECT_GT(pulled, 150);
  EXPECT_GT(shortened, 50);
}

TEST(TautPath, AShortPathIsKeptAsItIs) {
  const TestGrid g(5, 5);
  std::vector<GridCell> path{{0, 0}, {1, 1}};
  EXPECT_EQ(TautPath{}.pull(g.costs(), path).points, 2U);
  std::vector<GridCell> none;
  EXPECT_EQ(TautPath{}.pull(g.costs(), none).points, 0U);
}

TEST(TautPath, PullAllocatesNothing) {
  ASSERT_TRUE(test::allocation_counting_active());
  std::mt19937 rng(5);
  using Big = GridAStar<201, 201>;
  auto planner = std::make_unique<Big>();
  TestGrid g(201, 201);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (float& f : g.factors)
    f = u(rng) < 0.1 ? kBlocked : 1.0f + 2.0f * static_cast<float>(u(rng));
  std::vector<GridCell> path(Big::kCells);
  const StepCosts costs = g.costs();
  const TautPath taut;
  int i = 0;
  std::uint32_t visited = 0;
  const std::uint64_t allocations = test::allocations_in_steady_state(2, 20, [&] {
    const GridCell s{(i * 37) % 201, (i * 11) % 201};
    const GridCell t{200 - (i * 13) % 201, 200 - (i * 29) % 201};
    const PlanResult r = planner->search(costs, s, t, path);
    if (r.status == PlanStatus::kFound)
      visited += taut.pull(costs, std::span<GridCell>(path.data(), r.path_cells)).cells_visited;
    ++i;
  });
  EXPECT_EQ(allocations, 0U);
  EXPECT_GT(visited, 1000U);  // the passes really ran
}

}  // namespace
}  // namespace traverse::planning::astar
