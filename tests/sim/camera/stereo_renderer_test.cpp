// The stereo renderer (sim/camera/stereo_renderer.hpp) against answers computed by hand on flat
// worlds: ground depth per row and the horizon for a given pitch, a trunk straight ahead, the
// disparity f B / Z of a textured wall and of the ground found by patch matching, material and
// object labels, tall grass standing up, bit-for-bit repeatability, no allocation per frame,
// and the FrameSource the controller reads.
#include "sim/camera/stereo_renderer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "drivers/camera/frame.hpp"
#include "drivers/camera/recorded_source.hpp"
#include "sim/camera/frame_recorder.hpp"
#include "sim/camera/sim_frame_source.hpp"
#include "sim/course/course.hpp"
#include "sim/world/world_builder.hpp"
#include "tests/support/alloc_guard.hpp"

namespace traverse::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Flat short grass without vegetation, x from -10 to 70 m and y from -40 to 40 m: the test
// cameras look along +x, and 60 m of range stays on it.
std::unique_ptr<World> flat_world() {
  auto w = std::make_unique<World>();
  w->reset(GridGeometry{-10.0, -40.0, 0.1, 801, 801}, Material::kShortGrass, 5);
  return w;
}

// One eye (eye 0) at the body origin, `height_m` up, looking along +x, pitched down.
CameraRigConfig test_rig(int width, int height, double pitch_deg, double height_m = 1.0) {
  CameraRigConfig c = default_camera_rig();
  c.width = width;
  c.height = height;
  c.eyes[0] = EyeMount{"test", 0.0, 0.0, height_m, 0.0, pitch_deg * kDeg, 0.0, 0.12};
  return c;
}

void paint(World& w, double x0, double x1, double y0, double y1, Material m, int vegetation_cm) {
  const GridGeometry& g = w.geometry();
  for (std::size_t r = 0; r < g.rows; ++r) {
    for (std::size_t c = 0; c < g.cols; ++c) {
      const double x = g.x_min + g.cell * static_cast<double>(c);
      const double y = g.y_min + g.cell * static_cast<double>(r);
      if (x >= x0 - 1e-9 && x <= x1 + 1e-9 && y >= y0 - 1e-9 && y <= y1 + 1e-9) {
        w.materials().at(c, r) = m;
        w.vegetation_cm().at(c, r) = static_cast<std::uint8_t>(vegetation_cm);
      }
    }
  }
}

// Grey (sum of B, G, R) at (u, v).
int grey(const drivers::camera::Image& im, int u, int v) {
  const std::uint8_t* p = im.row(v) + u * 3;
  return p[0] + p[1] + p[2];
}

// Disparity of the patch centred at (u, v) of `left` in `right`, by SAD over a (2 hw + 1) x
// (2 hh + 1) window, with a parabola through the best cost and its neighbours.
double match(const drivers::camera::Image& left, const drivers::camera::Image& right, int u, int v,
             int hw, int hh, int max_d) {
  double best = 1e300;
  int best_d = -1;
  std::vector<double> cost(static_cast<std::size_t>(max_d + 1), 0.0);
  for (int d = 0; d <= max_d; ++d) {
    double s = 0.0;
    for (int dv = -hh; dv <= hh; ++dv) {
      for (int du = -hw; du <= hw; ++du)
        s += std::abs(grey(left, u + du, v + dv) - grey(right, u + du - d, v + dv));
    }
    cost[static_cast<std::size_t>(d)] = s;
    if (s < best) {
      best = s;
      best_d = d;
    }
  }
  if (best_d <= 0 || best_d >= max_d)
    return best_d;
  const double a = cost[static_cast<std::size_t>(best_d - 1)];
  const double b = cost[static_cast<std::size_t>(best_d)];
  const double c = cost[static_cast<std::size_t>(best_d + 1)];
  return best_d + 0.5 * (a - c) / (a - 2.0 * b + c);
}

struct Scene {
  std::unique_ptr<World> world;
  std::unique_ptr<CameraRig> rig;
  StereoRenderer renderer;

  Scene(std::unique_ptr<World> w, const CameraRigConfig& config)
      : world(std::move(w)), rig(std::make_unique<CameraRig>(config)) {
    world->index_objects();
    std::string error;
    EXPECT_TRUE(renderer.open(*world, *rig, error)) << error;
  }
};

