// Rectification from an OpenCV stereo calibration (paper section 3.1.1): the fixture calibration
// loads, chessboard corners seen by both cameras land on the same rows after rectification (and
// did not before), rectify() allocates nothing, and bad files and frames are refused with reasons.
// Host-only (OpenCV). Fixtures: tests/fixtures/stereo/README.md.
#include "perception/stereo/stereo_rectifier.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tests/support/alloc_guard.hpp"
#include "tests/support/temp_dir.hpp"

namespace traverse::perception {
namespace {

const std::string kFixtures = std::string(TRAVERSE_SOURCE_DIR) + "/tests/fixtures/stereo/";
const cv::Size kBoard(9, 6);

ImageView view_of(const cv::Mat& m) {
  return {m.data, m.cols, m.rows, static_cast<int>(m.step[0]), m.channels()};
}

cv::Mat header_of(const ImageView& v) {
  return cv::Mat(v.height, v.width, CV_8UC1, const_cast<std::uint8_t*>(v.data),
                 static_cast<std::size_t>(v.stride));
}

// Mean |y_left - y_right| over corresponding corners; negative when a board is not found.
double row_error(const cv::Mat& left, const cv::Mat& right) {
  std::vector<cv::Point2f> a, b;
  if (!cv::findChessboardCorners(left, kBoard, a) || !cv::findChessboardCorners(right, kBoard, b))
    return -1.0;
  // Both cameras see the board the same way up, so corners correspond index by index.
  double sum = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i)
    sum += std::fabs(a[i].y - b[i].y);
  return sum / static_cast<double>(a.size());
}

TEST(StereoRectifier, CalibrationLoads) {
  StereoRectifier rectifier;
  std::string error;
  ASSERT_TRUE(rectifier.open(kFixtures + "stereo_calibration.yml", {}, error)) << error;
  EXPECT_TRUE(rectifier.ready());
  EXPECT_EQ(rectifier.width(), 640);
  EXPECT_EQ(rectifier.height(), 480);
  const CameraModel camera = rectifier.camera();
  // The sample cameras: f about 535 px, 3.3 board squares apart (the fixture's unit).
  EXPECT_NEAR(camera.focal_px, 535.0, 60.0);
  EXPECT_NEAR(camera.baseline_m, 3.33, 0.2);
  // Q reprojects as Z = f B / d: Q(3,2) = -1 / Tx = 1 / B, Q(2,3) = f.
  EXPECT_NEAR(rectifier.q()[11], camera.focal_px, 1e-9);
  EXPECT_NEAR(rectifier.q()[14], 1.0 / camera.baseline_m, 1e-9);
  std::printf("rectified f %.2f px, cx %.2f, cy %.2f, baseline %.4f squares\n", camera.focal_px,
              camera.cx, camera.cy, camera.baseline_m);
}

TEST(StereoRectifier, ChessboardRowsAlignAfterRectification) {
  StereoRectifier rectifier;
  std::string error;
  ASSERT_TRUE(rectifier.open(kFixtures + "stereo_calibration.yml", {}, error)) << error;
  for (const char* pair : {"01", "03"}) {
    const cv::Mat left = cv::imread(kFixtures + "left" + pair + ".jpg", cv::IMREAD_GRAYSCALE);
    const cv::Mat right = cv::imread(kFixtures + "right" + pair + ".jpg", cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(left.empty());
    ASSERT_FALSE(right.empty());
    const double before = row_error(left, right);
    ASSERT_TRUE(rectifier.rectify(view_of(left), view_of(right)));
    const double after = row_error(header_of(rectifier.left()), header_of(rectifier.right()));
    std::printf("pair %s: mean |y_left - y_right| %.3f px raw, %.3f px rectified\n", pair, before,
                after);
    ASSERT_GE(before, 0.0);
    ASSERT_GE(after, 0.0) << "board lost after rectification";
    EXPECT_LT(after, 1.0);
    EXPECT_GT(before, 2.0 * after);
  }
}

TEST(StereoRectifier, RectifyAllocatesNothing) {
  ASSERT_TRUE(test::allocation_counting_active());
  StereoRectifier rectifier;
  std::string error;
  ASSERT_TRUE(rectifier.open(kFixtures + "stereo_calibration.yml", {}, error)) << error;
  const cv::Mat left = cv::imread(kFixtures + "left01.jpg", cv::IMREAD_GRAYSCALE);
  const cv::Mat right = cv::imread(kFixtures + "right01.jpg", cv::IMREAD_GRAYSCALE);
  const std::uint8_t* out = rectifier.left().data;
  bool ok = true;
  const std::uint64_t n = test::allocations_in_steady_state(
      2, 10, [&] { ok = rectifier.rectify(view_of(left), view_of(right)) && ok; });
  EXPECT_TRUE(ok);
  EXPECT_EQ(n, 0u);
  EXPECT_EQ(rectifier.left().data, out);  // the same preallocated image every time
}

// Our remap against cv::remap on the same maps: within one grey level everywhere.
TEST(StereoRectifier, RemapMatchesOpenCv) {
  for (int channels : {1, 3}) {
    StereoRectifier rectifier;
    std::string error;
    ASSERT_TRUE(rectifier.open(kFixtures + "stereo_calibration.yml", {channels, 0.0}, error));
    const int flag = channels == 1 ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR;
    const cv::Mat left = cv::imread(kFixtures + "left03.jpg", flag);
    const cv::Mat right = cv::imread(kFixtures + "right03.jpg", flag);
    ASSERT_TRUE(rectifier.rectify(view_of(left), view_of(right)));

    cv::FileStorage fs(kFixtures + "stereo_calibration.yml", cv::FileStorage::READ);
    cv::Mat m1, d1, m2, d2, r, t, r1, r2, p1, p2, q, map1, map2, expected;
    fs["M1"] >> m1;
    fs["D1"] >> d1;
    fs["M2"] >> m2;
    fs["D2"] >> d2;
    fs["R"] >> r;
    fs["T"] >> t;
    cv::stereoRectify(m1, d1, m2, d2, left.size(), r, t, r1, r2, p1, p2, q,
                      cv::CALIB_ZERO_DISPARITY, 0.0, left.size());
    const ImageView outs[2] = {rectifier.left(), rectifier.right()};
    const cv::Mat* ins[2] = {&left, &right};
    for (int i = 0; i < 2; ++i) {
      cv::initUndistortRectifyMap(i == 0 ? m1 : m2, i == 0 ? d1 : d2, i == 0 ? r1 : r2,
                                  i == 0 ? p1 : p2, left.size(), CV_16SC2, map1, map2);
      cv::remap(*ins[i], expected, map1, map2, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
      const cv::Mat ours(outs[i].height, outs[i].width, channels == 1 ? CV_8UC1 : CV_8UC3,
                         const_cast<std::uint8_t*>(outs[i].data),
                         static_cast<std::size_t>(outs[i].stride));
      cv::Mat diff;
      cv::absdiff(ours, expected, diff);
      double max_diff = 0.0;
      cv::minMaxLoc(diff.reshape(1), nullptr, &max_diff);
      EXPECT_LE(max_diff, 1.0) << "camera " << i << ", " << channels << " channels";
    }
  }
}

TEST(StereoRectifier, ColourFramesToo) {
  StereoRectifier rectifier;
  std::string error;
  ASSERT_TRUE(rectifier.open(kFixtures + "stereo_calibration.yml", {3, 0.0}, error)) << error;
  const cv::Mat left = cv::imread(kFixtures + "left01.jpg", cv::IMREAD_COLOR);
  const cv::Mat right = cv::imread(kFixtures + "right01.jpg", cv::IMREAD_COLOR);
  ASSERT_TRUE(rectifier.rectify(view_of(left), view_of(right)));
  EXPECT_EQ(rectifier.left().channels, 3);
  EXPECT_EQ(rectifier.left_grey().data, nullptr);  // the matcher wants grey
  // A grey frame is refused by a colour rectifier.
  const cv::Mat grey = cv::imread(kFixtures + "left01.jpg", cv::IMREAD_GRAYSCALE);
  EXPECT_FALSE(rectifier.rectify(view_of(grey), view_of(grey)));
}

TEST(StereoRectifier, BadFilesAndFramesAreRefused) {
  test::TempDir dir;
  StereoRectifier rectifier;
  std::string error;
  EXPECT_FALSE(rectifier.open("/nonexistent/calib.yml", {}, error));
  EXPECT_EQ(error,
            "/nonexistent/calib.yml: cannot open calibration file (cannot open file (No such file "
            "or directory))");
  EXPECT_FALSE(rectifier.ready());

  // OpenCV's own stereo_calib.xml is an image list, not a calibration.
  const std::string list = kFixtures + "stereo_calib.xml";
  EXPECT_FALSE(rectifier.open(list, {}, error));
  EXPECT_EQ(error, list + ": missing matrix M1");

  cv::FileStorage original(kFixtures + "stereo_calibration.yml", cv::FileStorage::READ);
  cv::Mat m1, d1, m2, d2, r, t;
  original["M1"] >> m1;
  original["D1"] >> d1;
  original["M2"] >> m2;
  original["D2"] >> d2;
  original["R"] >> r;
  original["T"] >> t;
  const std::string no_t = (dir.path() / "no_t.yml").string();
  {
    cv::FileStorage fs(no_t, cv::FileStorage::WRITE);
    fs << "image_width" << 640 << "image_height" << 480 << "M1" << m1 << "D1" << d1 << "M2" << m2
       << "D2" << d2 << "R" << r;
  }
  EXPECT_FALSE(rectifier.open(no_t, {}, error));
  EXPECT_EQ(error, no_t + ": missing matrix T");
  const std::string no_size = (dir.path() / "no_size.yml").string();
  {
    cv::FileStorage fs(no_size, cv::FileStorage::WRITE);
    fs << "M1" << m1 << "D1" << d1 << "M2" << m2 << "D2" << d2 << "R" << r << "T" << t;
  }
  EXPECT_FALSE(rectifier.open(no_size, {}, error));
  EXPECT_EQ(error, no_size + ": image_width and image_height must be given, 1..8192");
  const std::string bad_d = (dir.path() / "bad_d.yml").string();
  {
    cv::FileStorage fs(bad_d, cv::FileStorage::WRITE);
    fs << "image_width" << 640 << "image_height" << 480 << "M1" << m1 << "D1"
       << cv::Mat::zeros(1, 3, CV_64F) << "M2" << m2 << "D2" << d2 << "R" << r << "T" << t;
  }
  EXPECT_FALSE(rectifier.open(bad_d, {}, error));
  EXPECT_EQ(error, bad_d + ": matrix D1 must have 4, 5, 8, 12 or 14 coefficients (got 3)");

  ASSERT_TRUE(rectifier.open(kFixtures + "stereo_calibration.yml", {}, error)) << error;
  const cv::Mat small(240, 320, CV_8UC1, cv::Scalar(0));
  EXPECT_FALSE(rectifier.rectify(view_of(small), view_of(small)));
}

}  // namespace
}  // namespace traverse::perception
