// SP1 obstacle labelling (paper section 3.1.1) on rendered simulator frames (sim/camera) at the
// sim camera resolutions, through the real matcher and reprojection and also from the renderer's
// true depth: 0.5 m rocks and a tree trunk 4 to 10 m ahead are OBSTACLE, flat ground and a gentle
// slope GROUND, tall grass is an obstacle to stereo. Each point is judged by the renderer's label
// of its pixel. The default thresholds of config/obstacles.toml are the ones under test.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "perception/obstacles/obstacle_config.hpp"
#include "perception/obstacles/obstacle_labeler.hpp"
#include "perception/stereo/reprojection.hpp"
#include "sim/world/world.hpp"
#include "tests/perception/obstacles/sim_scene.hpp"

namespace traverse::perception {
namespace {

using testing::DisparityError;
using testing::flat_world;
using testing::SimScene;
using testing::Source;

// Rocks 0.5 m high at 4, 7 and 10 m and a trunk at 6 m, spread across the view.
void add_objects(sim::World& w) {
  w.mutable_rocks().push_back(sim::Rock{4.0, -0.8, 0.3, 0.5});
  w.mutable_rocks().push_back(sim::Rock{7.0, 1.2, 0.3, 0.5});
  w.mutable_rocks().push_back(sim::Rock{10.0, -0.2, 0.3, 0.5});
  w.mutable_trees().push_back(sim::Tree{6.0, -3.0, 0.15, 1.5, 2.5, 5.0});
}

// A tall grass patch 0.8 m high, x from 5 to 8 m.
void add_tall_grass(sim::World& w) {
  const sim::GridGeometry& g = w.geometry();
  for (std::size_t r = 0; r < g.rows; ++r)
    for (std::size_t c = 0; c < g.cols; ++c) {
      const double x = g.x_min + g.cell * static_cast<double>(c);
      const double y = g.y_min + g.cell * static_cast<double>(r);
      if (x >= 5.0 && x <= 8.0 && std::abs(y) <= 4.0) {
        w.materials().at(c, r) = sim::Material::kTallGrass;
        w.vegetation_cm().at(c, r) = 80;
      }
    }
}

// Points of one class (by the renderer's label of their pixel) and how they were labelled.
struct ClassCount {
  int points = 0;
  int obstacle = 0;  // kObstacle
  int ground = 0;    // kGround or kShortObstacle (driven over)
  double obstacle_share() const { return points ? static_cast<double>(obstacle) / points : 0.0; }
  double ground_share() const { return points ? static_cast<double>(ground) / points : 0.0; }
};

struct SceneResult {
  ClassCount ground;       // short grass
  ClassCount near_ground;  // short grass within 10 m (the 4 to 10 m the objects are in)
  ClassCount tall_grass;   // above 0.3 m: its front, not the ground under it
  ClassCount rock[3];      // points above 0.1 m of each rock
  ClassCount trunk;        // trunk points above 0.1 m
  // The matcher's disparity error on short-grass pixels against the renderer's depth (pixels):
  // median absolute error, robust sigma (1.4826 x median absolute deviation), share beyond 1 px.
  double disparity_median_abs_px = 0.0;
  double disparity_sigma_px = 0.0;
  double disparity_outliers = 0.0;
};

// Labels the scene's points with `shipped` and counts them per true class. The camera model goes
// into the labeler's params here, as the SP1 node does at start-up.
SceneResult label(const SimScene& scene, Source source, const ObstacleParams& shipped, bool print,
                  const char* name) {
  ObstacleParams params = shipped;
  params.camera = scene.camera();
  params.mount = SimScene::mount();
  if (source == Source::kTrueDepth)
    params.disparity_sigma_px = 0.0;  // exact depth: no disparity error to allow for
  SceneResult r;
  const int w = scene.width(), h = scene.height();
  DisparityError error;
  const std::vector<VehiclePoint> points = scene.points(source, &error);
  r.disparity_median_abs_px = error.median_abs_px;
  r.disparity_sigma_px = error.sigma_px;
  r.disparity_outliers = error.outliers;
  ObstacleLabeler labeler(params, w, h);
  labeler.label(points);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const VehiclePoint& p = points[i];
    const sim::PixelLabel truth_label = scene.truth().label_at(p.u, p.v, w);
    // Height of the true surface point (the matcher's own z is noisy).
    Point3 true_p;
    scene.true_point(p.u, p.v, true_p);
    const double true_z = true_p.z;
    ClassCount* c = nullptr;
    if (truth_label == sim::PixelLabel::kShortGrass) {
      c = &r.ground;
      if (std::hypot(p.x, p.y) <= 10.0) {
        ++r.near_ground.points;
        r.near_ground.obstacle += labeler.labels()[i] == PointLabel::kObstacle;
      }
    } else if (truth_label == sim::PixelLabel::kTallGrass && true_z > 0.3) {
      c = &r.tall_grass;
    } else if (truth_label == sim::PixelLabel::kRock && true_z > 0.1) {
      const double range = std::hypot(true_p.x, true_p.y);  // which rock, by its true position
      c = &r.rock[range < 5.5 ? 0 : (range < 8.5 ? 1 : 2)];
    } else if (truth_label == sim::PixelLabel::kTrunk && true_z > 0.1 && true_z < 1.4) {
      c = &r.trunk;
    }
    if (c == nullptr)
      continue;
    ++c->points;
    const PointLabel l = labeler.labels()[i];
    c->obstacle += l == PointLabel::kObstacle;
    c->ground += l == PointLabel::kGround || l == PointLabel::kShortObstacle;
  }
  if (print && source == Source::kMatcher)
    std::printf(
        "%s %dx%d disparity error on ground: median |e| %.3f px, sigma %.3f px, %.1f %% "
        "beyond 1 px\n",
        name, w, h, r.disparity_median_abs_px, r.disparity_sigma_px, 100.0 * r.disparity_outliers);
  if (print) {
    std::printf(
        "%s %dx%d %s: ground %d pts %.1f %% ground %.2f %% obstacle (near %.2f %%); rocks 4/7/10 "
        "m obstacle "
        "%.0f/%.0f/%.0f %% of %d/%d/%d; trunk %.0f %% of %d; tall grass %.0f %% of %d\n",
        name, w, h, source == Source::kTrueDepth ? "true depth" : "matcher", r.ground.points,
        100.0 * r.ground.ground_share(), 100.0 * r.ground.obstacle_share(),
        100.0 * r.near_ground.obstacle_share(), 100.0 * r.rock[0].obstacle_share(),
        100.0 * r.rock[1].obstacle_share(), 100.0 * r.rock[2].obstacle_share(), r.rock[0].points,
        r.rock[1].points, r.rock[2].points, 100.0 * r.trunk.obstacle_share(), r.trunk.points,
        100.0 * r.tall_grass.obstacle_share(), r.tall_grass.points);
  }
  return r;
}

ObstacleParams shipped_params() {
  ObstacleConfig config;
  rcs::ConfigError error;
  EXPECT_TRUE(load_obstacle_config(TRAVERSE_SOURCE_DIR "/config/obstacles.toml", config, error))
      << error.to_string();
  return config.labeler;
}

struct Scenes {
  SceneResult objects, slope, grass;
};

Scenes run_scenes(int width, Source source, const ObstacleParams& params) {
  Scenes r;
  const int height = width * 3 / 4;
  auto world = flat_world();
  add_objects(*world);
  r.objects = label(SimScene(std::move(world), width, height), source, params, true, "objects");
  r.slope = label(SimScene(flat_world(0.15), width, height), source, params, true, "slope 0.15");
  auto grass = flat_world();
  add_tall_grass(*grass);
  r.grass = label(SimScene(std::move(grass), width, height), source, params, true, "tall grass");
  return r;
}

// Bounds from the measured shares (in the comments) with margin; the true-depth ones hold at
// every resolution, the matcher's ground noise grows as the resolution falls.
void expect_objects(const SceneResult& r, double rock_min, double trunk_min) {
  for (const ClassCount& rock : r.rock) {
    EXPECT_GT(rock.points, 20);
    EXPECT_GE(rock.obstacle_share(), rock_min);
  }
  EXPECT_GT(r.trunk.points, 50);
  EXPECT_GE(r.trunk.obstacle_share(), trunk_min);
}

// Measured (true depth, 512 / 256 / 128): ground and slope 100 % ground at all three; rocks at
// 4/7/10 m 99/99/94, 100/98/85, 99/90/86 % obstacle; trunk 97, 97, 95 %; tall grass 94, 96,
// 93 % obstacle.
TEST(ObstacleSim, TrueDepthEveryResolution) {
  const ObstacleParams params = shipped_params();
  for (int w : {512, 256, 128}) {
    SCOPED_TRACE(w);
    const Scenes s = run_scenes(w, Source::kTrueDepth, params);
    EXPECT_GE(s.objects.ground.ground_share(), 0.995);
    EXPECT_GE(s.slope.ground.ground_share(), 0.999);
    expect_objects(s.objects, 0.75, 0.85);
    EXPECT_GE(s.grass.tall_grass.obstacle_share(), 0.85);
  }
}

// Measured (matcher, 512 x 384): ground 97.1 %, slope 97.4 % ground; rocks 99/81/88 %; trunk
// 99 %; tall grass 90 %.
TEST(ObstacleSim, Matcher512) {
  const Scenes s = run_scenes(512, Source::kMatcher, shipped_params());
  EXPECT_GE(s.objects.ground.ground_share(), 0.94);
  EXPECT_GE(s.slope.ground.ground_share(), 0.94);
  expect_objects(s.objects, 0.7, 0.85);
  EXPECT_GE(s.grass.tall_grass.obstacle_share(), 0.8);
}

// Measured (matcher, 256 x 192): ground 90.9 %, slope 89.8 %; rocks 96/77/95 %; trunk 96 %; tall
// grass 96 %.
TEST(ObstacleSim, Matcher256) {
  const Scenes s = run_scenes(256, Source::kMatcher, shipped_params());
  EXPECT_GE(s.objects.ground.ground_share(), 0.86);
  EXPECT_GE(s.slope.ground.ground_share(), 0.85);
  expect_objects(s.objects, 0.65, 0.85);
  EXPECT_GE(s.grass.tall_grass.obstacle_share(), 0.85);
}

// 128 x 96 through the matcher: the near rock and tall grass are found, but ground noise is large
// (measured: ground 78 %, rocks 100/62/43 %, trunk 83 %, tall grass 91 %); the bounds only keep
// it from getting worse (docs/obstacles.md).
TEST(ObstacleSim, Matcher128) {
  const Scenes s = run_scenes(128, Source::kMatcher, shipped_params());
  EXPECT_GE(s.objects.ground.ground_share(), 0.72);
  EXPECT_GE(s.objects.rock[0].obstacle_share(), 0.9);
  EXPECT_GE(s.grass.tall_grass.obstacle_share(), 0.8);
}

// The old defaults (5 cm minimum run, no range term) let the ground reference creep up faces at
// 512 x 384: the 4 m rock was not an obstacle at all (measured 0 %), even from true depth.
TEST(ObstacleSim, OldDefaultsMissTheNearRock) {
  ObstacleParams old = shipped_params();
  old.min_run_m = 0.05;
  old.noise_sigmas = 0.0;  // a fixed 2 cm tolerance
  old.tolerance_per_m = 0.0;
  auto world = flat_world();
  add_objects(*world);
  const SceneResult r =
      label(SimScene(std::move(world), 512, 384), Source::kTrueDepth, old, true, "old defaults");
  EXPECT_LT(r.rock[0].obstacle_share(), 0.1);
}

// The shipped tolerance: 2 cm + 1 cm per metre of range, whatever the camera.
ObstacleParams range_model_params() {
  ObstacleParams p = shipped_params();
  p.disparity_sigma_px = 0.0;
  p.tolerance_per_m = 0.01;
  return p;
}

// The stereo noise model, which config/obstacles.toml leaves off (disparity_sigma_px = 0): 2.5
// sigma of the height error of a 0.2 px disparity error, through the camera's f B. It halves the
// ground noise but loses thin and low obstacles, and in closed loop the vehicle then ran into the
// fence_gap course's fence and the lime_path course's bushes (docs/obstacles.md).
ObstacleParams noise_model_params() {
  ObstacleParams p = shipped_params();
  p.disparity_sigma_px = 0.2;
  p.noise_sigmas = 2.5;
  p.tolerance_per_m = 0.0;
  return p;
}

// Ground false obstacles and obstacle detection, before (range term) and after (disparity-pixel
// error through f B) at the three sim resolutions, through the matcher.
struct Rates {
  double ground_false = 0.0;  // short-grass points labelled OBSTACLE, flat ground scene
  double slope_false = 0.0;   // the same on the 0.15 slope
  double rocks = 0.0;         // rock points (all three rocks) labelled OBSTACLE
  double trunk = 0.0;
};

Rates rates_of(const Scenes& s) {
  Rates r;
  r.ground_false = s.objects.ground.obstacle_share();
  r.slope_false = s.slope.ground.obstacle_share();
  int rock_points = 0, rock_obstacle = 0;
  for (const ClassCount& c : s.objects.rock) {
    rock_points += c.points;
    rock_obstacle += c.obstacle;
  }
  r.rocks = rock_points ? static_cast<double>(rock_obstacle) / rock_points : 0.0;
  r.trunk = s.objects.trunk.obstacle_share();
  return r;
}

// Measured (before -> after): ground false obstacles 21.6 -> 7.1 %, 9.1 -> 3.8 %, 2.9 -> 2.4 %
// (128 / 256 / 512); slope 22.0 -> 5.4, 10.2 -> 3.7, 2.6 -> 3.0 %; rocks detected 86.5 -> 57.5,
// 92.3 -> 84.9, 94.5 -> 93.3 %; trunk 82.8 -> 78.7, 95.9 -> 92.9, 98.5 -> 98.0 % (the table in
// docs/obstacles.md). The sigma printed with each scene is the matcher's measured disparity error
// on the ground, 0.16 to 0.22 px at every resolution: the noise is a fraction of a pixel, so the
// tolerance follows f B.
TEST(ObstacleSim, StereoNoiseModelAgainstTheRangeTerm) {
  struct Bound {
    int width;
    double before_false_above;  // the range term fails the bound ...
    double after_false_below;   // ... the noise model meets it
    double rocks_min;
    double trunk_min;
  };
  for (const Bound& b : {Bound{128, 0.15, 0.10, 0.5, 0.7}, Bound{256, 0.05, 0.05, 0.8, 0.9},
                         Bound{512, 0.0, 0.03, 0.9, 0.95}}) {
    const int w = b.width;
    SCOPED_TRACE(w);
    const Rates before = rates_of(run_scenes(w, Source::kMatcher, range_model_params()));
    const Scenes model = run_scenes(w, Source::kMatcher, noise_model_params());
    const Rates after = rates_of(model);
    std::printf(
        "noise model %dx%d: ground false obstacle %.2f %% -> %.2f %%, slope %.2f %% -> %.2f %%; "
        "rocks detected %.1f %% -> %.1f %%, trunk %.1f %% -> %.1f %%\n",
        w, w * 3 / 4, 100.0 * before.ground_false, 100.0 * after.ground_false,
        100.0 * before.slope_false, 100.0 * after.slope_false, 100.0 * before.rocks,
        100.0 * after.rocks, 100.0 * before.trunk, 100.0 * after.trunk);
    EXPECT_GT(before.ground_false, b.before_false_above);
    EXPECT_GT(before.slope_false, b.before_false_above);
    EXPECT_LT(after.ground_false, b.after_false_below);
    EXPECT_LT(after.slope_false, b.after_false_below);
    EXPECT_GE(after.rocks, b.rocks_min);
    EXPECT_GE(after.trunk, b.trunk_min);
    // Its tolerance disparity_sigma_px covers the matcher's measured noise.
    EXPECT_GT(model.objects.disparity_sigma_px, 0.1);
    EXPECT_LE(model.objects.disparity_sigma_px, noise_model_params().disparity_sigma_px * 1.2);
  }
}

}  // namespace
}  // namespace traverse::perception
