// `traverse calibrate stereo` (tools/stereo_calibrate_command; docs/stereo.md "Calibrating a
// stereo pair"): on all 13 of OpenCV's stereo_calib pairs (opencv-doc, installed by
// toolchain/setup.sh) it gives the RMS errors and baseline recorded in
// tests/fixtures/stereo/README.md; on chessboard views the simulated rig renders at known poses
// it gives back the rig's focal length, principal point and baseline; the file it writes is read
// by the boards' rectifier; too few pairs, unreadable images and a list that is not one are
// refused naming the file.
#include "tools/stereo_calibrate_command.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "perception/rectify/stereo_calibration.hpp"
#include "sim/camera/chessboard_renderer.hpp"
#include "tests/support/temp_dir.hpp"

namespace traverse::tools {
namespace {

const std::string kOpenCvData = "/usr/share/doc/opencv-doc/examples/data/";
const std::string kFixtures = std::string(TRAVERSE_SOURCE_DIR) + "/tests/fixtures/stereo/";

// An image list in FileStorage's YAML form.
void write_list(const std::string& path, const std::vector<std::string>& names) {
  cv::FileStorage fs(path, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
  fs << "imagelist"
     << "[";
  for (const std::string& n : names)
    fs << n;
  fs << "]";
}

double norm(const std::array<double, 3>& t) {
  return std::sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
}

// The README's figures: with OpenCV's window "13 pairs, rms left 0.408 right 0.458 stereo 0.447
// px", "3.34 squares apart" (|T| = 3.3449 in the fixture file); with ours 0.245 0.354 0.318 px
// and 3.3351. Printed with three or four decimals, so within 0.0005; the run is deterministic,
// the tolerance only allows for another CPU's rounding.
TEST(StereoCalibrateCommand, OpenCvSamplePairsGiveTheRecordedCalibration) {
  ASSERT_TRUE(std::filesystem::exists(kOpenCvData + "stereo_calib.xml"))
      << "OpenCV's sample data is missing: toolchain/setup.sh installs opencv-doc";
  test::TempDir dir;
  StereoCalibrateOptions options;
  options.list = kOpenCvData + "stereo_calib.xml";
  options.out = (dir.path() / "calib.yml").string();
  options.cols = 9;
  options.rows = 6;
  options.square = 1.0;
  options.subpixel_half_window = 11;  // as OpenCV's sample, which made the fixture file
  std::ostringstream out, err;
  ASSERT_EQ(run_stereo_calibrate_command(options, out, err), 0) << err.str();
  std::printf("%s", out.str().c_str());
  EXPECT_NE(out.str().find("13 of 13 pairs used, 640x480 images"), std::string::npos);
  EXPECT_NE(out.str().find("left camera: rms 0.408 px"), std::string::npos);
  EXPECT_NE(out.str().find("right camera: rms 0.458 px"), std::string::npos);
  EXPECT_NE(out.str().find("stereo: rms 0.447 px, baseline 3.3449"), std::string::npos);
  EXPECT_NE(out.str().find("wrote " + options.out), std::string::npos);

  // The file is what the boards read, and holds the same numbers as the fixture calibration.
  perception::rectify::StereoCalibration ours, fixture;
  perception::rectify::CalibrationError error;
  ASSERT_TRUE(perception::rectify::load_stereo_calibration(options.out, ours, error))
      << error.to_string();
  ASSERT_TRUE(perception::rectify::load_stereo_calibration(kFixtures + "stereo_calibration.yml",
                                                           fixture, error));
  EXPECT_NEAR(norm(ours.translation), 3.3449, 0.0005);
  for (std::size_t k = 0; k < 2; ++k)
    for (std::size_t i = 0; i < 9; ++i)
      EXPECT_NEAR(ours.camera[k].matrix[i], fixture.camera[k].matrix[i], 1e-6);
  for (std::size_t i = 0; i < 3; ++i)
    EXPECT_NEAR(ours.translation[i], fixture.translation[i], 1e-6);

  // The library call gives the RMS figures as numbers.
  std::vector<std::pair<std::string, std::string>> pairs;
  std::string why;
  ASSERT_TRUE(read_image_list(options.list, pairs, why)) << why;
  ASSERT_EQ(pairs.size(), 13u);
  StereoCalibrationResult result;
  ASSERT_TRUE(calibrate_stereo(pairs, 9, 6, 1.0, 11, result, why)) << why;
  EXPECT_NEAR(result.camera[0].rms_px, 0.408, 0.0005);
  EXPECT_NEAR(result.camera[1].rms_px, 0.458, 0.0005);
  EXPECT_NEAR(result.rms_stereo_px, 0.447, 0.0005);
  EXPECT_EQ(result.pairs_used, 13);

  // The default window, from the corner spacing, fits the same pairs better (the README's second
  // set of figures): the corners move less than the 23-pixel window of the sample allowed.
  ASSERT_TRUE(calibrate_stereo(pairs, 9, 6, 1.0, 0, result, why)) << why;
  std::printf("automatic window: rms left %.3f right %.3f stereo %.3f px, baseline %.4f\n",
              result.camera[0].rms_px, result.camera[1].rms_px, result.rms_stereo_px,
              norm(result.translation));
  EXPECT_NEAR(result.camera[0].rms_px, 0.245, 0.0005);
  EXPECT_NEAR(result.camera[1].rms_px, 0.354, 0.0005);
  EXPECT_NEAR(result.rms_stereo_px, 0.318, 0.0005);
  EXPECT_NEAR(norm(result.translation), 3.3351, 0.0005);
}

// The two pairs in tests/fixtures/stereo are too few, and a pair without the board is skipped
// and reported.
TEST(StereoCalibrateCommand, TooFewPairsAndPairsWithoutTheBoard) {
  test::TempDir dir;
  const std::string list = (dir.path() / "two.yml").string();
  write_list(list, {kFixtures + "left01.jpg", kFixtures + "right01.jpg", kFixtures + "left03.jpg",
                    kFixtures + "right03.jpg"});
  StereoCalibrateOptions options;
  options.list = list;
  options.out = (dir.path() / "calib.yml").string();
  options.cols = 9;
  options.rows = 6;
  options.square = 0.025;
  std::ostringstream out, err;
  EXPECT_EQ(run_stereo_calibrate_command(options, out, err), 1);
  EXPECT_NE(err.str().find(list + ": only 2 of 2 pairs show the 9x6 board in both images; at "
                                  "least three are needed"),
            std::string::npos)
      << err.str();
  EXPECT_FALSE(std::filesystem::exists(options.out));

  // A blank pair among the 13 samples: skipped, named, and the other 13 used.
  const cv::Mat blank(480, 640, CV_8UC1, cv::Scalar(128));
  const std::string blank_left = (dir.path() / "blank_l.png").string();
  const std::string blank_right = (dir.path() / "blank_r.png").string();
  ASSERT_TRUE(cv::imwrite(blank_left, blank));
  ASSERT_TRUE(cv::imwrite(blank_right, blank));
  std::vector<std::pair<std::string, std::string>> pairs;
  std::string why;
  ASSERT_TRUE(read_image_list(kOpenCvData + "stereo_calib.xml", pairs, why)) << why;
  std::vector<std::string> names = {blank_left, blank_right};
  for (const auto& [l, r] : pairs) {
    names.push_back(l);
    names.push_back(r);
  }
  write_list(list, names);
  out.str("");
  err.str("");
  ASSERT_EQ(run_stereo_calibrate_command(options, out, err), 0) << err.str();
  EXPECT_NE(out.str().find("skipped pair " + blank_left + " " + blank_right +
                           " (board not found in both)"),
            std::string::npos)
      << out.str();
  EXPECT_NE(out.str().find("13 of 14 pairs used"), std::string::npos) << out.str();
  // --square 0.025: T in those units, 3.3351 squares of 25 mm (the automatic window).
  perception::rectify::StereoCalibration c;
  perception::rectify::CalibrationError error;
  ASSERT_TRUE(perception::rectify::load_stereo_calibration(options.out, c, error));
  EXPECT_NEAR(norm(c.translation), 3.3351 * 0.025, 0.0005 * 0.025);
}

TEST(StereoCalibrateCommand, BadInputIsRefusedNamingTheFile) {
  test::TempDir dir;
  StereoCalibrateOptions options;
  options.cols = 9;
  options.rows = 6;
  options.square = 1.0;
  options.out = (dir.path() / "calib.yml").string();
  std::ostringstream out, err;
  options.list = (dir.path() / "no_such_list.xml").string();
  EXPECT_EQ(run_stereo_calibrate_command(options, out, err), 1);
  EXPECT_NE(err.str().find("no_such_list.xml: cannot open the image list"), std::string::npos)
      << err.str();
  // The fixture folder's list names 13 pairs but holds 2: the first missing image is named.
  options.list = kFixtures + "stereo_calib.xml";
  err.str("");
  EXPECT_EQ(run_stereo_calibrate_command(options, out, err), 1);
  EXPECT_NE(err.str().find(kFixtures + "left02.jpg: cannot read the image"), std::string::npos)
      << err.str();
  // A calibration is no image list.
  options.list = kFixtures + "stereo_calibration.yml";
  err.str("");
  EXPECT_EQ(run_stereo_calibrate_command(options, out, err), 1);
  EXPECT_NE(err.str().find("stereo_calibration.yml: not an image list"), std::string::npos)
      << err.str();
  // Images of two sizes.
  const std::string list = (dir.path() / "mixed.yml").string();
  write_list(list, {kFixtures + "left01.jpg", kFixtures + "aloeL.jpg"});
  options.list = list;
  err.str("");
  EXPECT_EQ(run_stereo_calibrate_command(options, out, err), 1);
  EXPECT_NE(err.str().find("aloeL.jpg: 1282x1110 differs from the first image's 640x480"),
            std::string::npos)
      << err.str();
  // The boards read YAML and XML, so the command writes nothing else (FileStorage could write
  // JSON).
  options.out = (dir.path() / "calib.json").string();
  err.str("");
  EXPECT_EQ(run_stereo_calibrate_command(options, out, err), 1);
  EXPECT_NE(err.str().find("calib.json: the calibration is written as YAML (.yml, .yaml) or XML"),
            std::string::npos)
      << err.str();
}

// Known truth: the simulated rig's left eye sees a 9x6 board of 60 mm squares at 14 poses
// (0.9..1.6 m, tilted up to 30 degrees). Tolerances: focal length 0.5 % (1.8 px), principal
// point 1 px, baseline 0.5 % (0.6 mm), rotation between the cameras 0.2 degrees; this run
// recovers them about three times better (printed: f within 0.6 px, centre within 0.3 px,
// baseline within 0.1 mm, R within 0.06 degrees).
TEST(StereoCalibrateCommand, SimulatedChessboardGivesBackTheRig) {
  const sim::CameraRig rig;  // the default rig: 512x384, 70 degrees, no distortion
  const sim::Chessboard board{9, 6, 0.06};
  struct View {
    double x, y, z, tilt_x_deg, tilt_y_deg, roll_deg;
  };
  const View views[] = {
      {0.0, 0.0, 1.2, 0, 0, 0},          {-0.15, -0.1, 1.0, 20, -15, 5},
      {0.15, 0.1, 1.1, -20, 20, -5},     {0.1, -0.12, 1.4, 25, 10, 10},
      {-0.1, 0.12, 1.3, -25, -10, -8},   {0.0, 0.0, 0.9, 10, 30, 0},
      {0.0, 0.05, 1.0, -10, -30, 3},     {0.2, 0.0, 1.6, 30, 0, 15},
      {-0.2, 0.0, 1.5, -30, 5, -15},     {0.05, 0.15, 1.2, 15, -20, 20},
      {-0.05, -0.15, 1.2, -15, 20, -20}, {0.0, 0.0, 1.6, 0, 25, 0},
      {0.1, 0.05, 0.95, 5, -25, 8},      {-0.12, 0.08, 1.1, 28, 12, -4},
  };
  test::TempDir dir;
  std::vector<std::string> names;
  const double deg = sim::kRadiansPerDegree;
  int n = 0;
  for (const View& v : views) {
    const sim::BoardPose pose = sim::board_pose_facing(board, v.x, v.y, v.z, v.tilt_x_deg * deg,
                                                       v.tilt_y_deg * deg, v.roll_deg * deg);
    for (std::size_t side : {sim::kLeftCamera, sim::kRightCamera}) {
      // Every corner inside both images, so the detector has the whole board.
      for (int i : {0, board.cols - 1})
        for (int j : {0, board.rows - 1}) {
          double u = 0, w = 0;
          ASSERT_TRUE(sim::project_board_corner(rig, 0, side, board, pose, i, j, u, w));
          ASSERT_TRUE(u > 10 && w > 10 && u < rig.width() - 10 && w < rig.height() - 10)
              << "view " << n << " corner " << i << "," << j << " at " << u << "," << w;
        }
      std::vector<std::uint8_t> image = sim::render_chessboard(rig, 0, side, board, pose);
      const cv::Mat grey(rig.height(), rig.width(), CV_8UC1, image.data());
      const std::string name =
          std::string(side == sim::kLeftCamera ? "left" : "right") + std::to_string(n) + ".png";
      ASSERT_TRUE(cv::imwrite((dir.path() / name).string(), grey));
      names.push_back(name);  // relative to the list's folder, as in stereo_calib.xml
    }
    ++n;
  }
  const std::string list = (dir.path() / "list.yml").string();
  write_list(list, names);
  StereoCalibrateOptions options;
  options.list = list;
  options.out = (dir.path() / "sim_calib.yml").string();
  options.cols = board.cols;
  options.rows = board.rows;
  options.square = board.square_m;
  std::ostringstream out, err;
  ASSERT_EQ(run_stereo_calibrate_command(options, out, err), 0) << err.str();
  std::printf("%s", out.str().c_str());
  EXPECT_NE(out.str().find("14 of 14 pairs used"), std::string::npos) << out.str();

  perception::rectify::StereoCalibration c;
  perception::rectify::CalibrationError error;
  ASSERT_TRUE(perception::rectify::load_stereo_calibration(options.out, c, error))
      << error.to_string();
  const double f = rig.focal_px(), baseline = rig.config().eyes[0].baseline_m;
  for (std::size_t k = 0; k < 2; ++k) {
    const std::array<double, 9>& m = c.camera[k].matrix;
    std::printf("camera %zu: fx %.3f fy %.3f (true %.3f), cx %.3f cy %.3f (true %.3f %.3f)\n", k,
                m[0], m[4], f, m[2], m[5], rig.cx(), rig.cy());
    EXPECT_NEAR(m[0], f, 0.005 * f);
    EXPECT_NEAR(m[4], f, 0.005 * f);
    EXPECT_NEAR(m[2], rig.cx(), 1.0);
    EXPECT_NEAR(m[5], rig.cy(), 1.0);
  }
  std::printf("T %.5f %.5f %.5f (true %.5f 0 0)\n", c.translation[0], c.translation[1],
              c.translation[2], -baseline);
  EXPECT_NEAR(c.translation[0], -baseline, 0.005 * baseline);
  EXPECT_NEAR(norm(c.translation), baseline, 0.005 * baseline);
  // The cameras are parallel: R within 0.2 degrees of the identity.
  const std::array<double, 3> om = perception::rectify::vector_from_rotation(c.rotation);
  EXPECT_LT(norm(om), 0.2 * deg);
}

}  // namespace
}  // namespace traverse::tools
