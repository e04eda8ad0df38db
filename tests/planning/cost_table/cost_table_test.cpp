// The cost table: exact multipliers for every kind of cell value, cells next to blocked ones
// raised (by hand, and a plan that takes the gap the vehicle fits), the heading bias cell by cell
// (worked by hand below), its effect on a plan with two equal routes, and zero allocations.
#include "planning/cost_table/cost_table.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <numbers>
#include <vector>

#include "planning/astar/grid_astar.hpp"
#include "tests/support/alloc_guard.hpp"

namespace traverse::planning::cost_table {
namespace {

using astar::kBlocked;

// Binary fractions throughout, so every expected multiplier is exact in float.
CostTableConfig test_config() {
  CostTableConfig c;
  c.cost_scale = 50.0;
  c.unknown_cost = 100;
  c.bias_radius_cells = 2;
  c.ahead_half_angle_deg = 30.0;
  c.ahead_scale = 0.5;
  c.behind_half_angle_deg = 60.0;
  c.behind_scale = 2.0;
  return c;
}

TEST(CostTable, LookupOfEveryKindOfValue) {
  const CostTable t(test_config());
  EXPECT_EQ(t.multiplier(0), 1.0f);
  EXPECT_EQ(t.multiplier(25), 1.5f);
  EXPECT_EQ(t.multiplier(100), 3.0f);
  EXPECT_EQ(t.multiplier(250), 6.0f);
  EXPECT_EQ(t.multiplier(mapping::kCostUnknown), 3.0f);  // planned as cost 100
  EXPECT_EQ(t.multiplier(mapping::kCostLethal), kBlocked);
  for (int v = 251; v <= 253; ++v)
    EXPECT_EQ(t.multiplier(static_cast<mapping::Cost>(v)), kBlocked) << v;
  EXPECT_EQ(t.min_factor(), 0.5f);  // cost 0 inside the ahead cone

  CostTableConfig no_bias = test_config();
  no_bias.ahead_scale = 1.0;
  EXPECT_EQ(CostTable(no_bias).min_factor(), 1.0f);
}

TEST(CostTable, CostsFromTheBlockedThresholdUpAreBlocked) {
  CostTableConfig c = test_config();
  c.blocked_cost = 240;
  const CostTable t(c);
  EXPECT_EQ(t.multiplier(239), static_cast<float>(1.0 + 239 / 50.0));
  EXPECT_EQ(t.multiplier(240), kBlocked);
  EXPECT_EQ(t.multiplier(250), kBlocked);
  EXPECT_EQ(t.multiplier(mapping::kCostUnknown), 3.0f);  // unknown stays plannable
}

TEST(CostTable, EscapeFactorIsTheDearestTraversableStepEvenWhenThatIsBlocked) {
  CostTableConfig c;
  c.blocked_cost = 200;  // the shipped planner.toml: 250 itself is blocked
  const CostTable t(c);
  EXPECT_EQ(t.multiplier(mapping::kCostMaxTraversable), kBlocked);
  EXPECT_FLOAT_EQ(t.escape_factor(), 1.0f + 250.0f / 50.0f);
  EXPECT_FLOAT_EQ(CostTable(CostTableConfig{}).escape_factor(),
                  CostTable(CostTableConfig{}).multiplier(mapping::kCostMaxTraversable));
}

TEST(CostTable, BuildWithoutBias) {
  const CostTable t(test_config());
  const std::array<mapping::Cost, 6> cells = {0, 25, 250, 254, 255, 100};
  const mapping::CostGridView grid{cells.data(), 3, 2};
  std::array<float, 6> out{};
  ASSERT_EQ(t.build(grid, out), BuildStatus::kOk);
  const std::array<float, 6> expected = {1.0f, 1.5f, 6.0f, 3.0f, kBlocked, 3.0f};
  EXPECT_EQ(out, expected);

  std::array<float, 5> small{};
  EXPECT_EQ(t.build(grid, small), BuildStatus::kOutputTooSmall);
  EXPECT_EQ(t.build(mapping::CostGridView{}, out), BuildStatus::kBadGrid);
}

// Every passable neighbour of the lethal cell (8-neighbourhood) is planned at least as cost 150
// (4x); dearer cells keep their own; the raise does not spread from raised cells.
TEST(CostTable, CellsNextToBlockedOnesAreRaised) {
  CostTableConfig c = test_config();
  c.near_blocked_cost = 150;
  const CostTable t(c);
  // 4 x 3, lethal at (1, 1); 250 (6x) at (2, 0); unknown (3x) at (0, 2).
  const std::array<mapping::Cost, 12> cells = {0,   0,   250, 0,  //
                                               0,   255, 0,   0,  //
                                               254, 0,   25,  0};
  const mapping::CostGridView grid{cells.data(), 4, 3};
  std::array<float, 12> out{};
  ASSERT_EQ(t.build(grid, out), BuildStatus::kOk);
  const std::array<float, 12> expected = {4.0f, 4.0f,     6.0f, 1.0f,  //
                                          4.0f, kBlocked, 4.0f, 1.0f,  //
                                          4.0f, 4.0f,     4.0f, 1.0f};
  EXPECT_EQ(out, expected);
  c.near_blocked_cost = 0;  // off: the plain lookup
  ASSERT_EQ(CostTable(c).build(grid, out), BuildStatus::kOk);
  EXPECT_EQ(out[0], 1.0f);
  EXPECT_EQ(out[8], 3.0f);
}

// A wall with a one-cell gap on the straight line and a three-cell gap a little way off: with the
// raise the plan takes the wide gap, through its middle cell.
TEST(CostTable, PlansPreferAGapTheVehicleFits) {
  constexpr int kW = 21;
  constexpr int kH = 21;
  std::array<mapping::Cost, kW * kH> cells{};
  for (int y = 0; y < kH; ++y) {
    const bool gap = y == 10 || (y >= 13 && y <= 15);
    if (!gap)
      cells[static_cast<std::size_t>(y * kW + 10)] = mapping::kCostLethal;
  }
  const mapping::CostGridView grid{cells.data(), kW, kH};
  std::vector<float> factors(kW * kH);
  auto planner = std::make_unique<astar::GridAStar<kW, kH>>();
  std::vector<astar::GridCell> path(kW * kH);
  for (const int near_blocked : {0, 150}) {
    CostTableConfig c = test_config();
    c.bias_radius_cells = 0;
    c.near_blocked_cost = static_cast<mapping::Cost>(near_blocked);
    const CostTable t(c);
    ASSERT_EQ(t.build(grid, factors), BuildStatus::kOk);
    const astar::PlanResult r =
        planner->search({factors.data(), kW, kH, t.min_factor()}, {4, 10}, {16, 10}, path);
    ASSERT_EQ(r.status, astar::PlanStatus::kFound);
    int crossing = -1;
    for (std::size_t i = 0; i < r.path_cells; ++i) {
      if (path[i].x == 10)
        crossing = path[i].y;
    }
    EXPECT_EQ(crossing, near_blocked == 0 ? 10 : 14) << near_blocked;
  }
}

TEST(CostTable, HeadingBiasCellByCell) {
  const CostTable t(test_config());
  // 5x5, every cell cost 25 (x1.5) except one lethal cell; vehicle in the centre facing east.
  std::array<mapping::Cost, 25> cells{};
  cells.fill(25);
  cells[2 * 5 + 4] = mapping::kCostLethal;  // (4,2): straight ahead, stays blocked
  const mapping::CostGridView grid{cells.data(), 5, 5};
  std::array<float, 25> out{};
  ASSERT_EQ(t.build(grid, VehicleCell{2, 2, 0.0}, out), BuildStatus::kOk);
  // Window: distance <= 2 cells. Ahead: within 30 deg of east (cos >= 0.866): (3,2) and, at
  // distance 2, (4,2). (4,3) is at 26.6 deg but sqrt(5) away, outside. Behind: within 60 deg of
  // west (cos <= -0.5): (1,2), (0,2), (1,1) and (1,3) at 135 deg. (3,3) at 45 deg: neither.
  const float a = 0.75f;  // 1.5 * 0.5
  const float b = 3.0f;   // 1.5 * 2
  const float n = 1.5f;
  // Row 0 is y = 0 (south); rows listed from y = 0 up.
  const std::array<float, 25> expected = {
      n, n, n, n, n,         // y = 0: (0,0)..(4,0); (1,0) at distance sqrt(5), outside
      n, b, n, n, n,         // y = 1: (1,1) behind; (2,1) at 90 deg; (3,1) at 45 deg
      b, b, n, a, kBlocked,  // y = 2: the vehicle's own cell (2,2) is unchanged
      n, b, n, n, n,         // y = 3
      n, n, n, n, n,         // y = 4: (2,4) at 90 deg
  };
  for (int i = 0; i < 25; ++i)
    EXPECT_EQ(out[static_cast<std::size_t>(i)], expected[static_cast<std::size_t>(i)])
        << "cell (" << i % 5 << "," << i / 5 << ")";

  // Facing north: the bias turns with the heading.
  ASSERT_EQ(t.build(grid, VehicleCell{2, 2, std::numbers::pi / 2}, out), BuildStatus::kOk);
  EXPECT_EQ(out[3 * 5 + 2], a);  // (2,3) ahead
  EXPECT_EQ(out[4 * 5 + 2], a);  // (2,4) ahead
  EXPECT_EQ(out[1 * 5 + 2], b);  // (2,1) behind
  EXPECT_EQ(out[2 * 5 + 3], n);  // (3,2) to the side
}

TEST(CostTable, WindowClippedAtTheEdges) {
  const CostTable t(test_config());
  std::array<mapping::Cost, 9> cells{};
  cells.fill(0);
  const mapping::CostGridView grid{cells.data(), 3, 3};
  std::array<float, 9> out{};
  // In the corner facing west: everything to the east is behind it.
  ASSERT_EQ(t.build(grid, VehicleCell{0, 0, std::numbers::pi}, out), BuildStatus::kOk);
  EXPECT_EQ(out[1], 2.0f);          // (1,0)
  EXPECT_EQ(out[2], 2.0f);          // (2,0)
  EXPECT_EQ(out[1 * 3 + 1], 2.0f);  // (1,1), 135 deg off the heading
  EXPECT_EQ(out[1 * 3 + 0], 1.0f);  // (0,1) to the side
  // Outside the grid to the west, facing east: the nearest cells ahead are still lowered.
  ASSERT_EQ(t.build(grid, VehicleCell{-1, 1, 0.0}, out), BuildStatus::kOk);
  EXPECT_EQ(out[1 * 3 + 0], 0.5f);  // (0,1), 1 ahead
  EXPECT_EQ(out[1 * 3 + 1], 0.5f);  // (1,1), 2 ahead
  EXPECT_EQ(out[1 * 3 + 2], 1.0f);  // (2,1), 3 away: outside the window
  // Far away: nothing changes.
  ASSERT_EQ(t.build(grid, VehicleCell{50, 50, 0.0}, out), BuildStatus::kOk);
  for (float f : out)
    EXPECT_EQ(f, 1.0f);
}

// Two mirror-image routes around a wall cost the same; the bias picks the one the vehicle is
// already turning into, and keeps it when the heading says so.
TEST(CostTable, BiasKeepsThePlanOnTheCurrentSide) {
  CostTableConfig c = test_config();
  c.bias_radius_cells = 4;
  c.ahead_scale = 0.8;
  c.behind_scale = 1.5;
  const CostTable t(c);
  constexpr int kW = 21;
  constexpr int kH = 21;
  std::array<mapping::Cost, kW * kH> cells{};
  for (int y = 6; y <= 14; ++y)
    cells[static_cast<std::size_t>(y * kW + 10)] = mapping::kCostLethal;
  const mapping::CostGridView grid{cells.data(), kW, kH};
  std::vector<float> factors(kW * kH);
  auto planner = std::make_unique<astar::GridAStar<kW, kH>>();
  std::vector<astar::GridCell> path(kW * kH);
  for (const double heading_deg : {30.0, -30.0}) {
    ASSERT_EQ(t.build(grid, VehicleCell{4, 10, heading_deg * std::numbers::pi / 180.0}, factors),
              BuildStatus::kOk);
    const astar::PlanResult r =
        planner->search({factors.data(), kW, kH, t.min_factor()}, {4, 10}, {16, 10}, path);
    ASSERT_EQ(r.status, astar::PlanStatus::kFound);
    int side = 0;
    for (std::size_t i = 0; i < r.path_cells; ++i) {
      if (path[i].x == 10)
        side = path[i].y > 10 ? 1 : -1;
    }
    EXPECT_EQ(side, heading_deg > 0 ? 1 : -1) << "heading " << heading_deg;
  }
}

TEST(CostTable, BuildAllocatesNothing) {
  CostTableConfig c = test_config();
  c.near_blocked_cost = 150;  // the raise's pass too
  const CostTable t(c);
  auto cells = std::make_unique<std::array<mapping::Cost, 201 * 201>>();
  for (std::size_t i = 0; i < cells->size(); ++i)
    (*cells)[i] = static_cast<mapping::Cost>(i % 256);
  const mapping::CostGridView grid{cells->data(), 201, 201};
  auto out = std::make_unique<std::array<float, 201 * 201>>();
  double heading = 0.0;
  const std::uint64_t allocations = test::allocations_in_steady_state(2, 50, [&] {
    heading += 0.1;
    (void)t.build(grid, VehicleCell{100, 100, heading}, *out);
  });
  EXPECT_EQ(allocations, 0U);
  EXPECT_EQ((*out)[0], 1.0f);
}

}  // namespace
}  // namespace traverse::planning::cost_table
