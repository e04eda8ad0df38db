// The matcher on a real pair with ground truth: Middlebury 2006 "Aloe" (as shipped in OpenCV's
// sample data; tests/fixtures/stereo/README.md). At a third of full size, the fraction of our
// valid pixels within 1 px of the truth, and how many pixels are valid, are printed and held to
// stated floors. Host-only (OpenCV reads and scales the images; the matcher itself does not use
// it).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "perception/stereo/disparity_matcher.hpp"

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

}  // namespace
}  // namespace traverse::perception