TEST(StereoRenderer, FlatGroundDepthPerRowAndHorizon) {
  const double pitch = 10.0 * kDeg;
  Scene s(flat_world(), test_rig(128, 96, 10.0));
  ASSERT_TRUE(s.renderer.render(VehiclePose{}, 0.0, 0));
  const CameraRig& rig = *s.rig;
  const CameraTruth& truth = s.renderer.truth(kLeftCamera);
  const double f = rig.focal_px();
  const double horizon_row = rig.cy() - f * std::tan(pitch);  // 47.5 - 91.4 * 0.1763
  EXPECT_NEAR(horizon_row, 31.38, 0.01);
  int ground_rows = 0;
  for (int v = 0; v < rig.height(); ++v) {
    const double yn = (v - rig.cy()) / f;
    const double alpha = std::atan(yn);
    for (int u : {0, 40, 63, 64, 127}) {
      const double xn = (u - rig.cx()) / f;
      const float depth = truth.depth_at(u, v, rig.width());
      if (v < horizon_row) {
        EXPECT_EQ(truth.label_at(u, v, rig.width()), PixelLabel::kSky) << u << "," << v;
        continue;
      }
      // By hand: depth along the axis h cos(a) / sin(p + a); the same on every column.
      const double expected = 1.0 * std::cos(alpha) / std::sin(pitch + alpha);
      const double range = expected * std::sqrt(1.0 + xn * xn + yn * yn);
      if (std::abs(range - 60.0) < 1.0)
        continue;  // the row where the 60 m sky starts
      if (range > 60.0) {
        EXPECT_EQ(truth.label_at(u, v, rig.width()), PixelLabel::kSky) << u << "," << v;
        continue;
      }
      EXPECT_EQ(truth.label_at(u, v, rig.width()), PixelLabel::kShortGrass) << u << "," << v;
      EXPECT_NEAR(depth, expected, 1e-4 * expected) << u << "," << v;
      if (u == 63) {
        ++ground_rows;
        // The horizontal distance to the hit is h / tan(pitch + angle).
        const double horizontal = depth * (std::cos(pitch) - std::sin(pitch) * yn);
        EXPECT_NEAR(horizontal, 1.0 / std::tan(pitch + alpha), 1e-4 * expected);
      }
    }
  }
  EXPECT_GT(ground_rows, 55);
  // The row just below the true horizon still reaches beyond 60 m: sky.
  EXPECT_EQ(truth.label_at(63, 32, rig.width()), PixelLabel::kSky);
  EXPECT_EQ(truth.label_at(63, 95, rig.width()), PixelLabel::kShortGrass);
}

TEST(StereoRenderer, VehiclePitchTiltsTheCameras) {
  // Nose up 0.05 rad on a 10-degree camera: the camera looks down by 10 deg - 0.05 rad, and
  // its 1 m mast above the body origin leans back, so the lens is cos(0.05) m high.
  Scene s(flat_world(), test_rig(128, 96, 10.0));
  VehiclePose pose;
  pose.pitch = 0.05;
  ASSERT_TRUE(s.renderer.render(pose, 0.0, 0));
  const CameraRig& rig = *s.rig;
  const double p = 10.0 * kDeg - 0.05;
  for (int v = 60; v < 96; v += 5) {
    const double yn = (v - rig.cy()) / rig.focal_px();
    const double alpha = std::atan(yn);
    EXPECT_NEAR(s.renderer.truth(0).depth_at(64, v, rig.width()),
                std::cos(0.05) * std::cos(alpha) / std::sin(p + alpha), 2e-4);
  }
}

