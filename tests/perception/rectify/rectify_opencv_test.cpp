// The board rectifier (perception/rectify) against OpenCV 4.6 on the host (paper section 3.1.1;
// docs/stereo.md "Rectification on the boards"): on the fixture calibration (tests/fixtures/stereo)
// and on calibrations sim/camera/calibration_writer writes, R1 R2 P1 P2 Q equal
// cv::stereoRectify's, the maps equal cv::initUndistortRectifyMap's within 0.05 px (float maps)
// and are the same CV_16SC2 tables, the remapped images are within 1 grey level of cv::remap's,
// and the CameraModel equals StereoRectifier's. Host-only (OpenCV).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "perception/rectify/map_rectify_stage.hpp"
#include "perception/stereo/stereo_rectifier.hpp"
#include "sim/camera/calibration_writer.hpp"
#include "tests/support/temp_dir.hpp"

namespace traverse::perception {
namespace {

const std::string kFixtures = std::string(TRAVERSE_SOURCE_DIR) + "/tests/fixtures/stereo/";

// Tolerances, stated once. Matrices: OpenCV keeps the undistorted grid points that set the zoom in
// float, and its zoom and ours differ by about 2e-8 of themselves (1e-5 px of focal length);
// relative to the entry, plus the same absolute. Maps: the float maps differ from OpenCV's by the
// 1/32-pixel quantisation (at most 1/64 px per axis) plus that 2e-8; at most 1 in 2,000 of the
// fixed-point entries lands on the other side of a 1/64-pixel boundary. Images: where the entries
// agree, one grey level (our weights are the exact products of the 1/32 fractions, cv::remap's are
// a rounded table); where they differ by 1/32 px, up to 1/32 of a black-white edge, 8 levels.
constexpr double kMatrixTolerance = 1e-7;
constexpr double kMapTolerancePx = 0.05;
constexpr double kGreyTolerance = 1.0;
constexpr double kGreyToleranceAtTies = 8.0;

struct OpenCvRectification {
  cv::Mat r1, r2, p1, p2, q;
  cv::Mat m[2], d[2];
  cv::Size size;
};

OpenCvRectification opencv_rectify(const std::string& path, double alpha) {
  cv::FileStorage fs(path, cv::FileStorage::READ);
  OpenCvRectification o;
  cv::Mat r, t;
  fs["M1"] >> o.m[0];
  fs["D1"] >> o.d[0];
  fs["M2"] >> o.m[1];
  fs["D2"] >> o.d[1];
  fs["R"] >> r;
  fs["T"] >> t;
  o.size = cv::Size(static_cast<int>(fs["image_width"]), static_cast<int>(fs["image_height"]));
  cv::stereoRectify(o.m[0], o.d[0], o.m[1], o.d[1], o.size, r, t, o.r1, o.r2, o.p1, o.p2, o.q,
                    cv::CALIB_ZERO_DISPARITY, alpha, o.size);
  return o;
}

void expect_same(const double* ours, const cv::Mat& theirs, const char* what) {
  ASSERT_EQ(theirs.type(), CV_64F);
  for (int i = 0; i < static_cast<int>(theirs.total()); ++i) {
    const double expected = theirs.at<double>(i / theirs.cols, i % theirs.cols);
    EXPECT_NEAR(ours[i], expected, kMatrixTolerance * (1.0 + std::fabs(expected)))
        << what << "[" << i << "]";
  }
}

// Everything this file checks, for one calibration file and one alpha.
void check_against_opencv(const std::string& path, double alpha, const cv::Mat* images) {
  SCOPED_TRACE(path + " alpha " + std::to_string(alpha));
  MapRectifyStage stage;
  rectify::CalibrationError error;
  ASSERT_TRUE(stage.open(path, error, alpha)) << error.to_string();
  const OpenCvRectification o = opencv_rectify(path, alpha);
  const rectify::Rectification& r = stage.rectification();
  expect_same(r.rotation[0].data(), o.r1, "R1");
  expect_same(r.rotation[1].data(), o.r2, "R2");
  expect_same(r.projection[0].data(), o.p1, "P1");
  expect_same(r.projection[1].data(), o.p2, "P2");
  expect_same(r.q.data(), o.q, "Q");

  for (int side = 0; side < 2; ++side) {
    const cv::Mat& rk = side == 0 ? o.r1 : o.r2;
    const cv::Mat& pk = side == 0 ? o.p1 : o.p2;
    cv::Mat fx, fy, m16, f16;
    cv::initUndistortRectifyMap(o.m[side], o.d[side], rk, pk, o.size, CV_32FC1, fx, fy);
    cv::initUndistortRectifyMap(o.m[side], o.d[side], rk, pk, o.size, CV_16SC2, m16, f16);
    const rectify::RectifyMap& map = stage.map(side);
    double worst = 0.0;
    long differing = 0, compared = 0;
    cv::Mat same_entry(o.size, CV_8UC1, cv::Scalar(0));
    for (int v = 0; v < o.size.height; ++v) {
      for (int u = 0; u < o.size.width; ++u) {
        const float ex = fx.at<float>(v, u), ey = fy.at<float>(v, u);
        // Only where the raw pixel is on or near the image: far outside, OpenCV's own paths
        // disagree (its scalar tail wraps int16, its vector path saturates), and nothing is
        // sampled there.
        if (std::fabs(ex) > 4.0 * o.size.width || std::fabs(ey) > 4.0 * o.size.height)
          continue;
        const std::size_t i = static_cast<std::size_t>(v) * o.size.width + u;
        const double ours_x = map.xy[2 * i] + (map.fraction[i] & 31) / 32.0;
        const double ours_y = map.xy[2 * i + 1] + (map.fraction[i] >> 5) / 32.0;
        worst = std::max({worst, std::fabs(ours_x - ex), std::fabs(ours_y - ey)});
        const cv::Vec2s theirs = m16.at<cv::Vec2s>(v, u);
        if (theirs[0] != map.xy[2 * i] || theirs[1] != map.xy[2 * i + 1] ||
            f16.at<std::uint16_t>(v, u) != map.fraction[i])
          ++differing;
        else
          same_entry.at<std::uint8_t>(v, u) = 255;
        ++compared;
      }
    }
    std::printf("side %d: worst map difference %.4f px; %ld of %ld CV_16SC2 entries differ\n", side,
                worst, differing, compared);
    EXPECT_LT(worst, kMapTolerancePx) << "side " << side;
    EXPECT_GT(compared, o.size.area() / 2);
    // Rounding ties aside, the fixed-point tables are OpenCV's.
    EXPECT_LE(differing, compared / 2000) << "side " << side;

    if (images != nullptr) {
      cv::Mat expected;
      cv::remap(images[side], expected, m16, f16, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
      ASSERT_TRUE(stage.rectify(GreyView{images[0].data, images[0].cols, images[0].rows,
                                         static_cast<int>(images[0].step[0])},
                                GreyView{images[1].data, images[1].cols, images[1].rows,
                                         static_cast<int>(images[1].step[0])}));
      const GreyView out = side == 0 ? stage.left() : stage.right();
      const cv::Mat ours(out.height, out.width, CV_8UC1, const_cast<std::uint8_t*>(out.data),
                         static_cast<std::size_t>(out.stride));
      cv::Mat diff;
      cv::absdiff(ours, expected, diff);
      double max_diff = 0.0, max_diff_same = 0.0;
      cv::minMaxLoc(diff, nullptr, &max_diff);
      cv::minMaxLoc(diff, nullptr, &max_diff_same, nullptr, nullptr, same_entry);
      std::printf(
          "side %d: remap within %.0f grey levels of cv::remap (%.0f where the map entries "
          "are the same)\n",
          side, max_diff, max_diff_same);
      EXPECT_LE(max_diff_same, kGreyTolerance) << "side " << side;
      EXPECT_LE(max_diff, kGreyToleranceAtTies) << "side " << side;
    }
  }

  // The reprojection's camera is StereoRectifier's.
  StereoRectifier rectifier;
  std::string why;
  ASSERT_TRUE(rectifier.open(path, RectifierOptions{1, alpha}, why)) << why;
  const CameraModel a = stage.camera(), b = rectifier.camera();
  EXPECT_NEAR(a.focal_px, b.focal_px, kMatrixTolerance * b.focal_px);
  EXPECT_NEAR(a.cx, b.cx, kMatrixTolerance * b.cx);
  EXPECT_NEAR(a.cy, b.cy, kMatrixTolerance * b.cy);
  EXPECT_NEAR(a.baseline_m, b.baseline_m, kMatrixTolerance * b.baseline_m);
  CameraModel loaded;
  ASSERT_TRUE(load_rectified_camera(path, loaded, error, alpha)) << error.to_string();
  EXPECT_EQ(loaded.focal_px, a.focal_px);
  EXPECT_EQ(loaded.baseline_m, a.baseline_m);
}

TEST(RectifyOpenCv, FixtureCalibrationMatches) {
  cv::Mat images[2] = {cv::imread(kFixtures + "left01.jpg", cv::IMREAD_GRAYSCALE),
                       cv::imread(kFixtures + "right01.jpg", cv::IMREAD_GRAYSCALE)};
  ASSERT_FALSE(images[0].empty());
  ASSERT_FALSE(images[1].empty());
  for (double alpha : {0.0, 0.5, 1.0, -1.0})
    check_against_opencv(kFixtures + "stereo_calibration.yml", alpha, images);
}

// The fixture rewritten by cv::FileStorage in its XML form reads to exactly the same numbers.
TEST(RectifyOpenCv, XmlFormOfTheFixtureReadsTheSame) {
  test::TempDir dir;
  const std::string xml = (dir.path() / "calib.xml").string();
  {
    cv::FileStorage in(kFixtures + "stereo_calibration.yml", cv::FileStorage::READ);
    cv::FileStorage out(xml, cv::FileStorage::WRITE);
    ASSERT_TRUE(out.isOpened());
    out << "image_width" << static_cast<int>(in["image_width"]) << "image_height"
        << static_cast<int>(in["image_height"]);
    for (const char* key : {"M1", "D1", "M2", "D2", "R", "T", "E", "F"}) {
      cv::Mat m;
      in[key] >> m;
      out << key << m;
    }
    out << "pairs" << 13 << "note"
        << "rewritten as XML";
  }
  rectify::StereoCalibration from_xml, from_yaml;
  rectify::CalibrationError error;
  ASSERT_TRUE(rectify::load_stereo_calibration(xml, from_xml, error)) << error.to_string();
  ASSERT_TRUE(
      rectify::load_stereo_calibration(kFixtures + "stereo_calibration.yml", from_yaml, error));
  EXPECT_EQ(from_xml.width, from_yaml.width);
  EXPECT_EQ(from_xml.height, from_yaml.height);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(from_xml.camera[k].matrix, from_yaml.camera[k].matrix);
    EXPECT_EQ(from_xml.camera[k].distortion, from_yaml.camera[k].distortion);
  }
  EXPECT_EQ(from_xml.rotation, from_yaml.rotation);
  EXPECT_EQ(from_xml.translation, from_yaml.translation);
  check_against_opencv(xml, 0.0, nullptr);
}

TEST(RectifyOpenCv, SimulatorCalibrationsMatch) {
  test::TempDir dir;
  // The default rig (no distortion) and one with barrel distortion at another size.
  sim::CameraRigConfig distorted = sim::default_camera_rig();
  distorted.width = 320;
  distorted.height = 240;
  distorted.k1 = -0.12;
  distorted.k2 = 0.03;
  const sim::CameraRigConfig rigs[] = {sim::default_camera_rig(), distorted};
  int n = 0;
  for (const sim::CameraRigConfig& config : rigs) {
    const sim::CameraRig rig(config);
    for (std::size_t eye = 0; eye < sim::kEyeCount; ++eye) {
      const std::string path = (dir.path() / ("calib" + std::to_string(n++) + ".yml")).string();
      std::string error;
      ASSERT_TRUE(sim::write_stereo_calibration(rig, eye, path, error)) << error;
      // A textured pair of the calibrated size, so the remap is checked too.
      cv::Mat images[2];
      for (cv::Mat& image : images) {
        image.create(config.height, config.width, CV_8UC1);
        cv::randu(image, 0, 255);
        cv::GaussianBlur(image, image, cv::Size(5, 5), 1.5);
      }
      check_against_opencv(path, 0.0, images);
    }
  }
}

// The simulator's own calibration (distortion-free pinholes, parallel, centred): the camera
// MapRectifyStage derives from the file is the one the lockstep runner takes from the rig
// (sim/runner/closed_loop.cpp: focal, cx, cy, baseline), the maps are the identity, and the
// rectified images are the grabbed ones byte for byte. So the vehicle image may take its
// intrinsics from the calibration file and rectify simulator frames with no change.
TEST(RectifyOpenCv, SimulatorCalibrationGivesTheRigsCameraAndIdentityMaps) {
  test::TempDir dir;
  const sim::CameraRig rig;
  for (std::size_t eye = 0; eye < sim::kEyeCount; ++eye) {
    const std::string path = (dir.path() / ("eye" + std::to_string(eye) + ".yml")).string();
    std::string why;
    ASSERT_TRUE(sim::write_stereo_calibration(rig, eye, path, why)) << why;
    MapRectifyStage stage;
    rectify::CalibrationError error;
    ASSERT_TRUE(stage.open(path, error)) << error.to_string();
    const CameraModel camera = stage.camera();
    std::printf("eye %zu: f %.17g (rig %.17g), cx %.17g, cy %.17g, baseline %.17g\n", eye,
                camera.focal_px, rig.focal_px(), camera.cx, camera.cy, camera.baseline_m);
    EXPECT_NEAR(camera.focal_px, rig.focal_px(), 1e-12 * rig.focal_px());
    EXPECT_NEAR(camera.cx, rig.cx(), 1e-12 * rig.cx());
    EXPECT_NEAR(camera.cy, rig.cy(), 1e-12 * rig.cy());
    EXPECT_NEAR(camera.baseline_m, rig.config().eyes[eye].baseline_m, 1e-15);
    EXPECT_TRUE(stage.keeps_geometry());
    cv::Mat images[2];
    for (cv::Mat& image : images) {
      image.create(rig.height(), rig.width(), CV_8UC1);
      cv::randu(image, 0, 256);
    }
    ASSERT_TRUE(stage.rectify(GreyView{images[0].data, images[0].cols, images[0].rows,
                                       static_cast<int>(images[0].step[0])},
                              GreyView{images[1].data, images[1].cols, images[1].rows,
                                       static_cast<int>(images[1].step[0])}));
    for (int side = 0; side < 2; ++side) {
      const GreyView out = side == 0 ? stage.left() : stage.right();
      const cv::Mat ours(out.height, out.width, CV_8UC1, const_cast<std::uint8_t*>(out.data),
                         static_cast<std::size_t>(out.stride));
      EXPECT_EQ(cv::countNonZero(ours != images[side]), 0) << "side " << side;
    }
  }
}

}  // namespace
}  // namespace traverse::perception
