// SP1 obstacle labelling (paper section 3.1.1) on rendered simulator frames (sim/camera) at the
// sim camera resolutions, through the real matcher and reprojection and also from the renderer's
// true depth: 0.5 m rocks and a tree trunk 4 to 10 m ahead are OBSTACLE, flat ground and a gentle
// slope GROUND, tall grass is an obstacle to stereo. Each point is judged by the renderer's label
// of its pixel. The default thresholds of config/obstacles.toml are the ones under test.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "drivers/camera/frame.hpp"
#include "perception/obstacles/obstacle_config.hpp"
#include "perception/obstacles/obstacle_labeler.hpp"
#include "perception/stereo/disparity_matcher.hpp"
#include "perception/stereo/reprojection.hpp"
#include "sim/camera/camera_rig.hpp"
#include "sim/camera/stereo_renderer.hpp"
#include "sim/world/world.hpp"

namespace traverse::perception {
namespace {

constexpr double kPitch = 12.0 * std::numbers::pi / 180.0;  // the sim rig's pitch

enum class Source { kTrueDepth, kMatcher };

// Flat short grass without vegetation, x from -10 to 70 m, y within 40 m; `slope` > 0 tilts the
// ground up (rise over run) from x = 3 m on.
std::unique_ptr<sim::World> flat_world(double slope = 0.0) {
  auto w = std::make_unique<sim::World>();
  w->reset(sim::GridGeometry{-10.0, -40.0, 0.1, 801, 801}, sim::Material::kShortGrass, 7);
  if (slope > 0.0) {
    const sim::GridGeometry& g = w->geometry();
    for (std::size_t r = 0; r < g.rows; ++r)
      for (std::size_t c = 0; c < g.cols; ++c) {
        const double x = g.x_min + g.cell * static_cast<double>(c);
        w->heights().at(c, r) = static_cast<float>(std::max(0.0, x - 3.0) * slope);
      }
  }
  return w;
}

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
};

class SimScene {
 public:
  SimScene(std::unique_ptr<sim::World> world, int width, int height) : world_(std::move(world)) {
    world_->index_objects();
    sim::CameraRigConfig c = sim::default_camera_rig();
    c.width = width;
    c.height = height;
    c.eyes[0] = sim::EyeMount{"test", 0.35, 0.0, 1.0, 0.0, kPitch, 0.0, 0.12};
    rig_ = std::make_unique<sim::CameraRig>(c);
    std::string error;
    EXPECT_TRUE(renderer_.open(*world_, *rig_, error)) << error;
    EXPECT_TRUE(renderer_.render(sim::VehiclePose{}, 0.0, 0));
  }

  CameraModel camera() const { return CameraModel{rig_->focal_px(), rig_->cx(), rig_->cy(), 0.12}; }
  static MountingPose mount() { return MountingPose{0.35, 0.0, 1.0, 0.0, kPitch, 0.0}; }

  // Labels the frame's points with `params` and counts them per true class.
  SceneResult label(Source source, const ObstacleParams& params, bool print,
                    const char* name) const {
    const int w = rig_->width(), h = rig_->height();
    Reprojector reprojector(camera(), mount(), w, h, 20.0);
    std::vector<VehiclePoint> points;
    const sim::CameraTruth& truth = renderer_.truth(sim::kLeftCamera);
    if (source == Source::kTrueDepth) {
      for (int v = 0; v < h; ++v)
        for (int u = 0; u < w; ++u) {
          const double d = truth.depth_at(u, v, w);
          if (d <= 0.0 || d > 20.0)
            continue;
          const Point3 p = reprojector.to_vehicle(Point3{
              (u - rig_->cx()) / rig_->focal_px() * d, (v - rig_->cy()) / rig_->focal_px() * d, d});
          points.push_back(VehiclePoint{static_cast<float>(p.x), static_cast<float>(p.y),
                                        static_cast<float>(p.z), static_cast<std::uint16_t>(u),
                                        static_cast<std::uint16_t>(v)});
        }
    } else {
      std::vector<std::uint8_t> grey[2];
      for (std::size_t side = 0; side < 2; ++side) {
        const drivers::camera::Image& im = renderer_.image(side);
        grey[side].resize(static_cast<std::size_t>(w) * h);
        for (int v = 0; v < h; ++v)
          for (int u = 0; u < w; ++u) {
            const std::uint8_t* p = im.row(v) + 3 * u;  // BT.601 luma, as the SP1 node
            grey[side][static_cast<std::size_t>(v) * w + u] =
                static_cast<std::uint8_t>((p[0] * 1868 + p[1] * 9617 + p[2] * 4899 + 8192) >> 14);
          }
      }
      MatcherParams mp;
      mp.num_disparities = w >= 512 ? 64 : (w >= 256 ? 32 : 16);
      mp.window_size = w >= 512 ? 9 : (w >= 256 ? 7 : 5);
      DisparityMatcher matcher(w, h, mp);
      EXPECT_TRUE(matcher.ready()) << matcher.why();
      std::vector<std::int16_t> disparity(static_cast<std::size_t>(w) * h);
      matcher.match(GreyView{grey[0].data(), w, h, w}, GreyView{grey[1].data(), w, h, w},
                    DisparityView{disparity.data(), w, h, w});
      const int n = reprojector.reproject(DisparityView{disparity.data(), w, h, w});
      points.assign(reprojector.points().begin(), reprojector.points().begin() + n);
    }
    ObstacleLabeler labeler(params, w, h);
    labeler.label(points);
    SceneResult r;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const VehiclePoint& p = points[i];
      const sim::PixelLabel truth_label = truth.label_at(p.u, p.v, w);
      // Height of the true surface point (the matcher's own z is noisy).
      const double d = truth.depth_at(p.u, p.v, w);
      const Point3 true_p = reprojector.to_vehicle(Point3{
          (p.u - rig_->cx()) / rig_->focal_px() * d, (p.v - rig_->cy()) / rig_->focal_px() * d, d});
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

 private:
  std::unique_ptr<sim::World> world_;
  std::unique_ptr<sim::CameraRig> rig_;
  sim::StereoRenderer renderer_;
};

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
  r.objects = SimScene(std::move(world), width, height).label(source, params, true, "objects");
  r.slope = SimScene(flat_world(0.15), width, height).label(source, params, true, "slope 0.15");
  auto grass = flat_world();
  add_tall_grass(*grass);
  r.grass = SimScene(std::move(grass), width, height).label(source, params, true, "tall grass");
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
  old.tolerance_per_m = 0.0;
  auto world = flat_world();
  add_objects(*world);
  const SceneResult r =
      SimScene(std::move(world), 512, 384).label(Source::kTrueDepth, old, true, "old defaults");
  EXPECT_LT(r.rock[0].obstacle_share(), 0.1);
}

}  // namespace
}  // namespace traverse::perception