TEST(StereoRenderer, TrunkStraightAhead) {
  auto w = flat_world();
  const double distance = 5.0;
  const double radius = 0.2;
  w->mutable_trees().push_back(Tree{distance, 0.0, radius, 1.0, 2.5, 6.0});
  Scene s(std::move(w), test_rig(128, 96, 0.0));
  ASSERT_TRUE(s.renderer.render(VehiclePose{}, 0.0, 0));
  const CameraRig& rig = *s.rig;
  const double f = rig.focal_px();
  const CameraTruth& truth = s.renderer.truth(kLeftCamera);
  const int v = 47;  // just above the optical axis, at the camera's height
  int first = -1, last = -1;
  for (int u = 0; u < rig.width(); ++u) {
    const bool trunk = truth.label_at(u, v, rig.width()) == PixelLabel::kTrunk;
    const double xn = (u - rig.cx()) / f;
    // By hand: the ray (t, -xn t) meets the circle around (D, 0) when xn^2 < r^2 / (D^2 - r^2).
    const double limit = radius / std::sqrt(distance * distance - radius * radius);
    if (std::abs(std::abs(xn) - limit) > 0.5 / f) {
      EXPECT_EQ(trunk, std::abs(xn) < limit) << u;
    }
    if (!trunk)
      continue;
    if (first < 0)
      first = u;
    last = u;
    const double k = 1.0 + xn * xn;
    const double expected =
        (distance - std::sqrt(distance * distance - k * (distance * distance - radius * radius))) /
        k;
    EXPECT_NEAR(truth.depth_at(u, v, rig.width()), expected, 1e-6) << u;
  }
  ASSERT_GE(first, 0);
  // Centred on the image centre column, depth there the distance minus the radius.
  EXPECT_NEAR(0.5 * (first + last), rig.cx(), 0.5);
  EXPECT_NEAR(truth.depth_at(63, v, rig.width()), distance - radius, 0.002);
  EXPECT_NEAR(last - first + 1, 2.0 * f * radius / std::sqrt(distance * distance - radius * radius),
              1.0);
  // The canopy (radius 1 m, from 2.5 m up): the top row meets its side 4 m ahead at z = 3 m.
  EXPECT_EQ(truth.label_at(63, 2, rig.width()), PixelLabel::kCanopy);
  EXPECT_NEAR(truth.depth_at(63, 2, rig.width()), distance - 1.0, 0.01);
}

TEST(StereoRenderer, WallDisparityIsFocalTimesBaselineOverDepth) {
  auto w = flat_world();
  const double z = 3.0;
  w->mutable_fences().push_back(FenceSegment{z, -10.0, z, 10.0, 3.0, 0.05});
  Scene s(std::move(w), test_rig(256, 192, 0.0));
  ASSERT_TRUE(s.renderer.render(VehiclePose{}, 0.0, 0));
  const CameraRig& rig = *s.rig;
  const double f = rig.focal_px();
  const double expected = f * 0.12 / z;  // 7.31 px
  EXPECT_NEAR(expected, 7.31, 0.01);
  const CameraTruth& truth = s.renderer.truth(kLeftCamera);
  EXPECT_EQ(truth.label_at(128, 96, rig.width()), PixelLabel::kFence);
  EXPECT_NEAR(truth.depth_at(128, 96, rig.width()), z, 1e-6);
  EXPECT_NEAR(s.renderer.truth(kRightCamera).depth_at(128, 96, rig.width()), z, 1e-6);
  for (int u : {60, 128, 200}) {
    for (int v : {40, 96}) {
      const double d = match(s.renderer.image(0), s.renderer.image(1), u, v, 7, 7, 30);
      EXPECT_NEAR(d, expected, 0.5) << u << "," << v;
    }
  }
}

TEST(StereoRenderer, GroundDisparityMatchesTruthDepth) {
  Scene s(flat_world(), test_rig(256, 192, 0.0));
  ASSERT_TRUE(s.renderer.render(VehiclePose{}, 0.0, 0));
  const CameraRig& rig = *s.rig;
  // Level camera over flat ground: depth h / yn, so disparity f B yn / h = B (v - cy) / h.
  for (int v : {150, 170}) {
    const double depth = s.renderer.truth(0).depth_at(128, v, rig.width());
    const double yn = (v - rig.cy()) / rig.focal_px();
    EXPECT_NEAR(depth, 1.0 / yn, 1e-4);
    const double expected = rig.focal_px() * 0.12 / depth;
    for (int u : {70, 128, 180}) {
      const double d = match(s.renderer.image(0), s.renderer.image(1), u, v, 10, 1, 30);
      EXPECT_NEAR(d, expected, 0.5) << u << "," << v;
    }
  }
}

