// GridAStar against an independent brute-force Dijkstra on hundreds of random grids (random
// obstacles and random multipliers), the returned path checked for connectivity, legality (no
// corner cutting) and its cost, the edge cases, and zero allocations in search().
#include "planning/astar/grid_astar.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <queue>
#include <random>
#include <vector>

#include "tests/support/alloc_guard.hpp"

namespace traverse::planning::astar {
namespace {

struct TestGrid {
  int width = 0;
  int height = 0;
  std::vector<float> factors;
  bool passable(int x, int y) const {
    return x >= 0 && y >= 0 && x < width && y < height && is_passable(at(x, y));
  }
  float at(int x, int y) const { return factors[static_cast<std::size_t>(y * width + x)]; }
  StepCosts costs() const {
    return StepCosts{factors.data(), width, height,
                     min_passable_factor(factors.data(), factors.size())};
  }
};

// Reference: plain Dijkstra over the same movement rules, written independently of the planner
// (explicit neighbour list, std::priority_queue with lazy deletion).
double dijkstra(const TestGrid& g, GridCell s, GridCell t) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> dist(g.factors.size(), inf);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
  if (!g.passable(s.x, s.y) || !g.passable(t.x, t.y))
    return inf;
  dist[static_cast<std::size_t>(s.y * g.width + s.x)] = 0.0;
  q.push({0.0, s.y * g.width + s.x});
  while (!q.empty()) {
    const auto [d, c] = q.top();
    q.pop();
    if (d > dist[static_cast<std::size_t>(c)])
      continue;
    const int x = c % g.width;
    const int y = c / g.width;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if ((dx == 0 && dy == 0) || !g.passable(x + dx, y + dy))
          continue;
        if (dx != 0 && dy != 0 && (!g.passable(x + dx, y) || !g.passable(x, y + dy)))
          continue;
        const double len = (dx != 0 && dy != 0) ? std::sqrt(2.0) : 1.0;
        const double nd = d + len * static_cast<double>(g.at(x + dx, y + dy));
        const int n = (y + dy) * g.width + x + dx;
        if (nd < dist[static_cast<std::size_t>(n)]) {
          dist[static_cast<std::size_t>(n)] = nd;
          q.push({nd, n});
        }
      }
    }
  }
  return dist[static_cast<std::size_t>(t.y * g.width + t.x)];
}

// The path must run start..goal through passable cells by legal steps, and its step costs must
// add up to the reported cost.
void expect_legal_path(const TestGrid& g, std::span<const GridCell> path, GridCell s, GridCell t,
                       double cost) {
  ASSERT_FALSE(path.empty());
  EXPECT_EQ(path.front(), s);
  EXPECT_EQ(path.back(), t);
  double sum = 0.0;
  for (std::size_t i = 0; i < path.size(); ++i) {
    ASSERT_TRUE(g.passable(path[i].x, path[i].y)) << "cell " << i;
    if (i == 0)
      continue;
    const int dx = path[i].x - path[i - 1].x;
    const int dy = path[i].y - path[i - 1].y;
    ASSERT_TRUE(std::abs(dx) <= 1 && std::abs(dy) <= 1 && (dx != 0 || dy != 0)) << "step " << i;
    if (dx != 0 && dy != 0) {
      ASSERT_TRUE(g.passable(path[i - 1].x + dx, path[i - 1].y)) << "corner cut at " << i;
      ASSERT_TRUE(g.passable(path[i - 1].x, path[i - 1].y + dy)) << "corner cut at " << i;
    }
    sum += ((dx != 0 && dy != 0) ? std::sqrt(2.0) : 1.0) *
           static_cast<double>(g.at(path[i].x, path[i].y));
  }
  EXPECT_NEAR(sum, cost, 1e-9 * std::max(1.0, cost));
}

