// SP1 through MapRectifyStage on distorted cameras (paper section 3.1.1: "rectification to remove
// distortion"; docs/stereo.md "Rectification on the boards"), on every board: the SP1 node test's
// scene (flat textured ground, a box 4 m ahead, tests/perception/sp1/synthetic_pair.hpp) is
// ray-cast through two cameras with barrel distortion and different principal points, exactly
// (each raw pixel's ray from the inverse distortion model). With the calibration of those
// cameras, the stage rectifies the pair, the node takes its camera from the stage, and the ground
// disparities match the geometry of the rectified camera and the box lands in its cost cells
// where it stands; passed through unrectified, the same pair's ground disparities do not match.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "perception/rectify/map_rectify_stage.hpp"
#include "tests/perception/sp1/synthetic_pair.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/support/local_channel.hpp"

namespace traverse::perception {
namespace {

using namespace synthetic;

// The two raw cameras: the scene's pinhole focal length, barrel distortion, principal points
// apart (so the rectification both undistorts and shifts), the right camera the scene's baseline
// along the left one's +x with the same orientation.
struct RawCamera {
  double cx, cy, k1, k2;
};
constexpr RawCamera kRaw[2] = {{161.0, 118.0, -0.18, 0.03}, {157.5, 121.0, -0.14, 0.01}};

// The normalised undistorted point seen at raw pixel (u, v): x_d = x (1 + k1 r^2 + k2 r^4)
// inverted by fixed-point iteration to 1e-12.
void undistort(const RawCamera& c, double u, double v, double& x, double& y) {
  const double xd = (u - c.cx) / kCamera.focal_px, yd = (v - c.cy) / kCamera.focal_px;
  x = xd;
  y = yd;
  for (int i = 0; i < 100; ++i) {
    const double r2 = x * x + y * y;
    const double k = 1 + c.k1 * r2 + c.k2 * r2 * r2;
    x = xd / k;
    y = yd / k;
  }
}

std::vector<std::uint8_t> render_distorted(int side) {
  const Reprojector frame(kCamera, kMount, 1, 1, 100.0);
  const Point3 centre = frame.to_vehicle({side == 1 ? kCamera.baseline_m : 0.0, 0.0, 0.0});
  const Point3 origin = frame.to_vehicle({0.0, 0.0, 0.0});
  std::vector<std::uint8_t> image(static_cast<std::size_t>(kWidth) * kHeight, 0);
  // 3x3 samples a pixel: a real lens and sensor average over the pixel, and without it the
  // fine texture aliases differently in the two cameras once resampled.
  constexpr int kSamples = 3;
  for (int v = 0; v < kHeight; ++v)
    for (int u = 0; u < kWidth; ++u) {
      double sum = 0.0;
      for (int sy = 0; sy < kSamples; ++sy)
        for (int sx = 0; sx < kSamples; ++sx) {
          double x = 0, y = 0;
          undistort(kRaw[side], u - 0.5 + (sx + 0.5) / kSamples, v - 0.5 + (sy + 0.5) / kSamples, x,
                    y);
          const Point3 p = frame.to_vehicle({x, y, 1.0});
          const Point3 dir{p.x - origin.x, p.y - origin.y, p.z - origin.z};
          Point3 hit;
          if (!cast(centre, dir, true, hit))
            continue;  // sky: 0
          const double t = 0.65 * noise(hit.x, hit.y, hit.z, 0.05) +
                           0.35 * noise(hit.x + 7.0, hit.y + 3.0, hit.z, 0.017);
          sum += 20 + 215 * t;
        }
      image[static_cast<std::size_t>(v) * kWidth + u] =
          static_cast<std::uint8_t>(std::lround(sum / (kSamples * kSamples)));
    }
  return image;
}

std::string calibration_text() {
  auto camera = [](const RawCamera& c) {
    return "[ " + std::to_string(kCamera.focal_px) + ", 0., " + std::to_string(c.cx) + ", 0., " +
           std::to_string(kCamera.focal_px) + ", " + std::to_string(c.cy) + ", 0., 0., 1. ]";
  };
  auto distortion = [](const RawCamera& c) {
    return "[ " + std::to_string(c.k1) + ", " + std::to_string(c.k2) + ", 0., 0., 0. ]";
  };
  auto matrix = [](const char* name, int rows, int cols, const std::string& data) {
    return std::string(name) + ": !!opencv-matrix\n   rows: " + std::to_string(rows) +
           "\n   cols: " + std::to_string(cols) + "\n   dt: d\n   data: " + data + "\n";
  };
  return "%YAML:1.0\n---\nimage_width: " + std::to_string(kWidth) +
         "\nimage_height: " + std::to_string(kHeight) + "\n" + matrix("M1", 3, 3, camera(kRaw[0])) +
         matrix("D1", 1, 5, distortion(kRaw[0])) + matrix("M2", 3, 3, camera(kRaw[1])) +
         matrix("D2", 1, 5, distortion(kRaw[1])) +
         matrix("R", 3, 3, "[ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]") +
         matrix("T", 3, 1, "[ " + std::to_string(-kCamera.baseline_m) + ", 0., 0. ]");
}

// Share of valid ground disparities straight ahead within 0.5 px of f B / Z for `camera`.
double ground_match(const Sp1Node& node, const CameraModel& camera, int& checked) {
  const Reprojector frame(camera, kMount, 1, 1, 100.0);
  int close = 0;
  checked = 0;
  for (int v = 150; v < 230; v += 10) {
    const Point3 o = frame.to_vehicle({0, 0, 0});
    const Point3 p = frame.to_vehicle({0.0, (v - camera.cy) / camera.focal_px, 1.0});
    const double t = -o.z / (p.z - o.z);
    const double want = camera.focal_px * camera.baseline_m / t;
    const int u0 = static_cast<int>(camera.cx) - 100;
    for (int u = u0; u < u0 + 40; u += 5) {  // left of the box, right of the invalid border
      const std::int16_t got = node.disparity().row(v)[u];
      if (got == kInvalidDisparity)
        continue;
      ++checked;
      close += std::fabs(got / static_cast<double>(kDisparityScale) - want) < 0.5 ? 1 : 0;
    }
  }
  return checked > 0 ? static_cast<double>(close) / checked : 0.0;
}

class Sp1MapRectify : public ::testing::Test {
 protected:
  void SetUp() override {
    rectify::StereoCalibration calibration;
    rectify::CalibrationError error;
    ASSERT_TRUE(
        rectify::parse_stereo_calibration(calibration_text(), "distorted.yml", calibration, error))
        << error.to_string();
    stage_.build(calibration);
    ASSERT_FALSE(stage_.keeps_geometry());
    pose_msg_.x_m = 10.0;
    pose_msg_.y_m = 5.0;
    pose_msg_.yaw_rad = std::numbers::pi / 2.0;
    pose_msg_.valid = 1;
  }
  // One started node over `rectify` with `camera`; runs `cycles` cycles.
  void run(Sp1Node& node, int cycles) {
    node.bind_command(commands_.reader());
    node.bind(pose_.reader(), stereo_.writer(), negative_.writer());
    commands_.writer().write(rcs::NodeCommand{1, rcs::CommandVerb::kStart, 0, {}});
    for (int i = 0; i < cycles; ++i) {
      pose_msg_.stamp_ns = now_;
      pose_.writer().write(pose_msg_);
      node.run_cycle(rcs::CycleContext{now_, kStep, now_ + kStep, cycle_++});
      now_ += kStep;
    }
  }