TEST(StereoRenderer, LabelsAtKnownPixels) {
  auto w = flat_world();
  paint(*w, 6.0, 7.0, -3.0, 3.0, Material::kLimePath, 0);
  w->mutable_bushes().push_back(Bush{4.0, 1.5, 0.5, 1.2});
  w->mutable_rocks().push_back(Rock{3.0, -1.0, 0.3, 0.4});
  Scene s(std::move(w), test_rig(256, 192, 10.0));
  ASSERT_TRUE(s.renderer.render(VehiclePose{}, 0.0, 0));
  const CameraRig& rig = *s.rig;
  const double f = rig.focal_px();
  const CameraTruth& truth = s.renderer.truth(0);
  // The pixel of a world point, by projecting it through the camera pose by hand.
  const CameraPose cam = camera_in_world(VehiclePose{}, rig.mount(0, kLeftCamera));
  auto label_of_point = [&](double x, double y, double z, int& u, int& v) {
    const double p[3] = {x - cam.position[0], y - cam.position[1], z - cam.position[2]};
    double b[3] = {};
    for (int i = 0; i < 3; ++i) {
      for (int k = 0; k < 3; ++k)
        b[i] += cam.rotation[static_cast<std::size_t>(k * 3 + i)] * p[k];  // R^T p
    }
    u = static_cast<int>(std::lround(rig.cx() - f * b[1] / b[0]));
    v = static_cast<int>(std::lround(rig.cy() - f * b[2] / b[0]));
    return truth.label_at(u, v, rig.width());
  };
  int u = 0, v = 0;
  EXPECT_EQ(label_of_point(6.5, 0.0, 0.0, u, v), PixelLabel::kLimePath);
  const int lime_v = v;
  EXPECT_EQ(label_of_point(5.0, 0.0, 0.0, u, v), PixelLabel::kShortGrass);
  const int grass_v = v;
  EXPECT_EQ(label_of_point(8.0, 0.5, 0.0, u, v), PixelLabel::kShortGrass);
  EXPECT_EQ(truth.label_at(128, 0, rig.width()), PixelLabel::kSky);
  // The bush at (4, 1.5), 0.5 m wide and 1.2 m high: the point just inside its front face.
  EXPECT_EQ(label_of_point(3.55, 1.5, 0.6, u, v), PixelLabel::kBush);
  EXPECT_LT(u, rig.cx());  // left of centre
  EXPECT_NEAR(truth.depth_at(u, v, rig.width()), 3.5, 0.08);
  // The rock at (3, -1), 0.4 m high, right of centre.
  EXPECT_EQ(label_of_point(2.75, -1.0, 0.2, u, v), PixelLabel::kRock);
  EXPECT_GT(u, rig.cx());
  // Behind the rock's top, at its height, the ground shows again.
  EXPECT_EQ(label_of_point(3.0, -1.0, 0.6, u, v), PixelLabel::kShortGrass);
  // Lime is brighter than grass in the image too.
  EXPECT_GT(grey(s.renderer.image(0), 128, lime_v), grey(s.renderer.image(0), 128, grass_v));
}

TEST(StereoRenderer, TallGrassStandsUp) {
  auto w = flat_world();
  paint(*w, 5.0, 8.0, -2.0, 2.0, Material::kTallGrass, 80);
  Scene s(std::move(w), test_rig(128, 96, 0.0));
  ASSERT_TRUE(s.renderer.render(VehiclePose{}, 0.0, 0));
  const CameraRig& rig = *s.rig;
  // Level camera at 1 m: row v sees bare ground at h / yn; the row that would meet the ground
  // 6 m ahead now meets the grass's 0.8 m front within the 0.1 m edge before x = 5.
  const double yn6 = 1.0 / 6.0;
  const int v = static_cast<int>(std::lround(rig.cy() + rig.focal_px() * yn6));
  const float depth = s.renderer.truth(0).depth_at(64, v, rig.width());
  EXPECT_EQ(s.renderer.truth(0).label_at(64, v, rig.width()), PixelLabel::kTallGrass);
  EXPECT_GT(depth, 4.85);
  EXPECT_LT(depth, 5.0);
  // Over the grass top (0.8 m) a level ray 0.2 m above it reaches the far end.
  const int far_v = static_cast<int>(std::lround(rig.cy() + rig.focal_px() * 0.2 / 7.5));
  EXPECT_EQ(s.renderer.truth(0).label_at(64, far_v, rig.width()), PixelLabel::kTallGrass);
}