TestGrid random_grid(std::mt19937& rng, int width, int height, double obstacle_p, bool costs) {
  TestGrid g{width, height, {}};
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::uniform_real_distribution<float> m(1.0f, 6.0f);
  g.factors.resize(static_cast<std::size_t>(width * height));
  for (float& f : g.factors)
    f = u(rng) < obstacle_p ? kBlocked : (costs ? m(rng) : 1.0f);
  return g;
}

using Planner = GridAStar<40, 40>;

TEST(GridAStar, MatchesDijkstraOnRandomGrids) {
  std::mt19937 rng(20261214);
  auto planner = std::make_unique<Planner>();
  std::vector<GridCell> path(Planner::kCells);
  int found = 0;
  int unreachable = 0;
  for (int trial = 0; trial < 400; ++trial) {
    std::uniform_int_distribution<int> side(1, 40);
    const int w = side(rng);
    const int h = side(rng);
    const double p = std::uniform_real_distribution<double>(0.0, 0.45)(rng);
    const TestGrid g = random_grid(rng, w, h, p, trial % 2 == 1);
    std::uniform_int_distribution<int> ux(0, w - 1);
    std::uniform_int_distribution<int> uy(0, h - 1);
    GridCell s{ux(rng), uy(rng)};
    GridCell t{ux(rng), uy(rng)};
    const double expected = dijkstra(g, s, t);
    const PlanResult r = planner->search(g.costs(), s, t, path);
    SCOPED_TRACE(testing::Message() << "trial " << trial << " " << w << "x" << h << " from " << s.x
                                    << "," << s.y << " to " << t.x << "," << t.y);
    if (!g.passable(s.x, s.y)) {
      EXPECT_EQ(r.status, PlanStatus::kStartBlocked);
    } else if (!g.passable(t.x, t.y)) {
      EXPECT_EQ(r.status, PlanStatus::kGoalBlocked);
    } else if (std::isinf(expected)) {
      EXPECT_EQ(r.status, PlanStatus::kUnreachable);
      ++unreachable;
    } else {
      ASSERT_EQ(r.status, PlanStatus::kFound);
      EXPECT_NEAR(r.cost, expected, 1e-9 * std::max(1.0, expected));
      expect_legal_path(g, std::span<const GridCell>(path.data(), r.path_cells), s, t, r.cost);
      EXPECT_GE(r.expansions, 1U);
      ++found;
    }
  }
  // The mix must really cover both outcomes, or the test proves less than it claims.
  EXPECT_GT(found, 200);
  EXPECT_GT(unreachable, 10);
}

// The open list is a bucket queue whose width follows the smallest step, with a ring of buckets
// and an overflow list for f beyond it. Multipliers spread over up to six decades put many cells
// in the overflow list (decrease-keys there included) and wrap the ring many times; min_factor 0
// (Dijkstra) takes the width from the start's neighbours; small integer multipliers make many
// exact ties. All must stay exact. (A decrease-key within the overflow list that
// did not lower its minimum failed 2 of these searches.)
TEST(GridAStar, MatchesDijkstraWhateverTheCostSpread) {
  std::mt19937 rng(20261219);
  auto planner = std::make_unique<Planner>();
  std::vector<GridCell> path(Planner::kCells);
  int found = 0;
  int failures = 0;
  for (int trial = 0; trial < 3000 && failures < 5; ++trial) {
    std::uniform_int_distribution<int> side(20, 40);
    TestGrid g{side(rng), side(rng), {}};
    g.factors.resize(static_cast<std::size_t>(g.width * g.height));
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const int kind = trial % 3;
    const double decades = u(rng) * 6.0;
    for (float& f : g.factors) {
      if (u(rng) < 0.2)
        f = kBlocked;
      else if (kind == 2)
        f = static_cast<float>(1 + static_cast<int>(u(rng) * 3.0));
      else
        f = static_cast<float>(std::pow(10.0, u(rng) * decades - 1.0));  // 0.1 .. 10^5
    }
    StepCosts costs = g.costs();
    if (kind == 1)
      costs.min_factor = 0.0f;
    std::uniform_int_distribution<int> ux(0, g.width - 1);
    std::uniform_int_distribution<int> uy(0, g.height - 1);
    const GridCell s{ux(rng), uy(rng)};
    const GridCell t{ux(rng), uy(rng)};
    if (!g.passable(s.x, s.y) || !g.passable(t.x, t.y))
      continue;
    const double expected = dijkstra(g, s, t);
    const PlanResult r = planner->search(costs, s, t, path);
    SCOPED_TRACE(testing::Message() << "trial " << trial << " kind " << kind);
    if (std::isinf(expected)) {
      EXPECT_EQ(r.status, PlanStatus::kUnreachable);
      failures += r.status != PlanStatus::kUnreachable;
      continue;
    }
    ASSERT_EQ(r.status, PlanStatus::kFound);
    EXPECT_NEAR(r.cost, expected, 1e-9 * std::max(1.0, expected));
    failures += std::abs(r.cost - expected) > 1e-9 * std::max(1.0, expected);
    expect_legal_path(g, std::span<const GridCell>(path.data(), r.path_cells), s, t, r.cost);
    ++found;
  }
  EXPECT_EQ(failures, 0);
  EXPECT_GT(found, 1500);
}