  PairSource source_{render_distorted(0), render_distorted(1)};
  MapRectifyStage stage_;
  test::LocalChannel<rcs::NodeCommand> commands_;
  test::LocalChannel<msg::LocalPose> pose_;
  test::LocalChannel<msg::CostCellBatch> stereo_{rcs::ChannelMode::kQueued, 4};
  test::LocalChannel<msg::CostCellBatch> negative_{rcs::ChannelMode::kQueued, 4};
  msg::LocalPose pose_msg_;
  rcs::Nanos now_ = 1 * rcs::kNanosPerSecond;
  std::uint64_t cycle_ = 0;
};

TEST_F(Sp1MapRectify, DistortedPairIsRectifiedAndTheBoxLandsWhereItStands) {
  Sp1Config config = test_config();
  config.camera = stage_.camera();  // the intrinsics come from the calibration
  std::printf("rectified camera: f %.3f cx %.3f cy %.3f baseline %.3f\n", config.camera.focal_px,
              config.camera.cx, config.camera.cy, config.camera.baseline_m);
  Sp1Node node("sp1_left", config, source_, stage_);
  ASSERT_TRUE(node.ready()) << node.why();
  rcs::ChannelReader<msg::CostCellBatch> reader = stereo_.reader();
  run(node, 1);
  ASSERT_EQ(node.counters().frames, 1u);
  int checked = 0;
  const double share = ground_match(node, config.camera, checked);
  std::printf("rectified: %d ground disparities checked, %.1f %% within 0.5 px\n", checked,
              100.0 * share);
  EXPECT_GT(checked, 50);
  EXPECT_GE(share, 0.9);

  msg::CostCellBatch batch;
  ASSERT_TRUE(reader.read(batch).is_new());
  int best = -1, high_outside_box = 0, box_cells = 0;
  double best_x = 0.0, best_y = 0.0;
  for (std::uint16_t i = 0; i < batch.count; ++i) {
    const msg::CostCell& c = batch.cells[i];
    // Local to vehicle for the pose (10, 5, 90 degrees).
    const double vx = c.y_m - 5.0, vy = -(c.x_m - 10.0);
    const bool in_box = vx > kBoxX0 - 0.2 && vx < kBoxX1 + 0.2 && std::fabs(vy) < kBoxY + 0.2;
    if (in_box && c.cost >= 200)
      ++box_cells;
    if (!in_box && c.cost >= 125) {
      ++high_outside_box;
      std::printf("high cell outside the box: vehicle (%.2f, %.2f) cost %d\n", vx, vy, c.cost);
    }
    if (c.cost > best) {
      best = c.cost;
      best_x = c.x_m;
      best_y = c.y_m;
    }
  }
  // As the SP1 node test's pinhole pair: the 0.8 m front in at least three lethal-looking cells,
  // nothing high elsewhere, the worst cell at the box (local x 9.6..10.4, y 9.0..9.6).
  EXPECT_GE(box_cells, 3);
  EXPECT_GE(best, 200);
  EXPECT_NEAR(best_x, 10.0, 0.6);
  EXPECT_NEAR(best_y, 9.3, 0.6);
  EXPECT_EQ(high_outside_box, 0);

  // And the cycle, rectification included, allocates nothing.
  EXPECT_EQ(test::allocations_in_steady_state(1, 5, [&] { run(node, 1); }), 0u);
}

TEST_F(Sp1MapRectify, WithoutRectificationTheGroundDoesNotMatch) {
  PassThroughRectifyStage pass(kWidth, kHeight);
  Sp1Config config = test_config();
  config.camera = CameraModel{kCamera.focal_px, kRaw[0].cx, kRaw[0].cy, kCamera.baseline_m};
  Sp1Node node("sp1_left", config, source_, pass);
  ASSERT_TRUE(node.ready()) << node.why();
  run(node, 1);
  int checked = 0;
  const double share = ground_match(node, config.camera, checked);
  std::printf("unrectified: %d ground disparities checked, %.1f %% within 0.5 px\n", checked,
              100.0 * share);
  EXPECT_LT(share, 0.5);
}

}  // namespace
}  // namespace traverse::perception
