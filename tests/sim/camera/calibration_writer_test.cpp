// The simulated rig's calibration file (sim/camera/calibration_writer.hpp) read by the
// controller's rectifier (perception/stereo/stereo_rectifier): the rectified camera has our
// focal length, principal point and baseline; with lens distortion, rectified rendered pairs have
// aligned rows and the wall disparity f B / Z everywhere, edges included.
#include "sim/camera/calibration_writer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "perception/stereo/stereo_rectifier.hpp"
#include "sim/camera/stereo_renderer.hpp"

namespace traverse::sim {
namespace {

std::string temp_path(const char* name) {
  return (testing::TempDir() + "/") + name;
}

CameraRigConfig level_rig(int width, int height, double k1) {
  CameraRigConfig c = default_camera_rig();
  c.width = width;
  c.height = height;
  c.k1 = k1;
  c.eyes[0] = EyeMount{"test", 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.12};
  return c;
}

TEST(CalibrationWriter, WritesTheRectifierKeys) {
  const CameraRig rig(level_rig(256, 192, -0.15));
  const std::string path = temp_path("sim_eye0.yml");
  std::string error;
  ASSERT_TRUE(write_stereo_calibration(rig, 0, path, error)) << error;
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  for (const char* key :
       {"image_width: 256", "image_height: 192", "M1:", "D1:", "M2:", "D2:", "R:", "T:"}) {
    EXPECT_NE(text.str().find(key), std::string::npos) << key;
  }
  EXPECT_FALSE(write_stereo_calibration(rig, 2, path, error));
  EXPECT_FALSE(write_stereo_calibration(rig, 0, "/nonexistent/dir/x.yml", error));
  EXPECT_NE(error.find("/nonexistent/dir/x.yml"), std::string::npos);
}

TEST(CalibrationWriter, RectifierLoadsItWithOurCamera) {
  const CameraRig rig(level_rig(128, 96, 0.0));
  const std::string path = temp_path("sim_eye_pinhole.yml");
  std::string error;
  ASSERT_TRUE(write_stereo_calibration(rig, 0, path, error)) << error;
  perception::StereoRectifier rectifier;
  ASSERT_TRUE(rectifier.open(path, {1, 0.0}, error)) << error;
  EXPECT_EQ(rectifier.width(), 128);
  EXPECT_EQ(rectifier.height(), 96);
  const perception::CameraModel cam = rectifier.camera();
  EXPECT_NEAR(cam.focal_px, rig.focal_px(), 1e-6);
  EXPECT_NEAR(cam.cx, rig.cx(), 1e-6);
  EXPECT_NEAR(cam.cy, rig.cy(), 1e-6);
  EXPECT_NEAR(cam.baseline_m, 0.12, 1e-9);
}

int grey(const perception::ImageView& im, int u, int v) {
  const std::uint8_t* p = im.data + static_cast<std::ptrdiff_t>(v) * im.stride + u * 3;
  return p[0] + p[1] + p[2];
}

// Best (dx, dy) of a (2h+1)^2 patch of `left` at (u, v) in `right`, dx sub-pixel by a parabola.
void match2d(const perception::ImageView& left, const perception::ImageView& right, int u, int v,
             int h, int max_d, double& dx, int& dy) {
  double best = 1e300;
  int bd = 0;
  dy = 0;
  auto sad = [&](int d, int e) {
    double s = 0.0;
    for (int j = -h; j <= h; ++j) {
      for (int i = -h; i <= h; ++i)
        s += std::abs(grey(left, u + i, v + j) - grey(right, u + i - d, v + j + e));
    }
    return s;
  };
  for (int e = -3; e <= 3; ++e) {
    for (int d = 0; d <= max_d; ++d) {
      const double s = sad(d, e);
      if (s < best) {
        best = s;
        bd = d;
        dy = e;
      }
    }
  }
  dx = bd;
  if (bd > 0 && bd < max_d) {
    const double a = sad(bd - 1, dy), b = best, c = sad(bd + 1, dy);
    dx = bd + 0.5 * (a - c) / (a - 2.0 * b + c);
  }
}

TEST(CalibrationWriter, RectifiedDistortedPairsHaveAlignedRows) {
  // A textured wall 3 m ahead filling the view, seen through a barrel-distorting lens.
  auto world = std::make_unique<World>();
  world->reset(GridGeometry{-30.0, -30.0, 0.1, 601, 601}, Material::kShortGrass, 3);
  const double z = 3.0;
  world->mutable_fences().push_back(FenceSegment{z, -20.0, z, 20.0, 4.0, 0.05});
  world->index_objects();
  const CameraRig rig(level_rig(256, 192, -0.2));
  StereoRenderer renderer;
  std::string error;
  ASSERT_TRUE(renderer.open(*world, rig, error)) << error;
  ASSERT_TRUE(renderer.render(VehiclePose{}, 0.0, 0));

  const std::string path = temp_path("sim_eye_distorted.yml");
  ASSERT_TRUE(write_stereo_calibration(rig, 0, path, error)) << error;
  perception::StereoRectifier rectifier;
  ASSERT_TRUE(rectifier.open(path, {3, 0.0}, error)) << error;
  const drivers::camera::Image& l = renderer.image(0);
  const drivers::camera::Image& r = renderer.image(1);
  ASSERT_TRUE(rectifier.rectify({l.data, l.width, l.height, l.stride, 3},
                                {r.data, r.width, r.height, r.stride, 3}));
  const perception::CameraModel cam = rectifier.camera();
  EXPECT_NEAR(cam.baseline_m, 0.12, 1e-9);
  const double expected = cam.focal_px * 0.12 / z;
  int checked = 0;
  for (int v : {30, 70, 115}) {  // the wall: below yn = 1/3 the ground is nearer
    for (int u : {40, 128, 215}) {
      double dx = 0.0;
      int dy = 0;
      match2d(rectifier.left(), rectifier.right(), u, v, 7, 30, dx, dy);
      EXPECT_EQ(dy, 0) << u << "," << v;
      EXPECT_NEAR(dx, expected, 0.5) << u << "," << v;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 9);
  // Without rectification the distortion bends the disparity near the edges: the same wall
  // patch in the raw corner has a disparity well off f B / Z (shows the test can fail).
  const perception::ImageView raw_l{l.data, l.width, l.height, l.stride, 3};
  const perception::ImageView raw_r{r.data, r.width, r.height, r.stride, 3};
  double raw_dx = 0.0;
  int raw_dy = 0;
  match2d(raw_l, raw_r, 20, 20, 7, 30, raw_dx, raw_dy);
  EXPECT_GT(std::abs(raw_dx - rig.focal_px() * 0.12 / z), 0.5);
}

}  // namespace
}  // namespace traverse::sim