TEST(StereoRenderer, SamePoseRendersBitForBit) {
  Course course;
  rcs::ConfigError error;
  ASSERT_TRUE(load_course(TRAVERSE_SOURCE_DIR "/config/courses/open_field.toml", course, error))
      << error.to_string();
  auto w = std::make_unique<World>();
  build_world(course.world, *w);
  CameraRigConfig c = default_camera_rig();
  c.width = 128;
  c.height = 96;
  c.k1 = -0.1;
  const VehiclePose pose{
      course.start_x,       course.start_y, w->height(course.start_x, course.start_y),
      course.start_yaw_rad, 0.02,           -0.01};
  Scene a(std::move(w), c);
  ASSERT_TRUE(a.renderer.render(pose, 1.5, 1));
  const std::size_t bytes = a.renderer.format().bytes();
  std::vector<std::uint8_t> first(a.renderer.image(0).data, a.renderer.image(0).data + bytes);
  std::vector<float> depth = a.renderer.truth(0).depth;
  ASSERT_TRUE(a.renderer.render(pose, 0.0, 0));  // something else in between
  ASSERT_TRUE(a.renderer.render(pose, 1.5, 1));
  EXPECT_EQ(0, std::memcmp(first.data(), a.renderer.image(0).data, bytes));
  EXPECT_EQ(depth, a.renderer.truth(0).depth);
  // A real course: ground in the bottom rows, sky in the top ones.
  int ground = 0, sky = 0;
  for (int u = 0; u < 128; ++u) {
    ground += a.renderer.truth(0).label_at(u, 95, 128) != PixelLabel::kSky;
    sky += a.renderer.truth(0).label_at(u, 0, 128) == PixelLabel::kSky;
  }
  EXPECT_EQ(ground, 128);
  EXPECT_GT(sky, 64);
}

// The fast path (pyramid march, ray bundles, per-tile object lists) against the reference path
// (cell steps with regula falsi, ObjectIndex walk) on real courses, and each fast ground hit
// checked on its own: on the surface, with the ray above the ground before it.
struct CourseScene {
  Course course;
  std::unique_ptr<World> world = std::make_unique<World>();
  std::unique_ptr<CameraRig> rig;
  StereoRenderer renderer;

  CourseScene(const char* name, const CameraRigConfig& config) {
    rcs::ConfigError error;
    EXPECT_TRUE(load_course(std::string(TRAVERSE_SOURCE_DIR "/config/courses/") + name + ".toml",
                            course, error))
        << error.to_string();
    build_world(course.world, *world);
    rig = std::make_unique<CameraRig>(config);
    std::string why;
    EXPECT_TRUE(renderer.open(*world, *rig, why)) << why;
  }
  VehiclePose start(double pitch = 0.0, double roll = 0.0, double turn = 0.0) const {
    return {course.start_x,
            course.start_y,
            world->height(course.start_x, course.start_y),
            course.start_yaw_rad + turn,
            pitch,
            roll};
  }
};

CameraRigConfig small_rig(double k1 = 0.0) {
  CameraRigConfig c = default_camera_rig();
  c.width = 128;
  c.height = 96;
  c.k1 = k1;
  return c;
}

// Built once per test program (building a course takes seconds in the sanitizer build); the
// tests only render, switching the path.
CourseScene& course_scene(const std::string& name) {
  static std::vector<std::pair<std::string, std::unique_ptr<CourseScene>>> scenes;
  for (auto& [n, scene] : scenes) {
    if (n == name)
      return *scene;
  }
  scenes.emplace_back(name, std::make_unique<CourseScene>(name.c_str(), small_rig(-0.1)));
  return *scenes.back().second;
}

