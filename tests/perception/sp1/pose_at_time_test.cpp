// pose_at: the local pose at a frame's exposure time from POSE's history (pose_at_time.hpp), on
// hand-made histories whose answers are worked out below: linear in x and y, the shortest arc in
// yaw across +-pi, the stored sample itself at a sample's stamp, and no answer outside.
#include "perception/sp1/pose_at_time.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <numbers>

namespace traverse::perception {
namespace {

constexpr rcs::Nanos kMs = rcs::kNanosPerMilli;

msg::LocalPose sample(rcs::Nanos t, double x, double y, double yaw, std::uint64_t sequence) {
  msg::LocalPose p;
  p.stamp_ns = t;
  p.sequence = sequence;
  p.x_m = x;
  p.y_m = y;
  p.yaw_rad = yaw;
  p.speed_mps = x;  // something that differs per sample
  p.valid = 1;
  return p;
}

class PoseAtTime : public ::testing::Test {
 protected:
  void SetUp() override {
    // 20 ms apart; yaw crosses from +3.0 to -3.0 rad: 0.2832 rad anticlockwise, not 6 clockwise.
    h_->samples[0] = sample(1000 * kMs, 0.0, 0.0, 3.0, 7);
    h_->samples[1] = sample(1020 * kMs, 1.0, 0.5, -3.0, 8);
    h_->samples[2] = sample(1040 * kMs, 2.0, 1.5, -2.9, 9);
    h_->count = 3;
    h_->stamp_ns = 1040 * kMs;
  }
  std::unique_ptr<msg::PoseHistory> h_ = std::make_unique<msg::PoseHistory>();
  msg::LocalPose out_;
};

TEST_F(PoseAtTime, InterpolatesLinearlyInXAndY) {
  ASSERT_EQ(pose_at(*h_, 1030 * kMs, out_), PoseLookup::kInterpolated);
  EXPECT_DOUBLE_EQ(out_.x_m, 1.5);
  EXPECT_DOUBLE_EQ(out_.y_m, 1.0);
  EXPECT_NEAR(out_.yaw_rad, -2.95, 1e-12);
  EXPECT_DOUBLE_EQ(out_.speed_mps, 1.5);
  EXPECT_EQ(out_.stamp_ns, 1030 * kMs);
}

TEST_F(PoseAtTime, YawTakesTheShortArcAcrossPi) {
  const double arc = 2.0 * std::numbers::pi - 6.0;  // 0.28319 rad from +3.0 round to -3.0
  ASSERT_EQ(pose_at(*h_, 1005 * kMs, out_), PoseLookup::kInterpolated);  // a quarter of the way
  EXPECT_NEAR(out_.yaw_rad, 3.0 + 0.25 * arc, 1e-12);
  EXPECT_DOUBLE_EQ(out_.x_m, 0.25);
  ASSERT_EQ(pose_at(*h_, 1015 * kMs, out_), PoseLookup::kInterpolated);  // past +pi: wrapped
  EXPECT_NEAR(out_.yaw_rad, 3.0 + 0.75 * arc - 2.0 * std::numbers::pi, 1e-12);
  EXPECT_LT(out_.yaw_rad, -3.0);
  // The fields that are not interpolated come from the nearer sample.
  EXPECT_EQ(out_.sequence, 8u);
  ASSERT_EQ(pose_at(*h_, 1004 * kMs, out_), PoseLookup::kInterpolated);
  EXPECT_EQ(out_.sequence, 7u);
}

TEST_F(PoseAtTime, ASampleStampGivesTheSampleItself) {
  for (std::uint32_t i = 0; i < h_->count; ++i) {
    const rcs::Nanos t = h_->samples[i].stamp_ns;
    ASSERT_EQ(pose_at(*h_, t, out_), PoseLookup::kExact) << i;
    EXPECT_EQ(std::memcmp(&out_, &h_->samples[i], sizeof out_), 0) << i;
  }
}

TEST_F(PoseAtTime, OutsideTheHistoryThereIsNoAnswerAndOutIsUntouched) {
  out_.x_m = 42.0;
  EXPECT_EQ(pose_at(*h_, 999 * kMs, out_), PoseLookup::kBeforeHistory);
  EXPECT_EQ(pose_at(*h_, 1041 * kMs, out_), PoseLookup::kAfterHistory);
  EXPECT_EQ(out_.x_m, 42.0);
  // Within the tolerance past the newest: the newest sample.
  EXPECT_EQ(pose_at(*h_, 1070 * kMs, out_, 40 * kMs), PoseLookup::kExact);
  EXPECT_EQ(out_.sequence, 9u);
  EXPECT_EQ(pose_at(*h_, 1081 * kMs, out_, 40 * kMs), PoseLookup::kAfterHistory);
  h_->count = 0;
  EXPECT_EQ(pose_at(*h_, 1020 * kMs, out_), PoseLookup::kEmpty);
}

TEST_F(PoseAtTime, AFullHistoryIsSearchedToItsOldestSample) {
  for (std::uint32_t i = 0; i < msg::kPoseHistoryLength; ++i)
    h_->samples[i] = sample((2000 + 20 * i) * kMs, 0.1 * i, -0.2 * i, 0.0, i);
  h_->count = static_cast<std::uint32_t>(msg::kPoseHistoryLength);
  ASSERT_EQ(pose_at(*h_, 2010 * kMs, out_), PoseLookup::kInterpolated);
  EXPECT_NEAR(out_.x_m, 0.05, 1e-12);
  EXPECT_NEAR(out_.y_m, -0.1, 1e-12);
  ASSERT_EQ(pose_at(*h_, (2000 + 20 * 31 - 5) * kMs, out_), PoseLookup::kInterpolated);
  EXPECT_NEAR(out_.x_m, 3.1 - 0.025, 1e-12);
}

}  // namespace
}  // namespace traverse::perception
