// `traverse sim snapshot` in-process (docs/simulator.md "Snapshots"): every file with the right
// size, the depth PFM against the camera geometry on flat ground (h f / (v - cy) for a level
// camera, f and cy read back from the written calibration), labels, the pose at time T, and
// errors that name the file.
#include "tools/sim_snapshot_command.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "tools/stereo_command.hpp"

namespace traverse::tools {
namespace {

namespace fs = std::filesystem;

std::string fresh_dir(const std::string& name) {
  const fs::path dir = fs::path(testing::TempDir()) / ("sim_snapshot_" + name);
  fs::remove_all(dir);
  return dir.string();
}

// The first bytes of a PNG's IHDR: width, height, bit depth, colour type.
struct PngHeader {
  int width = 0;
  int height = 0;
  int depth = 0;
  int colour_type = -1;
};
PngHeader png_header(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  unsigned char b[26] = {};
  f.read(reinterpret_cast<char*>(b), sizeof b);
  const auto be32 = [&](int i) {
    return (b[i] << 24) | (b[i + 1] << 16) | (b[i + 2] << 8) | b[i + 3];
  };
  return {be32(16), be32(20), b[24], b[25]};
}

TEST(SimSnapshot, SmokeCourseWritesEveryFileAtItsSize) {
  SimSnapshotOptions o;
  o.course = TRAVERSE_SOURCE_DIR "/config/courses/smoke.toml";
  o.out = fresh_dir("smoke");
  o.width = 128;
  o.height = 96;
  std::ostringstream out, err;
  ASSERT_EQ(run_sim_snapshot_command(o, out, err), 0) << err.str();
  EXPECT_EQ(err.str(), "");

  for (const char* eye : {"left_eye_", "right_eye_"}) {
    for (const char* side : {"left", "right"}) {
      const std::string base = o.out + "/" + eye + side;
      const cv::Mat image = cv::imread(base + ".png", cv::IMREAD_UNCHANGED);
      ASSERT_FALSE(image.empty()) << base << ".png";
      EXPECT_EQ(image.cols, 128);
      EXPECT_EQ(image.rows, 96);
      EXPECT_EQ(image.channels(), 3);

      PfmImage depth;
      std::string error;
      ASSERT_TRUE(read_pfm(base + "_depth.pfm", depth, error)) << error;
      EXPECT_EQ(depth.width, 128);
      EXPECT_EQ(depth.height, 96);
      EXPECT_LT(depth.scale, 0.0);  // little-endian, as written
      EXPECT_EQ(fs::file_size(base + "_depth.pfm"), 15u + 128u * 96u * 4u);  // "Pf\n128 96\n-1.0\n"
      // The smoke course is flat grass seen from 1 m: the bottom row is near ground.
      EXPECT_GT(depth.pixels[95 * 128 + 64], 0.5f);
      EXPECT_LT(depth.pixels[95 * 128 + 64], 3.0f);

      const PngHeader labels = png_header(base + "_labels.png");
      EXPECT_EQ(labels.width, 128);
      EXPECT_EQ(labels.height, 96);
      EXPECT_EQ(labels.depth, 8);
      EXPECT_EQ(labels.colour_type, 3);  // palette: the pixel values are the labels
      EXPECT_FALSE(cv::imread(base + "_labels.png").empty()) << "decoders must read it";
    }
    cv::FileStorage calib(o.out + "/" + eye + "calib.yaml", cv::FileStorage::READ);
    ASSERT_TRUE(calib.isOpened());
    EXPECT_EQ(static_cast<int>(calib["image_width"]), 128);
    EXPECT_EQ(static_cast<int>(calib["image_height"]), 96);
  }
  std::ifstream legend(o.out + "/labels.txt");
  std::stringstream text;
  text << legend.rdbuf();
  EXPECT_NE(text.str().find("\n4 lime_path 245 245 245\n"), std::string::npos) << text.str();
  EXPECT_NE(text.str().find("\n255 sky "), std::string::npos);

  // Overhead: the 40 m x 30 m world at 0.1 m a pixel, PNG and PGM the same size.
  const cv::Mat overhead = cv::imread(o.out + "/overhead.png", cv::IMREAD_COLOR);
  ASSERT_FALSE(overhead.empty());
  const cv::Mat pgm = cv::imread(o.out + "/overhead_cost.pgm", cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(pgm.empty());
  EXPECT_EQ(overhead.size(), pgm.size());
  EXPECT_NEAR(overhead.cols, 401, 1);
  EXPECT_NEAR(overhead.rows, 301, 1);
  EXPECT_EQ(pgm.type(), CV_8UC1);
  // The tree trunk at (10, 2) is lethal in the true cost; open grass at (5, -8) is cheap.
  EXPECT_EQ(pgm.at<std::uint8_t>(300 - 170, 200), 255);
  EXPECT_LE(pgm.at<std::uint8_t>(300 - 70, 150), 30);
}

TEST(SimSnapshot, DepthOnFlatGroundMatchesTheCalibration) {
  SimSnapshotOptions o;
  o.course = TRAVERSE_SOURCE_DIR "/tests/tools/snapshot_flat.toml";
  o.cameras = TRAVERSE_SOURCE_DIR "/tests/tools/snapshot_level_cameras.toml";
  o.out = fresh_dir("flat");
  o.width = 128;
  o.height = 96;
  o.eye = "left";
  std::ostringstream out, err;
  ASSERT_EQ(run_sim_snapshot_command(o, out, err), 0) << err.str();
  EXPECT_FALSE(fs::exists(o.out + "/right_eye_left.png")) << "--eye left renders one eye";

  cv::FileStorage calib(o.out + "/left_eye_calib.yaml", cv::FileStorage::READ);
  ASSERT_TRUE(calib.isOpened());
  cv::Mat m1;
  calib["M1"] >> m1;
  ASSERT_EQ(m1.rows, 3);
  const double f = m1.at<double>(1, 1);
  const double cy = m1.at<double>(1, 2);
  EXPECT_NEAR(f, 64.0 / std::tan(35.0 * std::numbers::pi / 180.0), 1e-6);
  EXPECT_DOUBLE_EQ(cy, 47.5);

  PfmImage depth;
  std::string error;
  ASSERT_TRUE(read_pfm(o.out + "/left_eye_left_depth.pfm", depth, error)) << error;
  const double h = 1.0;  // the camera over the plane z = 0
  for (int v : {60, 70, 80, 95}) {
    const double expected = h * f / (v - cy);
    for (int u : {0, 40, 64, 127})
      EXPECT_NEAR(depth.pixels[static_cast<std::size_t>(v) * 128 + u], expected, 1e-3 * expected)
          << "row " << v << " column " << u;
  }
  // Above the horizon (row cy) the level camera sees only sky: infinity in the PFM.
  for (int u : {0, 64, 127})
    EXPECT_TRUE(std::isinf(depth.pixels[10 * 128 + u]));

  // Labels: sky above, dirt road below, through the palette (PNG pixels are the label values, so
  // the decoded colour is the legend's).
  const cv::Mat labels = cv::imread(o.out + "/left_eye_left_labels.png", cv::IMREAD_COLOR);
  ASSERT_FALSE(labels.empty());
  EXPECT_EQ(labels.at<cv::Vec3b>(10, 64), cv::Vec3b(255, 180, 120));  // sky, BGR
  EXPECT_EQ(labels.at<cv::Vec3b>(90, 64), cv::Vec3b(80, 120, 160));   // dirt_road, BGR
}

TEST(SimSnapshot, TimeMovesTheVehicleAlongTheLineToTheGoal) {
  SimSnapshotOptions o;
  o.course = TRAVERSE_SOURCE_DIR "/tests/tools/snapshot_flat.toml";
  o.out = fresh_dir("time");
  o.width = 32;
  o.height = 24;
  o.eye = "right";
  o.time_s = 5.0;
  std::ostringstream out, err;
  ASSERT_EQ(run_sim_snapshot_command(o, out, err), 0) << err.str();
  EXPECT_NE(out.str().find("vehicle at x 6.5 y 0 z 0 m, yaw 0 deg"), std::string::npos)
      << out.str();
  o.time_s = 100.0;  // long past the goal 20 m away: it waits there
  out.str("");
  ASSERT_EQ(run_sim_snapshot_command(o, out, err), 0) << err.str();
  EXPECT_NE(out.str().find("vehicle at x 20 y 0 z 0 m"), std::string::npos) << out.str();
}

TEST(SimSnapshot, ErrorsNameTheFileOrOption) {
  SimSnapshotOptions o;
  o.course = "no_such_course";
  o.out = fresh_dir("errors");
  std::ostringstream out, err;
  EXPECT_EQ(run_sim_snapshot_command(o, out, err), 1);
  EXPECT_NE(err.str().find("config/courses/no_such_course.toml"), std::string::npos) << err.str();
  EXPECT_FALSE(fs::exists(o.out)) << "nothing written before the course loads";

  o.course = TRAVERSE_SOURCE_DIR "/config/courses/smoke.toml";
  o.cameras = "/nonexistent/cameras.toml";
  err.str("");
  EXPECT_EQ(run_sim_snapshot_command(o, out, err), 1);
  EXPECT_NE(err.str().find("/nonexistent/cameras.toml"), std::string::npos) << err.str();

  o.cameras.clear();
  o.eye = "middle";
  err.str("");
  EXPECT_EQ(run_sim_snapshot_command(o, out, err), 1);
  EXPECT_NE(err.str().find("--eye middle"), std::string::npos) << err.str();

  o.eye = "both";
  o.time_s = -1.0;
  err.str("");
  EXPECT_EQ(run_sim_snapshot_command(o, out, err), 1);
  EXPECT_NE(err.str().find("--time"), std::string::npos) << err.str();
}

TEST(SimSnapshot, CourseNamesResolveUnderConfigCourses) {
  EXPECT_EQ(resolve_course_path("a/b.toml"), "a/b.toml");
  EXPECT_EQ(resolve_course_path("mine.toml"), "mine.toml");
  // From a build folder the name falls back to the source tree's course.
  const std::string smoke = resolve_course_path("smoke");
  EXPECT_TRUE(smoke.ends_with("config/courses/smoke.toml")) << smoke;
  EXPECT_TRUE(fs::exists(smoke)) << smoke;
  EXPECT_EQ(resolve_course_path("no_such_course"), "config/courses/no_such_course.toml");
}

}  // namespace
}  // namespace traverse::tools