TEST(StereoRenderer, FastPathMatchesTheReference) {
  for (const char* name : {"open_field", "fence_gap", "tall_grass"}) {
    CourseScene& s = course_scene(name);
    const int w = s.rig->width();
    const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(s.rig->height());
    for (const VehiclePose& pose : {s.start(), s.start(0.05, -0.03, 0.7)}) {
      for (std::size_t eye = 0; eye < kEyeCount; ++eye) {
        s.renderer.set_path(StereoRenderer::Path::kReference);
        ASSERT_TRUE(s.renderer.render(pose, 2.0, eye));
        const CameraTruth ref = s.renderer.truth(kLeftCamera);
        const std::vector<std::uint8_t> ref_image(
            s.renderer.image(kLeftCamera).data,
            s.renderer.image(kLeftCamera).data + s.renderer.format().bytes());
        s.renderer.set_path(StereoRenderer::Path::kFast);
        ASSERT_TRUE(s.renderer.render(pose, 2.0, eye));
        const CameraTruth& fast = s.renderer.truth(kLeftCamera);
        std::size_t labels = 0, depths = 0, same_hit_other_colour = 0;
        for (std::size_t i = 0; i < n; ++i) {
          labels += fast.label[i] != ref.label[i];
          const double a = fast.depth[i], b = ref.depth[i];
          // Objects are exact in both paths; the reference's cell steps can cut a bump's top.
          const bool object =
              fast.label[i] >= PixelLabel::kTrunk && fast.label[i] != PixelLabel::kSky;
          if (fast.label[i] == ref.label[i] && object) {
            EXPECT_NEAR(a, b, 1e-5 * b) << name << " pixel " << i;
          }
          depths += std::abs(a - b) > 1e-3 * std::max(a, b);
          if (a == b && fast.label[i] == ref.label[i]) {
            const std::uint8_t* p = s.renderer.image(kLeftCamera).data + i * 3;
            same_hit_other_colour += std::memcmp(p, ref_image.data() + i * 3, 3) != 0;
          }
        }
        EXPECT_LE(labels, n / 200) << name << " eye " << eye;  // at most 0.5 %
        EXPECT_LE(depths, n / 50) << name << " eye " << eye;   // at most 2 % off by 0.1 %
        // The same hit shades the same: the texture cache and the tiles change nothing.
        EXPECT_EQ(same_hit_other_colour, 0u) << name << " eye " << eye;
      }
    }
  }
}

TEST(StereoRenderer, FastGroundHitsAreOnTheSurfaceWithClearRaysBefore) {
  CourseScene& s = course_scene("tall_grass");
  s.renderer.set_path(StereoRenderer::Path::kFast);
  const CameraRig& rig = *s.rig;
  const int w = rig.width();
  for (const VehiclePose& pose : {s.start(), s.start(0.06, 0.04, 1.3)}) {
    ASSERT_TRUE(s.renderer.render(pose, 0.0, 1));
    const CameraTruth& truth = s.renderer.truth(kLeftCamera);
    const CameraPose cam = camera_in_world(pose, rig.mount(1, kLeftCamera));
    const std::array<double, 9>& m = cam.rotation;
    const std::array<double, 3>& o = cam.position;
    int checked = 0;
    for (int v = 0; v < rig.height(); v += 3) {
      for (int u = v % 7; u < w; u += 7) {
        double xn = 0.0, yn = 0.0;
        rig.unproject(u, v, xn, yn);
        const std::array<double, 3> d = {m[0] - m[1] * xn - m[2] * yn, m[3] - m[4] * xn - m[5] * yn,
                                         m[6] - m[7] * xn - m[8] * yn};
        const PixelLabel label = truth.label_at(u, v, w);
        const double depth = truth.depth_at(u, v, w);
        const bool ground = label < PixelLabel::kTrunk;
        const double len = std::sqrt(1.0 + xn * xn + yn * yn);
        const double end = ground ? depth : (label == PixelLabel::kSky ? 60.0 / len : depth);
        auto above = [&](double t) {
          return o[2] + d[2] * t - s.renderer.surface_height(o[0] + d[0] * t, o[1] + d[1] * t);
        };
        if (ground) {
          // The truth depth is a float: its rounding moves the point along the ray.
          EXPECT_NEAR(above(depth), 0.0, 1e-6 * depth * len + 1e-6) << u << "," << v;
          ++checked;
        }
        // Nothing of the ground before the hit (or, for the sky, within range on the world).
        const GridGeometry& g = s.world->geometry();
        for (double t = 0.0; t < end * (1.0 - 1e-6) - 1e-4; t += 0.02) {
          if (!g.contains(o[0] + d[0] * t, o[1] + d[1] * t))
            break;
          ASSERT_GT(above(t), -1e-6) << u << "," << v << " t " << t << " hit " << depth;
        }
      }
    }
    EXPECT_GT(checked, 100);
  }
}