TEST(GridAStar, KnownCostsByHand) {
  // 3x3 open grid, corner to corner: two diagonals.
  TestGrid g{3, 3, std::vector<float>(9, 1.0f)};
  auto planner = std::make_unique<Planner>();
  std::array<GridCell, 16> path{};
  PlanResult r = planner->search(g.costs(), {0, 0}, {2, 2}, path);
  ASSERT_EQ(r.status, PlanStatus::kFound);
  EXPECT_NEAR(r.cost, 2.0 * std::sqrt(2.0), 1e-12);
  EXPECT_EQ(r.path_cells, 3U);
  EXPECT_EQ(path[1], (GridCell{1, 1}));

  // Block the centre: no corner cutting past it, so 4 straight steps (cost 4), not 1+sqrt2+1.
  g.factors[4] = kBlocked;
  r = planner->search(g.costs(), {0, 0}, {2, 2}, path);
  ASSERT_EQ(r.status, PlanStatus::kFound);
  EXPECT_NEAR(r.cost, 4.0, 1e-12);
  EXPECT_EQ(r.path_cells, 5U);

  // Multipliers: entering an expensive middle row costs more than going around it.
  TestGrid m{3, 2, {1.0f, 5.0f, 1.0f, 1.0f, 1.0f, 1.0f}};
  r = planner->search(m.costs(), {0, 0}, {2, 0}, path);
  ASSERT_EQ(r.status, PlanStatus::kFound);
  EXPECT_NEAR(r.cost, 2.0 * std::sqrt(2.0), 1e-12);  // (0,0)->(1,1)->(2,0)
}

