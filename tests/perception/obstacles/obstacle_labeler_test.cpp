// The column labeler on synthetic columns with known answers: a gentle ramp is ground and a step
// of the same height is an obstacle, a 3 cm bump is a short obstacle, points 2 m up are cover, a
// ditch's far side is measured against its near edge, order does not matter, bad points are
// invalid, and labelling allocates nothing.
#include "perception/obstacles/obstacle_labeler.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "tests/support/alloc_guard.hpp"

namespace traverse::perception {
namespace {

constexpr int kWidth = 8;
constexpr int kHeight = 60;

ObstacleParams test_params() {
  ObstacleParams p;
  p.contact_x_m = 0.25;
  p.contact_z_m = 0.0;
  p.max_ground_slope = 0.5;
  p.min_run_m = 0.05;
  p.ground_tolerance_m = 0.02;
  p.tolerance_per_m = 0.0;  // a fixed tolerance, so the answers below are easy to check
  p.short_obstacle_height_m = 0.05;
  p.cover_height_m = 1.5;
  return p;
}

struct XZ {
  double x;
  double z;
};

// One image column: the profile's points, nearest first, from the bottom row upward.
void add_column(std::vector<VehiclePoint>& out, int u, const std::vector<XZ>& profile,
                float y = 0.0f) {
  int v = kHeight - 1;
  for (const XZ& p : profile) {
    out.push_back(VehiclePoint{static_cast<float>(p.x), y, static_cast<float>(p.z),
                               static_cast<std::uint16_t>(u), static_cast<std::uint16_t>(v)});
    --v;
  }
}

std::vector<XZ> flat(double from, double to, double step, double z = 0.0) {
  // [from, to) in whole steps, counted in integers so no point slips in or out by rounding.
  std::vector<XZ> out;
  const int n = static_cast<int>(std::lround((to - from) / step));
  for (int i = 0; i < n; ++i)
    out.push_back({from + step * i, z});
  return out;
}

std::vector<XZ> join(std::initializer_list<std::vector<XZ>> parts) {
  std::vector<XZ> out;
  for (const auto& part : parts)
    out.insert(out.end(), part.begin(), part.end());
  return out;
}

TEST(ObstacleLabeler, GentleRampIsGroundAndAStepOfTheSameHeightIsAnObstacle) {
  // Both columns rise 0.3 m: the ramp over 1.5 m (slope 0.2), the step at once.
  std::vector<XZ> ramp = flat(0.5, 2.0, 0.1);
  for (int i = 1; i <= 15; ++i)
    ramp.push_back({2.0 + 0.1 * i, 0.02 * i});
  const std::vector<XZ> ramp_column = join({ramp, flat(3.6, 5.0, 0.1, 0.3)});
  const std::vector<XZ> step_column =
      join({flat(0.5, 2.0, 0.1),
            {{1.95, 0.1}, {1.95, 0.2}, {1.95, 0.3}},
            {{2.1, 0.3}, {2.2, 0.3}, {2.3, 0.3}, {2.4, 0.3}, {2.6, 0.3}, {2.8, 0.3}, {3.0, 0.3}}});
  std::vector<VehiclePoint> points;
  add_column(points, 2, ramp_column);
  add_column(points, 5, step_column);

  ObstacleLabeler labeler(test_params(), kWidth, kHeight);
  const LabelCounts counts = labeler.label(points);
  ASSERT_EQ(labeler.labels().size(), points.size());

  for (std::size_t i = 0; i < ramp_column.size(); ++i)
    EXPECT_EQ(labeler.labels()[i], PointLabel::kGround) << "ramp point " << i;
  const std::size_t s = ramp_column.size();
  const std::size_t flat_count = 15;  // 0.5 .. 1.9
  for (std::size_t i = 0; i < flat_count; ++i)
    EXPECT_EQ(labeler.labels()[s + i], PointLabel::kGround) << "step column point " << i;
  // The face, then the top while it is within 0.3 / 0.5 = 0.6 m of the last ground point (1.9 m),
  // then ground again on the top, as the paper's Figure 6 (pixels 8 and 9).
  const PointLabel expected_rest[] = {
      PointLabel::kObstacle, PointLabel::kObstacle, PointLabel::kObstacle,  // face
      PointLabel::kObstacle, PointLabel::kObstacle, PointLabel::kObstacle,  // 2.1 2.2 2.3
      PointLabel::kObstacle,                                                // 2.4 (slope 0.6)
      PointLabel::kGround,                                                  // 2.6 (slope 0.43)
      PointLabel::kGround,   PointLabel::kGround};                          // 2.8, 3.0
  for (std::size_t i = 0; i < std::size(expected_rest); ++i)
    EXPECT_EQ(labeler.labels()[s + flat_count + i], expected_rest[i]) << "step point " << i;
  EXPECT_EQ(counts.obstacle, 7);
  EXPECT_EQ(counts.ground, static_cast<int>(points.size()) - 7);
  EXPECT_EQ(counts.invalid, 0);
}

TEST(ObstacleLabeler, ThreeCentimetreBumpIsAShortObstacle) {
  std::vector<VehiclePoint> points;
  add_column(points, 0, join({flat(0.5, 2.0, 0.1), {{1.95, 0.03}}, flat(2.0, 3.0, 0.1)}));
  ObstacleLabeler labeler(test_params(), kWidth, kHeight);
  const LabelCounts counts = labeler.label(points);
  EXPECT_EQ(labeler.labels()[15], PointLabel::kShortObstacle);
  EXPECT_EQ(counts.short_obstacle, 1);
  EXPECT_EQ(counts.obstacle, 0);
  EXPECT_EQ(counts.ground, static_cast<int>(points.size()) - 1);
  // A 1.5 cm rise is inside the ground tolerance: ground, whatever its slope.
  points[15].z = 0.015f;
  labeler.label(points);
  EXPECT_EQ(labeler.labels()[15], PointLabel::kGround);
}

TEST(ObstacleLabeler, PointsTwoMetresUpAreCoverEvenWhenTheSlopeIsGentle) {
  std::vector<VehiclePoint> points;
  // Canopy right above the ground (steep) and far beyond the last ground point (slope
  // 2.0 / 5.1 = 0.39, gentle): both cover, and the ground reference stays on the ground.
  add_column(points, 1, join({flat(0.5, 3.0, 0.1), {{2.95, 2.0}, {8.0, 2.0}}, {{3.0, 0.0}}}));
  ObstacleLabeler labeler(test_params(), kWidth, kHeight);
  const LabelCounts counts = labeler.label(points);
  EXPECT_EQ(labeler.labels()[25], PointLabel::kCover);
  EXPECT_EQ(labeler.labels()[26], PointLabel::kCover);
  EXPECT_EQ(labeler.labels()[27], PointLabel::kGround);
  EXPECT_EQ(counts.cover, 2);
  // 1.4 m above the ground is an ordinary obstacle.
  points[25].z = 1.4f;
  labeler.label(points);
  EXPECT_EQ(labeler.labels()[25], PointLabel::kObstacle);
}

TEST(ObstacleLabeler, DitchFarSideIsMeasuredAgainstTheNearEdge) {
  std::vector<VehiclePoint> points;
  // Ground to 2.9 m, the ditch bottom at -0.4 m (a steep drop: ground), the far side at 0 m, and a
  // 0.3 m rock on the far side.
  add_column(
      points, 3,
      join({flat(0.5, 3.0, 0.1), {{3.3, -0.4}, {3.4, -0.4}}, flat(4.0, 4.5, 0.1), {{4.45, 0.3}}}));
  ObstacleLabeler labeler(test_params(), kWidth, kHeight);
  const LabelCounts counts = labeler.label(points);
  for (std::size_t i = 0; i + 1 < points.size(); ++i)
    EXPECT_EQ(labeler.labels()[i], PointLabel::kGround) << i;
  EXPECT_EQ(labeler.labels().back(), PointLabel::kObstacle);
  EXPECT_EQ(counts.obstacle, 1);
}

TEST(ObstacleLabeler, GroundFollowsAGentleDownhill) {
  std::vector<XZ> profile;
  for (int i = 0; i < 40; ++i)
    profile.push_back({0.5 + 0.1 * i, -0.04 * i});  // slope -0.4
  profile.push_back({4.45, -1.56 + 0.3});           // 0.3 m above the slope's last point
  std::vector<VehiclePoint> points;
  add_column(points, 4, profile);
  ObstacleLabeler labeler(test_params(), kWidth, kHeight);
  const LabelCounts counts = labeler.label(points);
  EXPECT_EQ(counts.ground, 40);
  EXPECT_EQ(counts.obstacle, 1);
  EXPECT_EQ(labeler.labels().back(), PointLabel::kObstacle);
}

TEST(ObstacleLabeler, InputOrderDoesNotMatter) {
  std::vector<VehiclePoint> points;
  add_column(points, 0, join({flat(0.5, 2.0, 0.1), {{1.95, 0.3}}, flat(2.0, 3.0, 0.1)}), 0.5f);
  add_column(points, 7, join({flat(0.5, 2.0, 0.1), {{1.95, 0.03}}, {{2.0, 2.0}}}), -0.5f);
  ObstacleLabeler labeler(test_params(), kWidth, kHeight);
  labeler.label(points);
  const std::vector<PointLabel> expected(labeler.labels().begin(), labeler.labels().end());

  std::vector<std::size_t> order(points.size());
  for (std::size_t i = 0; i < order.size(); ++i)
    order[i] = i;
  std::mt19937 rng(7);
  std::shuffle(order.begin(), order.end(), rng);
  std::vector<VehiclePoint> shuffled;
  for (std::size_t i : order)
    shuffled.push_back(points[i]);
  labeler.label(shuffled);
  for (std::size_t k = 0; k < order.size(); ++k)
    EXPECT_EQ(labeler.labels()[k], expected[order[k]]) << k;
}

TEST(ObstacleLabeler, PointsItCannotPlaceAreInvalid) {
  std::vector<VehiclePoint> points;
  add_column(points, 0, flat(0.5, 1.0, 0.1));
  points.push_back({1.0f, 0.0f, 0.0f, kWidth, 0});   // u outside the image
  points.push_back({1.0f, 0.0f, 0.0f, 0, kHeight});  // v outside
  points.push_back({std::numeric_limits<float>::quiet_NaN(), 0.0f, 0.0f, 1, 10});
  points.push_back({1.0f, 0.0f, std::numeric_limits<float>::infinity(), 1, 11});
  points.push_back({0.6f, 0.0f, 0.0f, 0, kHeight - 1});  // a second point on a pixel
  ObstacleLabeler labeler(test_params(), kWidth, kHeight);
  const LabelCounts counts = labeler.label(points);
  EXPECT_EQ(counts.ground, 5);
  EXPECT_EQ(counts.invalid, 5);
  for (std::size_t i = 5; i < points.size(); ++i)
    EXPECT_EQ(labeler.labels()[i], PointLabel::kInvalid) << i;
  // The labeler's buffers were cleared: a later frame with the same pixels labels them again.
  labeler.label(std::span(points).first(5));
  EXPECT_EQ(labeler.labels()[0], PointLabel::kGround);
}

TEST(ObstacleLabeler, PointsBeyondTheCapacityAreDropped) {
  ObstacleLabeler labeler(test_params(), 2, 2);
  std::vector<VehiclePoint> points(6, VehiclePoint{1.0f, 0.0f, 0.0f, 0, 0});
  points[1].u = 1;
  points[2].v = 1;
  points[3].u = 1;
  points[3].v = 1;
  const LabelCounts counts = labeler.label(points);
  EXPECT_EQ(counts.dropped, 2);
  EXPECT_EQ(labeler.labels().size(), 4u);
  EXPECT_EQ(counts.ground, 4);
}

TEST(ObstacleLabeler, ParameterChecks) {
  EXPECT_EQ(check_obstacle_params(test_params()), nullptr);
  ObstacleParams p = test_params();
  p.max_ground_slope = 0.0;
  EXPECT_STREQ(check_obstacle_params(p), "max_ground_slope must be positive");
  p = test_params();
  p.cover_height_m = 0.04;
  EXPECT_STREQ(check_obstacle_params(p), "cover_height_m must be above short_obstacle_height_m");
  p = test_params();
  p.short_obstacle_height_m = 0.01;
  EXPECT_STREQ(check_obstacle_params(p),
               "short_obstacle_height_m must be at least ground_tolerance_m");
}

TEST(ObstacleLabeler, LabellingAllocatesNothing) {
  constexpr int kW = 160;
  constexpr int kH = 120;
  std::vector<VehiclePoint> points;
  for (int u = 0; u < kW; ++u) {
    for (int v = 0; v < kH; ++v) {
      const float x = 0.5f + 0.05f * static_cast<float>(kH - 1 - v);
      const float z = (u % 17 == 0 && v < 40) ? 0.4f : 0.0f;
      points.push_back({x, 0.01f * static_cast<float>(u - kW / 2), z, static_cast<std::uint16_t>(u),
                        static_cast<std::uint16_t>(v)});
    }
  }
  ObstacleLabeler labeler(test_params(), kW, kH);
  int obstacles = 0;
  const auto allocations =
      test::allocations_in_steady_state(3, 20, [&] { obstacles = labeler.label(points).obstacle; });
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(obstacles, 0);
}

// A vertical face 4 m ahead whose points are 1 cm apart in height (a 0.5 m rock's rows at
// 512 x 384): each step is within the 2 cm tolerance, but steep, so the reference stays on the
// ground in front and the face above 2 cm is an obstacle, above 5 cm a full one. With the old
// 5 cm minimum run each 1 cm step looked gentle (0.2) and the reference crept up the face.
TEST(ObstacleLabeler, FaceInFineStepsDoesNotLiftTheGroundReference) {
  std::vector<VehiclePoint> points;
  std::vector<XZ> face;
  for (int i = 1; i <= 45; ++i)
    face.push_back({4.0, 0.01 * i});
  add_column(points, 0, join({flat(1.0, 4.25, 0.25), face}));
  const std::size_t first = points.size() - face.size();
  ObstacleParams p = test_params();
  p.min_run_m = 0.01;
  ObstacleLabeler labeler(p, kWidth, kHeight);
  const LabelCounts counts = labeler.label(points);
  // 1 and 2 cm: within the tolerance. 3 and 4 cm: short. 5 cm and up: obstacle (41 points).
  EXPECT_EQ(labeler.labels()[first], PointLabel::kGround);
  EXPECT_EQ(labeler.labels()[first + 1], PointLabel::kGround);
  EXPECT_EQ(labeler.labels()[first + 2], PointLabel::kShortObstacle);
  EXPECT_EQ(labeler.labels()[first + 3], PointLabel::kShortObstacle);
  EXPECT_EQ(counts.obstacle, 41);
  p.min_run_m = 0.05;
  ObstacleLabeler old(p, kWidth, kHeight);
  EXPECT_EQ(old.label(points).obstacle, 0);
}

// The tolerance grows with range: a 5 cm bump is ground at 4 m with 1 cm per metre (2 + 4 = 6 cm
// tolerance) but steep at 2 m (4 cm tolerance).
TEST(ObstacleLabeler, ToleranceGrowsWithRange) {
  ObstacleParams p = test_params();
  p.tolerance_per_m = 0.01;
  p.short_obstacle_height_m = 0.06;
  for (const auto& [x, expected] :
       {std::pair{2.0, PointLabel::kShortObstacle}, std::pair{4.0, PointLabel::kGround}}) {
    std::vector<VehiclePoint> points;
    add_column(points, 0, join({flat(0.5, x - 0.25, 0.25), {{x - 0.05, 0.0}, {x, 0.05}}}));
    ObstacleLabeler labeler(p, kWidth, kHeight);
    labeler.label(points);
    EXPECT_EQ(labeler.labels()[points.size() - 1], expected) << "bump at " << x << " m";
  }
}

// With the stereo model the tolerance is ground_tolerance_m + noise_sigmas x the rise's height
// error, from a disparity error of disparity_sigma_px through f B: a camera 1 m up looking along
// x, sigma 0.2 px, 2.5 sigmas. A bump at 2 m with its ground reference at 1.95 m: height errors
// |z - 1| x depth x 0.2 / (f B) of 0.9 x 2 and 1 x 1.95 times 0.2 / (f B). At f = 100 px,
// B = 0.1 m: 0.036 and 0.039 m, tolerance 0.02 + 2.5 x 0.0531 = 0.153 m, so a 10 cm bump is
// noise. At four times the resolution (f = 400 px): 0.02 + 2.5 x 0.0133 = 0.0532 m, so 10 and
// 5.5 cm are obstacles and 5 cm is still ground.
TEST(ObstacleLabeler, ToleranceFollowsTheDisparityErrorThroughFocalLengthAndBaseline) {
  ObstacleParams p = test_params();
  p.disparity_sigma_px = 0.2;
  p.noise_sigmas = 2.5;
  p.camera = CameraModel{100.0, 0.0, 0.0, 0.1};
  p.mount = MountingPose{0.0, 0.0, 1.0, 0.0, 0.0, 0.0};
  const auto label_of_bump = [&](double focal_px, double height_m) {
    ObstacleParams q = p;
    q.camera.focal_px = focal_px;
    std::vector<VehiclePoint> points;
    add_column(points, 0, join({flat(0.5, 2.0, 0.25), {{1.95, 0.0}, {2.0, height_m}}}));
    ObstacleLabeler labeler(q, kWidth, kHeight);
    labeler.label(points);
    return labeler.labels().back();
  };
  EXPECT_EQ(label_of_bump(100.0, 0.10), PointLabel::kGround);
  EXPECT_EQ(label_of_bump(100.0, 0.16), PointLabel::kObstacle);
  EXPECT_EQ(label_of_bump(400.0, 0.10), PointLabel::kObstacle);
  EXPECT_EQ(label_of_bump(400.0, 0.055), PointLabel::kObstacle);
  EXPECT_EQ(label_of_bump(400.0, 0.05), PointLabel::kGround);
  // Without a camera model (f = 0) the tolerance is the fixed 2 cm.
  EXPECT_EQ(label_of_bump(0.0, 0.03), PointLabel::kShortObstacle);
  // A larger disparity error raises the tolerance: 0.4 px at f = 400 is 0.02 + 2.5 x 0.0265.
  p.disparity_sigma_px = 0.4;
  EXPECT_EQ(label_of_bump(400.0, 0.08), PointLabel::kGround);
  EXPECT_EQ(label_of_bump(400.0, 0.09), PointLabel::kObstacle);
}

TEST(ObstacleLabeler, StereoModelParameterChecks) {
  ObstacleParams p = test_params();
  p.disparity_sigma_px = -0.1;
  EXPECT_STREQ(check_obstacle_params(p), "disparity_sigma_px must not be negative");
  p = test_params();
  p.noise_sigmas = -1.0;
  EXPECT_STREQ(check_obstacle_params(p), "noise_sigmas must not be negative");
  p = test_params();
  p.camera.baseline_m = -0.1;
  EXPECT_STREQ(check_obstacle_params(p), "camera focal_px and baseline_m must not be negative");
}

}  // namespace
}  // namespace traverse::perception