TEST(StereoRenderer, CrowdedTileFallsBackToTheIndexWalk) {
  // More rocks in front of the camera than a tile lists: the crowded tiles walk the index, and
  // every object pixel agrees with the reference exactly.
  auto w = flat_world();
  for (int i = 0; i < 3 * static_cast<int>(StereoRenderer::kTileCapacity); ++i)
    w->mutable_rocks().push_back(Rock{6.0 + 0.3 * i, 0.02 * (i % 7) - 0.06, 0.1, 0.3 + 0.01 * i});
  w->mutable_fences().push_back(FenceSegment{20.0, -6.0, 20.0, 6.0, 1.2, 0.05});
  Scene s(std::move(w), test_rig(128, 96, 8.0));
  s.renderer.set_path(StereoRenderer::Path::kReference);
  ASSERT_TRUE(s.renderer.render(VehiclePose{}, 0.0, 0));
  const CameraTruth ref = s.renderer.truth(kLeftCamera);
  s.renderer.set_path(StereoRenderer::Path::kFast);
  ASSERT_TRUE(s.renderer.render(VehiclePose{}, 0.0, 0));
  const CameraTruth& fast = s.renderer.truth(kLeftCamera);
  int rocks = 0;
  for (std::size_t i = 0; i < fast.label.size(); ++i) {
    ASSERT_EQ(fast.label[i], ref.label[i]) << i;
    EXPECT_NEAR(fast.depth[i], ref.depth[i], 1e-4 * ref.depth[i]) << i;
    rocks += fast.label[i] == PixelLabel::kRock;
  }
  EXPECT_GT(rocks, 30);
}

TEST(StereoRenderer, RenderAllocatesNothing) {
  auto w = flat_world();
  w->mutable_trees().push_back(Tree{5.0, 0.0, 0.2, 1.0, 4.0, 6.0});
  w->mutable_fences().push_back(FenceSegment{8.0, -5.0, 8.0, 5.0, 1.0, 0.05});
  Scene s(std::move(w), test_rig(128, 96, 10.0));
  double x = 0.0;
  EXPECT_EQ(0u, test::allocations_in_steady_state(2, 5, [&] {
              x += 0.1;
              s.renderer.render(VehiclePose{x, 0.0, 0.0, 0.1, 0.0, 0.0}, x, 0);
            }));
}

