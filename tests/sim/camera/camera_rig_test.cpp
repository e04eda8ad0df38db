// The simulated camera rig (sim/camera/camera_rig.hpp): intrinsics from the field of view,
// distortion round trip, the right camera a baseline to the left one's right, the two eyes'
// 140-degree coverage, and the config file with file:line:key errors.
#include "sim/camera/camera_rig.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace traverse::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

TEST(CameraRig, FocalFromFieldOfView) {
  const CameraRig rig;  // 512x384, 70 degrees
  EXPECT_NEAR(rig.focal_px(), 256.0 / std::tan(35.0 * kDeg), 1e-9);
  EXPECT_NEAR(rig.focal_px(), 365.6, 0.1);
  EXPECT_DOUBLE_EQ(rig.cx(), 255.5);
  EXPECT_DOUBLE_EQ(rig.cy(), 191.5);
  CameraRigConfig small = default_camera_rig();
  small.width = 128;
  small.height = 96;
  const CameraRig s(small);
  EXPECT_NEAR(s.focal_px(), 64.0 / std::tan(35.0 * kDeg), 1e-9);
  EXPECT_DOUBLE_EQ(s.cx(), 63.5);
}

TEST(CameraRig, DistortionRoundTrip) {
  CameraRigConfig c = default_camera_rig();
  c.k1 = -0.25;
  c.k2 = 0.05;
  const CameraRig rig(c);
  // A point at normalised (0.5, 0.3): r^2 = 0.34, factor 1 - 0.085 + 0.00578 = 0.92078.
  double u = 0.0, v = 0.0;
  rig.project(0.5, 0.3, u, v);
  EXPECT_NEAR(u, rig.cx() + rig.focal_px() * 0.5 * 0.92078, 1e-6);
  EXPECT_NEAR(v, rig.cy() + rig.focal_px() * 0.3 * 0.92078, 1e-6);
  for (double x : {-0.6, -0.2, 0.0, 0.3, 0.65}) {
    for (double y : {-0.45, 0.0, 0.4}) {
      rig.project(x, y, u, v);
      double xn = 0.0, yn = 0.0;
      rig.unproject(u, v, xn, yn);
      EXPECT_NEAR(xn, x, 1e-9);
      EXPECT_NEAR(yn, y, 1e-9);
    }
  }
}

TEST(CameraRig, RightCameraIsOneBaselineToTheRight) {
  const CameraRig rig;
  for (std::size_t eye = 0; eye < kEyeCount; ++eye) {
    const CameraPose l = rig.mount(eye, kLeftCamera);
    const CameraPose r = rig.mount(eye, kRightCamera);
    const double yaw = rig.config().eyes[eye].yaw_rad;
    const double dx = r.position[0] - l.position[0];
    const double dy = r.position[1] - l.position[1];
    EXPECT_NEAR(std::hypot(dx, dy), 0.12, 1e-12);
    EXPECT_NEAR(r.position[2], l.position[2], 1e-12);
    // Right of a camera yawed by `yaw` is (sin yaw, -cos yaw).
    EXPECT_NEAR(dx, 0.12 * std::sin(yaw), 1e-12);
    EXPECT_NEAR(dy, -0.12 * std::cos(yaw), 1e-12);
    EXPECT_EQ(l.rotation, r.rotation);
  }
  // Pitched down 12 degrees: the optical axis (first column) points below the horizon.
  const CameraPose l = rig.mount(0, kLeftCamera);
  EXPECT_NEAR(l.rotation[6], -std::sin(12.0 * kDeg), 1e-12);
  EXPECT_NEAR(l.position[2], 1.0, 1e-12);
}

