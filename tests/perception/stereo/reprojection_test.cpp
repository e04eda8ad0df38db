// Disparity to vehicle-frame points (paper section 3.1.1): points worked out by hand for a level
// camera, a camera pitched down, one yawed left and one rolled, and the buffer filled without
// allocating. OpenCV-free: runs on every board.
#include "perception/stereo/reprojection.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "tests/support/alloc_guard.hpp"

namespace traverse::perception {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
const CameraModel kCamera{500.0, 320.0, 240.0, 0.2};  // f * B = 100 px m

void expect_point(const Point3& p, double x, double y, double z) {
  EXPECT_NEAR(p.x, x, 1e-9);
  EXPECT_NEAR(p.y, y, 1e-9);
  EXPECT_NEAR(p.z, z, 1e-9);
}

TEST(Reprojection, DisparityToOpticalFrame) {
  // Z = f B / d = 100 / 10; X = (u - cx) Z / f; Y = (v - cy) Z / f.
  expect_point(disparity_to_camera(kCamera, 320, 240, 10), 0.0, 0.0, 10.0);
  expect_point(disparity_to_camera(kCamera, 420, 240, 10), 2.0, 0.0, 10.0);
  expect_point(disparity_to_camera(kCamera, 270, 290, 20), -0.5, 0.5, 5.0);
}

TEST(Reprojection, MountingPoseToVehicleFrame) {
  const Point3 ahead{0.0, 0.0, 10.0};  // on the optical axis, 10 m out
  const Point3 right_low{2.0, 1.0, 10.0};
  {
    Reprojector level(kCamera, {0.5, 0.1, 1.0, 0, 0, 0}, 4, 4, 100.0);
    expect_point(level.to_vehicle(ahead), 10.5, 0.1, 1.0);
    // Optical x (right) is vehicle -y, optical y (down) is vehicle -z.
    expect_point(level.to_vehicle(right_low), 10.5, -1.9, 0.0);
  }
  {
    // Pitched down 30 degrees: the axis point drops by 10 sin 30 = 5 and comes in to 10 cos 30.
    Reprojector pitched(kCamera, {0.5, 0.0, 1.0, 0, 30 * kDeg, 0}, 4, 4, 100.0);
    expect_point(pitched.to_vehicle(ahead), 0.5 + 10 * std::cos(30 * kDeg), 0.0, 1.0 - 5.0);
  }
  {
    // Yawed 90 degrees left: looking along +y.
    Reprojector yawed(kCamera, {0.5, 0.0, 1.0, 0, 0, 90 * kDeg}, 4, 4, 100.0);
    expect_point(yawed.to_vehicle(ahead), 0.5, 10.0, 1.0);
    expect_point(yawed.to_vehicle(right_low), 0.5 + 2.0, 10.0, 0.0);
  }
  {
    // Rolled 90 degrees (right side down): optical right (body -y) now points down.
    Reprojector rolled(kCamera, {0.0, 0.0, 0.0, 90 * kDeg, 0, 0}, 4, 4, 100.0);
    expect_point(rolled.to_vehicle({2.0, 0.0, 10.0}), 10.0, 0.0, -2.0);
  }
}

TEST(Reprojection, FillsThePointBufferWithoutAllocating) {
  constexpr int kW = 8, kH = 6;
  std::vector<std::int16_t> disparity(kW * kH, kInvalidDisparity);
  disparity[2 * kW + 3] = 10 * kDisparityScale;    // (3, 2): 10 px
  disparity[5 * kW + 7] = 40;                      // (7, 5): 2.5 px, 20 m: beyond 15 m
  disparity[1 * kW + 0] = 0;                       // infinitely far: dropped
  disparity[4 * kW + 4] = 20 * kDisparityScale;    // (4, 4): 20 px
  const CameraModel camera{100.0, 4.0, 3.0, 0.5};  // f * B = 50 px m
  Reprojector reprojector(camera, {0.0, 0.0, 1.0, 0, 0, 0}, kW, kH, 15.0);
  const DisparityView view{disparity.data(), kW, kH, kW};
  int count = 0;
  const std::uint64_t allocations =
      test::allocations_in_steady_state(1, 5, [&] { count = reprojector.reproject(view); });
  EXPECT_EQ(allocations, 0u);
  ASSERT_EQ(count, 2);
  const auto points = reprojector.points();
  ASSERT_EQ(points.size(), 2u);
  // (3, 2), d = 10: Z = 5, X = (3 - 4) * 5 / 100 = -0.05, Y = (2 - 3) * 5 / 100 = -0.05.
  EXPECT_EQ(points[0].u, 3);
  EXPECT_EQ(points[0].v, 2);
  EXPECT_FLOAT_EQ(points[0].x, 5.0F);
  EXPECT_FLOAT_EQ(points[0].y, 0.05F);
  EXPECT_FLOAT_EQ(points[0].z, 1.05F);
  // (4, 4), d = 20: Z = 2.5, X = 0, Y = (4 - 3) * 2.5 / 100 = 0.025.
  EXPECT_EQ(points[1].u, 4);
  EXPECT_EQ(points[1].v, 4);
  EXPECT_FLOAT_EQ(points[1].x, 2.5F);
  EXPECT_FLOAT_EQ(points[1].y, 0.0F);
  EXPECT_FLOAT_EQ(points[1].z, 0.975F);
  // A disparity image of another size gives no points.
  EXPECT_EQ(reprojector.reproject({disparity.data(), kW - 1, kH, kW}), 0);
}

}  // namespace
}  // namespace traverse::perception