TEST(SimFrameSource, GrabsTheStatePoseIntoTheRingSlot) {
  auto w = flat_world();
  w->mutable_trees().push_back(Tree{5.0, 0.0, 0.2, 1.0, 4.0, 6.0});
  CameraRigConfig c = default_camera_rig();
  c.width = 128;
  c.height = 96;
  Scene s(std::move(w), c);
  SimCameraState state;
  SimFrameSource left_eye(s.renderer, state, 0);
  SimFrameSource right_eye(s.renderer, state, 1);
  drivers::camera::OpenError error;
  ASSERT_TRUE(left_eye.open(error)) << error.to_string();
  ASSERT_TRUE(right_eye.open(error)) << error.to_string();
  EXPECT_EQ(left_eye.format(),
            (drivers::camera::ImageFormat{128, 96, drivers::camera::PixelFormat::kBgr8}));
  drivers::camera::FrameRing ring;
  ASSERT_TRUE(ring.allocate(left_eye.format(), 4));

  VehicleState vehicle;
  vehicle.x = 1.0;
  vehicle.yaw = 0.2;
  state.set(vehicle, 2'000'000'000);
  drivers::camera::StereoFrame& a = ring.next();
  auto r = left_eye.grab(a);
  EXPECT_EQ(r.status, drivers::camera::GrabStatus::kFrame);
  EXPECT_EQ(a.timestamp, 2'000'000'000);
  EXPECT_EQ(a.sequence, 0u);
  // The same pixels as rendering that pose directly.
  ASSERT_TRUE(s.renderer.render(VehiclePose{1.0, 0.0, 0.0, 0.2, 0.0, 0.0}, 2.0, 0));
  const std::size_t bytes = left_eye.format().bytes();
  EXPECT_EQ(0, std::memcmp(a.left.data, s.renderer.image(0).data, bytes));
  EXPECT_EQ(0, std::memcmp(a.right.data, s.renderer.image(1).data, bytes));
  // Nothing new until the sim time moves.
  drivers::camera::StereoFrame& b = ring.next();
  EXPECT_EQ(left_eye.grab(b).status, drivers::camera::GrabStatus::kNone);
  state.time += 100'000'000;
  EXPECT_EQ(left_eye.grab(b).status, drivers::camera::GrabStatus::kFrame);
  EXPECT_EQ(b.sequence, 1u);
  EXPECT_EQ(b.timestamp, 2'100'000'000);
  // The other eye looks elsewhere.
  drivers::camera::StereoFrame& e = ring.next();
  EXPECT_EQ(right_eye.grab(e).status, drivers::camera::GrabStatus::kFrame);
  EXPECT_NE(0, std::memcmp(e.left.data, b.left.data, bytes));
  EXPECT_EQ(left_eye.counters().frames, 2u);
  // A slot of another size is refused.
  drivers::camera::FrameRing small;
  ASSERT_TRUE(small.allocate({64, 48, drivers::camera::PixelFormat::kBgr8}, 1));
  state.time += 100'000'000;
  r = left_eye.grab(small.next());
  EXPECT_EQ(r.status, drivers::camera::GrabStatus::kError);
  EXPECT_EQ(r.error, drivers::camera::GrabError::kSlotMismatch);
  // Lockstep grabs allocate nothing.
  EXPECT_EQ(0u, test::allocations_in_steady_state(1, 5, [&] {
              state.time += 100'000'000;
              left_eye.grab(ring.next());
            }));
}

TEST(FrameRecorder, RecordedSimFramesReplayThroughTheRecordedSource) {
  auto w = flat_world();
  w->mutable_trees().push_back(Tree{5.0, 0.0, 0.2, 1.0, 4.0, 6.0});
  CameraRigConfig c = test_rig(128, 96, 10.0);
  Scene s(std::move(w), c);
  SimCameraState state;
  SimFrameSource source(s.renderer, state, 0);
  drivers::camera::OpenError error;
  ASSERT_TRUE(source.open(error)) << error.to_string();
  drivers::camera::FrameRing ring;
  ASSERT_TRUE(ring.allocate(source.format(), 4));
  const std::string dir = testing::TempDir() + "/sim_camera_recording";
  FrameRecorder recorder;
  std::string why;
  ASSERT_TRUE(recorder.open(dir, why)) << why;
  std::vector<std::vector<std::uint8_t>> lefts;
  const std::size_t bytes = source.format().bytes();
  for (int i = 0; i < 3; ++i) {
    state.pose.x = 0.5 * i;
    state.time = 1'700'000'000'000'000'007 + i * 100'000'000LL;
    drivers::camera::StereoFrame& f = ring.next();
    ASSERT_EQ(source.grab(f).status, drivers::camera::GrabStatus::kFrame);
    ASSERT_TRUE(recorder.record(f));
    EXPECT_FALSE(recorder.record(f));  // the same timestamp again breaks the index rule
    lefts.emplace_back(f.left.data, f.left.data + bytes);
  }
  recorder.close();
  EXPECT_EQ(recorder.pairs(), 3u);

  drivers::camera::RecordedSource replay({dir, source.format(), false});
  ASSERT_TRUE(replay.open(error)) << error.to_string();
  EXPECT_EQ(replay.pair_count(), 3u);
  for (int i = 0; i < 3; ++i) {
    drivers::camera::StereoFrame& f = ring.next();
    ASSERT_EQ(replay.grab(f).status, drivers::camera::GrabStatus::kFrame);
    EXPECT_EQ(f.timestamp, 1'700'000'000'000'000'007 + i * 100'000'000LL);
    EXPECT_EQ(0, std::memcmp(f.left.data, lefts[static_cast<std::size_t>(i)].data(), bytes)) << i;
  }
  EXPECT_EQ(replay.grab(ring.next()).status, drivers::camera::GrabStatus::kEnd);
}

}  // namespace
}  // namespace traverse::sim