TEST(CameraRig, EyesCoverAbout140Degrees) {
  const CameraRig rig;
  // Bearing (vehicle frame, counter-clockwise) of the outer edge of each eye's left camera.
  auto bearing = [&](std::size_t eye, double u) {
    double xn = 0.0, yn = 0.0;
    rig.unproject(u, rig.cy(), xn, yn);
    const CameraPose p = rig.mount(eye, kLeftCamera);
    const double bx = p.rotation[0] - p.rotation[1] * xn - p.rotation[2] * yn;
    const double by = p.rotation[3] - p.rotation[4] * xn - p.rotation[5] * yn;
    return std::atan2(by, bx) / kDeg;
  };
  // The left eye looks right: its right edge is the rightmost bearing; the right eye the other.
  const double right_edge = bearing(0, rig.width() - 0.5);
  const double left_edge = bearing(1, -0.5);
  // Pitched 12 degrees down, the edge pixel of the centre row bears atan(tan 35 / cos 12) off
  // the camera's heading, which is 35 degrees off straight ahead: 70.6 degrees each side.
  const double half = 35.0 + std::atan(std::tan(35.0 * kDeg) / std::cos(12.0 * kDeg)) / kDeg;
  EXPECT_NEAR(half, 70.6, 0.05);
  EXPECT_NEAR(right_edge, -half, 1e-6);
  EXPECT_NEAR(left_edge, half, 1e-6);
  // Straight ahead is seen by both eyes (narrow overlap).
  EXPECT_GT(bearing(0, -0.5), 0.0);
  EXPECT_LT(bearing(1, rig.width() - 0.5), 0.0);
}

TEST(CameraRigConfig, FileMatchesTheDefaults) {
  CameraRigConfig c;
  rcs::ConfigError error;
  ASSERT_TRUE(load_camera_rig(TRAVERSE_SOURCE_DIR "/config/sim_cameras.toml", c, error))
      << error.to_string();
  const CameraRigConfig d = default_camera_rig();
  EXPECT_EQ(c.width, d.width);
  EXPECT_EQ(c.height, d.height);
  EXPECT_DOUBLE_EQ(c.horizontal_fov_deg, d.horizontal_fov_deg);
  EXPECT_DOUBLE_EQ(c.max_range_m, d.max_range_m);
  for (std::size_t e = 0; e < kEyeCount; ++e) {
    EXPECT_DOUBLE_EQ(c.eyes[e].x_m, d.eyes[e].x_m);
    EXPECT_DOUBLE_EQ(c.eyes[e].y_m, d.eyes[e].y_m);
    EXPECT_DOUBLE_EQ(c.eyes[e].z_m, d.eyes[e].z_m);
    EXPECT_NEAR(c.eyes[e].pitch_rad, d.eyes[e].pitch_rad, 1e-15);
    EXPECT_NEAR(c.eyes[e].yaw_rad, d.eyes[e].yaw_rad, 1e-15);
    EXPECT_DOUBLE_EQ(c.eyes[e].baseline_m, d.eyes[e].baseline_m);
  }
}

TEST(CameraRigConfig, ReadsValues) {
  CameraRigConfig c;
  rcs::ConfigError error;
  ASSERT_TRUE(
      parse_camera_rig("[image]\nwidth = 128\nheight = 96\n[lens]\nk1 = -0.2\n"
                       "[right_eye]\nyaw_deg = 30\nbaseline_m = 0.2\n",
                       "cams.toml", c, error))
      << error.to_string();
  EXPECT_EQ(c.width, 128);
  EXPECT_EQ(c.height, 96);
  EXPECT_DOUBLE_EQ(c.k1, -0.2);
  EXPECT_NEAR(c.eyes[1].yaw_rad, 30.0 * kDeg, 1e-15);
  EXPECT_DOUBLE_EQ(c.eyes[1].baseline_m, 0.2);
  EXPECT_NEAR(c.eyes[0].yaw_rad, -35.0 * kDeg, 1e-15);  // untouched
}

TEST(CameraRigConfig, ErrorsNameFileLineAndKey) {
  CameraRigConfig c;
  rcs::ConfigError error;
  EXPECT_FALSE(parse_camera_rig("[image]\nwidth = 128\nheight = 2\n", "cams.toml", c, error));
  EXPECT_EQ(error.file, "cams.toml");
  EXPECT_EQ(error.line, 3);
  EXPECT_EQ(error.key, "height");
  EXPECT_FALSE(parse_camera_rig("[left_eye]\nx_m = 0.3\nyaw = 5\n", "cams.toml", c, error));
  EXPECT_EQ(error.line, 3);
  EXPECT_EQ(error.key, "yaw");
  EXPECT_FALSE(parse_camera_rig("[lenses]\nk1 = 0\n", "cams.toml", c, error));
  EXPECT_EQ(error.key, "lenses");
  EXPECT_FALSE(load_camera_rig("/nonexistent/sim_cameras.toml", c, error));
  EXPECT_EQ(error.line, 0);
}

}  // namespace
}  // namespace traverse::sim
