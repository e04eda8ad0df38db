// Stereo noise that does not become obstacles (issue 31, item 3; paper section 3.1.1): rendered
// simulator frames of flat short grass (exact truth: every cell is ground) through a matcher, the
// reprojection, the obstacle labeller and the 0.2 m cost cells with config/obstacles.toml's
// parameters, as the SP1 node runs them. Counts the cells the planner would block (cost >= 200,
// planner.toml's blocked_cost) and the cells with any obstacle point, for the block matcher and
// the semi-global one, with the labeller's disparity-space tolerance off (as shipped) and at
// disparity_sigma_px = 0.1 and 0.2. The same pipeline on the objects scene (0.5 m rocks at 4, 7,
// 10 m, a 0.3 m trunk at 6 m) shows what the tolerance costs: with the semi-global matcher the
// near rock and the trunk must block a cell within 0.3 m of their edge at every setting, and the
// tolerance may take at most one of the obstacles found without it. Host-only (the simulator
// renders the frames).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "perception/obstacles/cost_cells.hpp"
#include "perception/obstacles/obstacle_config.hpp"
#include "perception/obstacles/obstacle_labeler.hpp"
#include "sim/world/world.hpp"
#include "tests/perception/obstacles/sim_scene.hpp"

namespace traverse::perception {
namespace {

using testing::flat_world;
using testing::SimScene;
using testing::Source;

constexpr int kBlockedCost = 200;  // planner.toml blocked_cost

ObstacleConfig shipped() {
  ObstacleConfig config;
  rcs::ConfigError error;
  EXPECT_TRUE(load_obstacle_config(TRAVERSE_SOURCE_DIR "/config/obstacles.toml", config, error))
      << error.to_string();
  return config;
}

MatcherParams matcher_for(MatcherMethod method, int width) {
  MatcherParams p;  // the block matcher as SimScene runs it: 32 / 64 disparities, window 7 / 9
  p.method = method;
  p.num_disparities = width >= 512 ? 64 : 32;
  p.window_size = width >= 512 ? 9 : 7;
  if (method == MatcherMethod::kSemiGlobal)
    p.subpixel = SubpixelFit::kParabola;
  return p;
}

// The cost cells of one frame, the vehicle at the local origin facing +x (cells in the vehicle
// frame).
std::vector<msg::CostCell> cells_of(const SimScene& scene, const MatcherParams& matcher,
                                    double sigma_px) {
  ObstacleConfig config = shipped();
  config.labeler.camera = scene.camera();
  config.labeler.mount = SimScene::mount();
  config.labeler.disparity_sigma_px = sigma_px;
  const std::vector<VehiclePoint> points = scene.points(Source::kMatcher, nullptr, &matcher);
  ObstacleLabeler labeler(config.labeler, scene.width(), scene.height());
  labeler.label(points);
  // One batch holds 2048 cells: the window is binned in 4 m bands so that none is dropped.
  std::vector<msg::CostCell> all;
  msg::LocalPose pose;
  pose.valid = 1;
  for (double x0 = config.cells.min_x_m; x0 < config.cells.max_x_m; x0 += 4.0) {
    CostCellParams band = config.cells;
    band.min_x_m = x0;
    band.max_x_m = std::min(x0 + 4.0, config.cells.max_x_m);
    ObstacleCostMapper mapper(band);
    auto batch = std::make_unique<msg::CostCellBatch>();
    mapper.build(points, labeler.labels(), pose, 0, *batch);
    EXPECT_EQ(batch->dropped, 0u);
    all.insert(all.end(), batch->cells, batch->cells + batch->count);
  }
  return all;
}

struct FlatResult {
  int cells = 0;
  int blocked = 0;  // cost >= kBlockedCost
  int any = 0;      // cost > 0
  double blocked_pct() const { return cells ? 100.0 * blocked / cells : 0.0; }
  double any_pct() const { return cells ? 100.0 * any / cells : 0.0; }
};

// Flat ground seen from three places in the world (the grass texture differs).
FlatResult flat(int width, MatcherMethod method, double sigma_px) {
  FlatResult r;
  SimScene scene(flat_world(), width, width * 3 / 4);
  const sim::VehiclePose poses[] = {{0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
                                    {20.0, 5.0, 0.0, 0.0, 0.0, 0.0},
                                    {35.0, -12.0, 0.0, 0.0, 0.0, 0.0}};
  for (const sim::VehiclePose& pose : poses) {
    scene.move_to(pose);
    for (const msg::CostCell& c : cells_of(scene, matcher_for(method, width), sigma_px)) {
      ++r.cells;
      r.blocked += c.cost >= kBlockedCost;
      r.any += c.cost > 0;
    }
  }
  return r;
}

// Which of the objects scene's four obstacles block a cell within 0.3 m of their edge.
struct Found {
  bool rock[3] = {};
  bool trunk = false;
  int all() const { return rock[0] + rock[1] + rock[2] + trunk; }
};

Found objects(int width, MatcherMethod method, double sigma_px) {
  auto world = flat_world();
  const sim::Rock rocks[3] = {{4.0, -0.8, 0.3, 0.5}, {7.0, 1.2, 0.3, 0.5}, {10.0, -0.2, 0.3, 0.5}};
  const sim::Tree trunk{6.0, -3.0, 0.15, 1.5, 2.5, 5.0};
  for (const sim::Rock& rock : rocks)
    world->mutable_rocks().push_back(rock);
  world->mutable_trees().push_back(trunk);
  const SimScene scene(std::move(world), width, width * 3 / 4);
  const std::vector<msg::CostCell> cells = cells_of(scene, matcher_for(method, width), sigma_px);
  Found f;
  auto blocks_near = [&](double x, double y, double radius) {
    for (const msg::CostCell& c : cells) {
      if (c.cost >= kBlockedCost && std::hypot(c.x_m - x, c.y_m - y) <= radius + 0.3)
        return true;
    }
    return false;
  };
  for (int k = 0; k < 3; ++k)
    f.rock[k] = blocks_near(rocks[k].x, rocks[k].y, rocks[k].radius);
  f.trunk = blocks_near(trunk.x, trunk.y, trunk.trunk_radius);
  return f;
}

const char* name(MatcherMethod m) {
  return m == MatcherMethod::kSemiGlobal ? "sgm" : "block";
}

// Measured (docs/stereo.md has the table): blocked flat-ground cells 0.23 / 0.00 % (block, 256 /
// 512, tolerance off), 0.05 / 0.00 % (semi-global); cells with any obstacle point 37 / 4.5 % and
// 51 / 9.8 %, with the tolerance at 0.1 px 17 / 1.6 % and 26 / 4.8 %, at 0.2 px 6.6 / 0.6 % and
// 10.9 / 2.1 %. The semi-global matcher blocks the
// near rock and the trunk at both sizes, with and without the tolerance; it misses the rock at 7 m
// at both sizes and the one at 10 m at 512 x 384, and at 256 x 192 the tolerance takes the 10 m
// one (the block matcher blocks all four but for the 7 m rock at 512 x 384 with the tolerance).
TEST(FlatGround, SemiGlobalMatcherBlocksUnderOnePercentOfFlatGroundCells) {
  for (int width : {256, 512}) {
    for (MatcherMethod method : {MatcherMethod::kBlock, MatcherMethod::kSemiGlobal}) {
      constexpr double kSigmas[] = {0.0, 0.1, 0.2};
      Found found[3];
      for (int with_sigma = 0; with_sigma < 3; ++with_sigma) {
        const double sigma = kSigmas[with_sigma];
        const FlatResult r = flat(width, method, sigma);
        const Found f = objects(width, method, sigma);
        found[with_sigma] = f;
        std::printf(
            "%dx%d %-5s sigma %.1f px: flat ground %d cells, %.2f %% blocked (cost >= 200), "
            "%.2f %% with obstacle points; blocked: rocks at 4/7/10 m %d/%d/%d, trunk %d\n",
            width, width * 3 / 4, name(method), sigma, r.cells, r.blocked_pct(), r.any_pct(),
            f.rock[0], f.rock[1], f.rock[2], f.trunk);
        EXPECT_GT(r.cells, 1000);
        if (method == MatcherMethod::kSemiGlobal) {
          EXPECT_LT(r.blocked_pct(), 1.0) << width << " sigma " << sigma;
          EXPECT_TRUE(f.rock[0] && f.trunk) << width << " sigma " << sigma;
        }
      }
      if (method == MatcherMethod::kSemiGlobal) {
        // What the tolerance costs: at 256 x 192 the rock at 10 m (at 0.1 px already), no more.
        EXPECT_GE(found[1].all(), found[0].all() - 1) << width;
        EXPECT_GE(found[2].all(), found[0].all() - 1) << width;
      }
    }
  }
}

}  // namespace
}  // namespace traverse::perception
