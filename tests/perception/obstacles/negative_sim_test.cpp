// Negative obstacles on rendered simulator frames (paper section 3.1.1), through the real matcher,
// labeler, negative-obstacle detector, cost cells and WM1's fusion at the closed loop's 256 x 192:
// driving at the ditch course's ditch (2.5 m wide, 0.8 m deep) maps it blocked before the edge,
// and bushes cast shadows, not holes. The thresholds are config/obstacles.toml's and
// config/mapping.toml's, with what each test changes set as named.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "firmware_like/msg/map_messages.hpp"
#include "firmware_like/msg/pose_messages.hpp"
#include "mapping/cells/fusion_config.hpp"
#include "mapping/cells/map_update.hpp"
#include "mapping/world_model/batch_insert.hpp"
#include "perception/obstacles/cost_cells.hpp"
#include "perception/obstacles/negative_obstacles.hpp"
#include "perception/obstacles/obstacle_config.hpp"
#include "perception/obstacles/obstacle_labeler.hpp"
#include "sim/world/world_builder.hpp"
#include "sim/world/world_spec.hpp"
#include "tests/perception/obstacles/sim_scene.hpp"

namespace traverse::perception {
namespace {

using testing::SimScene;
using testing::Source;

constexpr double kHalfWidth = 1.25;  // of the ditch

ObstacleConfig shipped_config() {
  ObstacleConfig config;
  rcs::ConfigError error;
  EXPECT_TRUE(load_obstacle_config(TRAVERSE_SOURCE_DIR "/config/obstacles.toml", config, error))
      << error.to_string();
  return config;
}

// 40 x 40 m of short grass with the course's roughness and no hills, x from -10 m (stereo sees
// 20 m at most).
sim::WorldSpec grass_spec(std::uint32_t seed) {
  sim::WorldSpec spec;
  spec.x_min = -10.0;
  spec.y_min = -20.0;
  spec.width = 40.0;
  spec.depth = 40.0;
  spec.cell = 0.1;
  spec.seed = seed;
  spec.hill_amplitude_m = 0.0;
  return spec;
}

std::unique_ptr<sim::World> build(const sim::WorldSpec& spec) {
  auto world = std::make_unique<sim::World>();
  sim::build_world(spec, *world);
  return world;
}

// The ditch across the view, its near edge at x = 0.
std::unique_ptr<sim::World> ditch_world() {
  sim::WorldSpec spec = grass_spec(16);
  sim::Feature ditch;
  ditch.kind = sim::FeatureKind::kDitch;
  ditch.x0 = kHalfWidth;
  ditch.y0 = -20.0;
  ditch.x1 = kHalfWidth;
  ditch.y1 = 20.0;
  ditch.width = 2.0 * kHalfWidth;
  ditch.depth = 0.8;
  spec.features.push_back(ditch);
  return build(spec);
}

// 60 bushes 2 to 12 m ahead, within 8 m of the middle.
std::unique_ptr<sim::World> bush_world(std::uint32_t seed) {
  sim::WorldSpec spec = grass_spec(seed);
  sim::Feature bushes;
  bushes.kind = sim::FeatureKind::kScatter;
  bushes.object = sim::ObjectKind::kBush;
  bushes.count = 60;
  bushes.x0 = 2.0;
  bushes.y0 = -8.0;
  bushes.x1 = 12.0;
  bushes.y1 = 8.0;
  spec.features.push_back(bushes);
  return build(spec);
}

// One frame through SP1 as the node runs it: matcher points, labels, negative obstacles.
struct Sp1Frame {
  std::vector<VehiclePoint> points;
  std::unique_ptr<ObstacleLabeler> labeler;
  std::unique_ptr<NegativeObstacleDetector> detector;
};

Sp1Frame see(const SimScene& scene, const ObstacleConfig& config) {
  Sp1Frame f;
  f.points = scene.points(Source::kMatcher);
  ObstacleParams lp = config.labeler;
  lp.camera = scene.camera();
  lp.mount = SimScene::mount();
  f.labeler = std::make_unique<ObstacleLabeler>(lp, scene.width(), scene.height());
  f.labeler->label(f.points);
  f.detector = std::make_unique<NegativeObstacleDetector>(config.negative);
  f.detector->detect(f.points, f.labeler->labels());
  return f;
}

mapping::cells::FusionParams shipped_fusion() {
  mapping::cells::FusionParams params;
  rcs::ConfigError error;
  EXPECT_TRUE(
      mapping::cells::load_fusion_config(TRAVERSE_SOURCE_DIR "/config/mapping.toml", params, error))
      << error.to_string();
  return params;
}

// The vehicle drives straight at the ditch (near edge at x = 0) from `from` to `to` metres before
// it, one frame every `step` metres (0.13: 1.3 m/s at 10 Hz), each frame's stereo and negative
// batches going into a WM1 grid (0.2 m, inserted and fused as the WM1 node does). Returns the grid.
std::unique_ptr<mapping::cells::CellGrid<200>> approach(const ObstacleConfig& config, double from,
                                                        double to, double step) {
  const mapping::cells::FusionParams fusion = shipped_fusion();
  auto grid = std::make_unique<mapping::cells::CellGrid<200>>(0.2, -from, 0.0);
  const auto identity = [](mapping::Point2d p) { return p; };
  SimScene scene(ditch_world(), 256, 192, sim::VehiclePose{-from, 0.0});
  for (double d = from; d >= to - 1e-9; d -= step) {
    scene.move_to(sim::VehiclePose{-d, 0.0});
    const Sp1Frame f = see(scene, config);
    ObstacleCostMapper mapper(config.cells);
    msg::LocalPose pose{};
    pose.x_m = -d;
    auto stereo = std::make_unique<msg::CostCellBatch>();
    auto negative = std::make_unique<msg::CostCellBatch>();
    mapper.build(f.points, f.labeler->labels(), pose, 0, *stereo, f.detector.get());
    mapper.build_negative(*f.detector, pose, 0, *negative);
    grid->scroll_to(-d, 0.0);
    mapping::CellRect touched;
    for (const msg::CostCellBatch* b : {stereo.get(), negative.get()}) {
      const mapping::wm::BatchStats st =
          mapping::wm::insert_batch<200>(*grid, *b, identity, 128, fusion);
      mapping::wm::merge_rect(touched, st.touched);
    }
    mapping::wm::fuse_changed(*grid, touched, fusion);
  }
  return grid;
}

int bush_borders(const ObstacleConfig& config, std::uint32_t seed) {
  const SimScene scene(bush_world(seed), 256, 192);
  return static_cast<int>(see(scene, config).detector->borders().size());
}

// Mean fused cost of the cells x0..x1, |y| < 1 m (unknown counts as 0).
double ditch_mean(const mapping::cells::CellGrid<200>& grid, double x0, double x1) {
  double sum = 0.0;
  int n = 0;
  for (double y = -0.9; y < 1.0; y += 0.2)
    for (double x = x0 + 0.1; x < x1; x += 0.2) {
      const mapping::cells::MapCell* c = grid.cell_at(x, y);
      sum += c && c->fused <= 250 ? c->fused : 0;
      ++n;
    }
  return sum / n;
}

// The ditch options of session 7 (docs/obstacles.md), whatever config/obstacles.toml ships: the
// window from 1.5 m, the hole filled 2.5 m behind its edge, the shadow check, stereo's ground left
// out there; the strips along x only.
ObstacleConfig ditch_options() {
  ObstacleConfig config = shipped_config();
  config.negative.min_x_m = 1.5;
  config.negative.fill_m = 2.5;
  config.negative.shadow_height_m = 0.3;
  config.cells.holes_override_stereo = true;
  config.negative.lateral = false;
  return config;
}

// As shipped (fill_low and the lateral scan, no fill_m): the ditch's cells are blocked from the
// edge to the bottom seen (measured: they average 250 in the fused map, the flat ground in the 2 m
// before the edge 26). With the edge alone 91: the bottom stereo sees over the edge stays free
// ground that the planner routes along. The price among bushes (3 scenes): 155 border cells
// against 11 with the edge alone (48 and 5 along x only): stereo's low mismatches beside bushes.
TEST(NegativeSim, DrivingAtTheDitchMapsItBlockedBeforeTheEdge) {
  ObstacleConfig edge_only = shipped_config();
  edge_only.negative.fill_low = false;
  ObstacleConfig filled = shipped_config();
  filled.negative.fill_low = true;
  const auto line = approach(edge_only, 8.0, 1.5, 0.13);  // 1.3 m/s at 10 Hz
  const auto band = approach(filled, 8.0, 1.5, 0.13);
  std::printf("ditch cells filled to the low ground %.0f (edge only %.0f); ground before %.0f\n",
              ditch_mean(*band, 0.0, 2.0), ditch_mean(*line, 0.0, 2.0),
              ditch_mean(*band, -2.0, 0.0));
  EXPECT_LT(ditch_mean(*line, 0.0, 2.0), 150.0);
  EXPECT_GE(ditch_mean(*band, 0.0, 2.0), 210.0);
  EXPECT_LT(ditch_mean(*band, -2.0, 0.0), 150.0);
  int bushes_line = 0, bushes_band = 0;
  for (std::uint32_t seed : {1u, 2u, 3u}) {
    bushes_line += bush_borders(edge_only, seed);
    bushes_band += bush_borders(filled, seed);
  }
  std::printf("borders among bushes: %d filled to the low ground, %d edge only\n", bushes_band,
              bushes_line);
  EXPECT_LT(bushes_band, 250);
}

// Measured (bush scenes 1, 2, 3): 32 / 179 / 17 borders without the shadow check, 0 / 73 / 0
// with it (shadow_height_m 0.3). Low "ground" past a bush is stereo's mismatch on its leaves.
// At the sensitive thresholds it was measured with (0.15 m drops, 0.5 m holes), so that there
// are borders to remove; the shipped 0.3 m and 1.0 m leave 104 without the check, 69 with it.
TEST(NegativeSim, BushesCastShadowsNotHoles) {
  ObstacleConfig config = ditch_options();
  config.negative.depth_m = 0.15;
  config.negative.min_hole_m = 0.5;
  int with = 0, without = 0;
  for (std::uint32_t seed : {1u, 2u, 3u}) {
    config.negative.shadow_height_m = 0.3;
    with += bush_borders(config, seed);
    config.negative.shadow_height_m = 0.0;
    without += bush_borders(config, seed);
  }
  std::printf("borders among bushes: %d with the shadow check, %d without\n", with, without);
  EXPECT_GT(without, 150);
  EXPECT_LT(with, 100);
  EXPECT_LT(with * 2, without);
}

}  // namespace
}  // namespace traverse::perception
