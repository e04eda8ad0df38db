// The matchers on a real pair with ground truth: Middlebury 2006 "Aloe" (as shipped in OpenCV's
// sample data; tests/fixtures/stereo/README.md). At a third of full size, the fraction of the
// block matcher's valid pixels within 1 px of the truth, and how many pixels are valid, are
// printed and held to stated floors; the semi-global matcher's bad-2 with invalid pixels counted
// as bad must be within 1 point of StereoSGBM's best of block sizes 3, 5, 7 (P1 = 8 b^2, P2 =
// 32 b^2, MODE_SGBM and MODE_HH; issue 31). Host-only (OpenCV reads and scales the images and is
// the peer; our matchers do not use it).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "perception/stereo/disparity_matcher.hpp"
#include "perception/stereo/sgm_matcher.hpp"

namespace traverse::perception {
namespace {

const std::string kFixtures = std::string(TRAVERSE_SOURCE_DIR) + "/tests/fixtures/stereo/";

// Middlebury 2006 full-size ground truth stores the disparity in full-size pixels as the grey
// value, 0 meaning unknown. At a third of the size every disparity is a third as large.
constexpr int kScale = 3;
constexpr double kGtUnitsPerPixel = 1.0 * kScale;

GreyView view_of(const cv::Mat& m) {
  return {m.data, m.cols, m.rows, static_cast<int>(m.step[0])};
}

TEST(Middlebury, AloeAtAThirdOfFullSize) {
  cv::setNumThreads(0);
  const cv::Mat left_full = cv::imread(kFixtures + "aloeL.jpg", cv::IMREAD_GRAYSCALE);
  const cv::Mat right_full = cv::imread(kFixtures + "aloeR.jpg", cv::IMREAD_GRAYSCALE);
  const cv::Mat truth_full = cv::imread(kFixtures + "aloeGT.png", cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(left_full.empty());
  ASSERT_FALSE(right_full.empty());
  ASSERT_EQ(truth_full.size(), left_full.size());
  const cv::Size size(left_full.cols / kScale, left_full.rows / kScale);
  cv::Mat left, right, truth;
  cv::resize(left_full, left, size, 0, 0, cv::INTER_AREA);
  cv::resize(right_full, right, size, 0, 0, cv::INTER_AREA);
  cv::resize(truth_full, truth, size, 0, 0, cv::INTER_NEAREST);
  double max_truth = 0.0;
  cv::minMaxLoc(truth, nullptr, &max_truth);
  std::printf("aloe %dx%d, largest true disparity %.1f px\n", size.width, size.height,
              max_truth / kGtUnitsPerPixel);

  MatcherParams params;
  params.num_disparities = 96;
  params.window_size = 9;
  DisparityMatcher matcher(size.width, size.height, params);
  ASSERT_TRUE(matcher.ready()) << matcher.why();
  cv::Mat disparity(size, CV_16SC1);
  MatchStats stats;
  ASSERT_EQ(matcher.match(view_of(left), view_of(right),
                          {disparity.ptr<std::int16_t>(), size.width, size.height,
                           static_cast<int>(disparity.step[0] / 2)},
                          &stats),
            MatchStatus::kOk);

  int known = 0, valid = 0, within_1px = 0;
  const int x_lo = params.num_disparities - 1 + params.window_size / 2;
  for (int y = 0; y < size.height; ++y) {
    for (int x = x_lo; x < size.width; ++x) {
      const int t = truth.at<std::uint8_t>(y, x);
      if (t == 0)
        continue;
      ++known;
      const std::int16_t d = disparity.at<std::int16_t>(y, x);
      if (d == kInvalidDisparity)
        continue;
      ++valid;
      const double error =
          std::fabs(d / static_cast<double>(kDisparityScale) - t / kGtUnitsPerPixel);
      within_1px += error <= 1.0;
    }
  }
  const double good = static_cast<double>(within_1px) / valid;
  const double density = static_cast<double>(valid) / known;
  std::printf(
      "aloe: %d pixels with truth, %d valid (%.1f%%), %.1f%% of valid within 1 px; "
      "rejected: %d low texture, %d not unique, %d left-right\n",
      known, valid, 100.0 * density, 100.0 * good, stats.low_texture, stats.not_unique,
      stats.lr_inconsistent);
  EXPECT_GT(good, 0.90);
  EXPECT_GT(density, 0.50);
}

struct Aloe {
  cv::Mat left, right, truth;
};
Aloe aloe_third() {
  Aloe a;
  const cv::Mat l = cv::imread(kFixtures + "aloeL.jpg", cv::IMREAD_GRAYSCALE);
  const cv::Mat r = cv::imread(kFixtures + "aloeR.jpg", cv::IMREAD_GRAYSCALE);
  const cv::Mat t = cv::imread(kFixtures + "aloeGT.png", cv::IMREAD_GRAYSCALE);
  EXPECT_FALSE(l.empty() || r.empty() || t.empty());
  const cv::Size size(l.cols / kScale, l.rows / kScale);
  cv::resize(l, a.left, size, 0, 0, cv::INTER_AREA);
  cv::resize(r, a.right, size, 0, 0, cv::INTER_AREA);
  cv::resize(t, a.truth, size, 0, 0, cv::INTER_NEAREST);
  return a;
}

// Over every pixel with truth: the share that has no disparity or one more than 2 px off, and the
// share of the valid ones more than 2 px off. Disparities below 0 are invalid (ours and OpenCV's).
struct Bad2 {
  double all = 0.0, valid = 0.0, density = 0.0;
};
Bad2 bad2(const cv::Mat& disparity, const cv::Mat& truth) {
  long known = 0, valid = 0, bad = 0;
  for (int y = 0; y < truth.rows; ++y) {
    for (int x = 0; x < truth.cols; ++x) {
      const int t = truth.at<std::uint8_t>(y, x);
      if (t == 0)
        continue;
      ++known;
      const std::int16_t d = disparity.at<std::int16_t>(y, x);
      if (d < 0)
        continue;
      ++valid;
      bad += std::fabs(d / static_cast<double>(kDisparityScale) - t / kGtUnitsPerPixel) > 2.0;
    }
  }
  Bad2 b;
  b.all = 100.0 * static_cast<double>(bad + known - valid) / static_cast<double>(known);
  b.valid = 100.0 * static_cast<double>(bad) / static_cast<double>(valid);
  b.density = 100.0 * static_cast<double>(valid) / static_cast<double>(known);
  return b;
}

TEST(Middlebury, SemiGlobalMatcherWithinOnePointOfStereoSgbmsBest) {
  cv::setNumThreads(0);
  const Aloe a = aloe_third();
  constexpr int kDisparities = 96;
  MatcherParams params;
  params.method = MatcherMethod::kSemiGlobal;
  params.num_disparities = kDisparities;
  params.subpixel = SubpixelFit::kParabola;
  SgmMatcher sgm(a.left.cols, a.left.rows, params);
  ASSERT_TRUE(sgm.ready()) << sgm.why();
  cv::Mat ours(a.left.size(), CV_16SC1);
  ASSERT_EQ(sgm.match(view_of(a.left), view_of(a.right),
                      {ours.ptr<std::int16_t>(), ours.cols, ours.rows,
                       static_cast<int>(ours.step[0] / 2)}),
            MatchStatus::kOk);
  const Bad2 mine = bad2(ours, a.truth);
  std::printf(
      "aloe %dx%d: ours sgm bad-2 %.2f %% (invalid as bad), %.2f %% of valid, %.1f %% dense\n",
      a.left.cols, a.left.rows, mine.all, mine.valid, mine.density);
  double best = 1e9;
  for (int mode : {cv::StereoSGBM::MODE_SGBM, cv::StereoSGBM::MODE_HH}) {
    for (int b : {3, 5, 7}) {
      const cv::Ptr<cv::StereoSGBM> sgbm =
          cv::StereoSGBM::create(0, kDisparities, b, 8 * b * b, 32 * b * b, 1, 31, 15, 0, 0, mode);
      cv::Mat out;
      sgbm->compute(a.left, a.right, out);
      const Bad2 peer = bad2(out, a.truth);
      std::printf(
          "  StereoSGBM %s b%d: bad-2 %.2f %% (invalid as bad), %.2f %% of valid, %.1f %% dense\n",
          mode == cv::StereoSGBM::MODE_HH ? "HH" : "SGBM", b, peer.all, peer.valid, peer.density);
      best = std::min(best, peer.all);
    }
  }
  EXPECT_LE(mine.all, best + 1.0);
  // Of its valid pixels it must not be worse either (the invalid ones must not hide its errors).
  EXPECT_LT(mine.valid, 5.0);
}

}  // namespace
}  // namespace traverse::perception