TEST(GridAStar, EdgeCases) {
  TestGrid g{5, 5, std::vector<float>(25, 1.0f)};
  auto planner = std::make_unique<Planner>();
  std::array<GridCell, 64> path{};

  PlanResult r = planner->search(g.costs(), {2, 2}, {2, 2}, path);
  ASSERT_EQ(r.status, PlanStatus::kFound);
  EXPECT_EQ(r.cost, 0.0);
  EXPECT_EQ(r.path_cells, 1U);
  EXPECT_EQ(path[0], (GridCell{2, 2}));

  r = planner->search(g.costs(), {-1, 0}, {2, 2}, path);
  EXPECT_EQ(r.status, PlanStatus::kOutOfBounds);
  r = planner->search(g.costs(), {0, 0}, {5, 0}, path);
  EXPECT_EQ(r.status, PlanStatus::kOutOfBounds);

  g.factors[0] = kBlocked;
  r = planner->search(g.costs(), {0, 0}, {4, 4}, path);
  EXPECT_EQ(r.status, PlanStatus::kStartBlocked);
  EXPECT_FALSE(r.found());
  r = planner->search(g.costs(), {4, 4}, {0, 0}, path);
  EXPECT_EQ(r.status, PlanStatus::kGoalBlocked);

  // A wall across column 2: unreachable after searching the left side (10 open cells).
  TestGrid w{5, 5, std::vector<float>(25, 1.0f)};
  for (int y = 0; y < 5; ++y)
    w.factors[static_cast<std::size_t>(y * 5 + 2)] = kBlocked;
  r = planner->search(w.costs(), {0, 0}, {4, 4}, path);
  EXPECT_EQ(r.status, PlanStatus::kUnreachable);
  EXPECT_EQ(r.expansions, 10U);

  // Too small a buffer: reported, with the cost still right; an empty span asks for cost only.
  std::array<GridCell, 2> tiny{};
  r = planner->search(g.costs(), {4, 0}, {4, 4}, tiny);
  EXPECT_EQ(r.status, PlanStatus::kPathTooLong);
  EXPECT_TRUE(r.found());
  EXPECT_NEAR(r.cost, 4.0, 1e-12);
  EXPECT_EQ(r.path_cells, 5U);
  r = planner->search(g.costs(), {4, 0}, {4, 4}, {});
  EXPECT_EQ(r.status, PlanStatus::kFound);
  EXPECT_NEAR(r.cost, 4.0, 1e-12);

  // A grid larger than the planner, or no factors at all.
  TestGrid big{41, 1, std::vector<float>(41, 1.0f)};
  EXPECT_EQ(planner->search(big.costs(), {0, 0}, {1, 0}, path).status, PlanStatus::kBadGrid);
  EXPECT_EQ(planner->search(StepCosts{}, {0, 0}, {1, 0}, path).status, PlanStatus::kBadGrid);
}

TEST(GridAStar, RepeatedSearchesDoNotSeeOldState) {
  // The generation stamp must make a second search independent of the first, including one
  // on a smaller grid that reuses the same cell indices with another meaning.
  std::mt19937 rng(7);
  auto planner = std::make_unique<Planner>();
  std::vector<GridCell> path(Planner::kCells);
  const TestGrid a = random_grid(rng, 40, 40, 0.2, true);
  const TestGrid b = random_grid(rng, 17, 23, 0.2, true);
  for (int i = 0; i < 20; ++i) {
    const TestGrid& g = (i % 2 == 0) ? a : b;
    GridCell s{0, 0};
    GridCell t{g.width - 1, g.height - 1};
    const double expected = dijkstra(g, s, t);
    const PlanResult r = planner->search(g.costs(), s, t, path);
    if (std::isinf(expected))
      EXPECT_FALSE(r.found());
    else
      EXPECT_NEAR(r.cost, expected, 1e-9 * expected);
  }
}

TEST(GridAStar, SearchAllocatesNothing) {
  ASSERT_TRUE(test::allocation_counting_active());
  std::mt19937 rng(3);
  auto planner = std::make_unique<GridAStar<201, 201>>();
  const TestGrid g = random_grid(rng, 201, 201, 0.25, true);
  std::vector<GridCell> path(GridAStar<201, 201>::kCells);
  const StepCosts costs = g.costs();
  int i = 0;
  std::uint32_t expansions = 0;
  const std::uint64_t allocations = test::allocations_in_steady_state(2, 20, [&] {
    const GridCell s{(i * 37) % 201, (i * 11) % 201};
    const GridCell t{200 - (i * 13) % 201, 200 - (i * 29) % 201};
    expansions += planner->search(costs, s, t, path).expansions;
    ++i;
  });
  EXPECT_EQ(allocations, 0U);
  EXPECT_GT(expansions, 1000U);  // the searches really ran
}

}  // namespace
}  // namespace traverse::planning::astar
