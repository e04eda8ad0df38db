// `traverse classify` (tools/classify_command.hpp; paper section 3.1.2): the
// fixture whose lower half is grass and upper half sky comes out ground below and background
// above, pixel for pixel in the overlay; other image sizes, model folders and every bad input
// exit 1 naming the file.
#include "tools/classify_command.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>

#include "tests/support/temp_dir.hpp"

namespace traverse::tools {
namespace {

const std::string kFixture = TRAVERSE_SOURCE_DIR "/tests/fixtures/color/grass_lower_half.png";
const std::string kConfig = TRAVERSE_SOURCE_DIR "/config/color_model.toml";

struct Result {
  int code = -1;
  std::string out;
  std::string err;
};

Result run(const ClassifyCommandOptions& o) {
  std::ostringstream out, err;
  Result r;
  r.code = run_classify_command(o, out, err);
  r.out = out.str();
  r.err = err.str();
  return r;
}

TEST(ClassifyCommand, GrassBelowIsGroundSkyAboveIsBackground) {
  test::TempDir dir;
  ClassifyCommandOptions o;
  o.image = kFixture;
  o.config = kConfig;
  o.out = (dir.path() / "overlay.png").string();
  const Result r = run(o);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("ground 6144, background 6144, undecided 0 of 12288"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("1 learned, priors mulch(ground),white_lime(ground),orange_fence(obstacle)"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("1 frame, last first model"), std::string::npos) << r.out;

  const cv::Mat in = cv::imread(kFixture, cv::IMREAD_COLOR);
  const cv::Mat overlay = cv::imread(o.out, cv::IMREAD_COLOR);
  ASSERT_EQ(overlay.cols, 256);
  ASSERT_EQ(overlay.rows, 192);
  // Sky: P_ground 0 exactly (no ground model has its colours), so the tint is pure red.
  int sky_off = 0;
  for (int y = 0; y < 96; ++y)
    for (int x = 0; x < 256; ++x) {
      const cv::Vec3b s = in.at<cv::Vec3b>(y, x), d = overlay.at<cv::Vec3b>(y, x);
      sky_off += d[0] != std::lround(0.5 * s[0]) || d[1] != std::lround(0.5 * s[1]) ||
                 d[2] != std::lround(0.5 * s[2] + 127.5);
    }
  EXPECT_EQ(sky_off, 0);
  // Grass: P_ground near 1 (a few grass pixels are in the start-up background samples): green.
  int grass_not_green = 0;
  for (int y = 96; y < 192; ++y)
    for (int x = 0; x < 256; ++x) {
      const cv::Vec3b s = in.at<cv::Vec3b>(y, x), d = overlay.at<cv::Vec3b>(y, x);
      if (d == cv::Vec3b(255, 255, 255))
        continue;  // the trapezoid's outline
      grass_not_green += d[1] < 0.5 * s[1] + 0.5 * 255 * 0.8 || d[2] > 0.5 * s[2] + 0.5 * 255 * 0.2;
    }
  EXPECT_EQ(grass_not_green, 0);
  // The trapezoid outline lies in the grass, between rows 99 and 165.
  int outline = 0;
  for (int y = 0; y < 192; ++y)
    for (int x = 0; x < 256; ++x)
      if (overlay.at<cv::Vec3b>(y, x) == cv::Vec3b(255, 255, 255)) {
        ++outline;
        EXPECT_GE(y, 99);
        EXPECT_LE(y, 165);
      }
  EXPECT_GT(outline, 100);
}

TEST(ClassifyCommand, BuiltInCameraAndModelFolder) {
  test::TempDir dir;
  ClassifyCommandOptions o;
  o.image = kFixture;
  o.models = TRAVERSE_SOURCE_DIR "/config/color_models";
  o.out = (dir.path() / "overlay.png").string();
  o.frames = 3;
  const Result r = run(o);
  ASSERT_EQ(r.code, 0) << r.err;
  // Name order: mulch, orange_fence, white_lime.
  EXPECT_NE(r.out.find("ground 6144, background 6144"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("priors mulch(ground),orange_fence(obstacle),white_lime(ground); 3 frames"),
            std::string::npos)
      << r.out;
}

TEST(ClassifyCommand, BadInputNamesTheFile) {
  test::TempDir dir;
  const std::string out = (dir.path() / "o.png").string();
  auto expect_error = [&](ClassifyCommandOptions o, const std::string& text) {
    if (o.out.empty())
      o.out = out;
    const Result r = run(o);
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.err.find(text), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out));
  };
  auto image = [](const std::string& file) {
    ClassifyCommandOptions o;
    o.image = file;
    return o;
  };
  expect_error(image((dir.path() / "none.png").string()), "none.png: no such file");
  expect_error(image(dir.write("text.png", "not an image")), "text.png: cannot read the image");
  const std::string wide = (dir.path() / "wide.png").string();
  cv::imwrite(wide, cv::Mat(96, 256, CV_8UC3, cv::Scalar(10, 20, 30)));
  expect_error(image(wide), "wide.png: 256x96 has another shape than the camera's 640x480");
  const std::string tiny = (dir.path() / "tiny.png").string();
  cv::imwrite(tiny, cv::Mat(48, 64, CV_8UC3, cv::Scalar(10, 20, 30)));
  expect_error(image(tiny), "tiny.png: 64x48 is outside 128x96");
  ClassifyCommandOptions o = image(kFixture);
  o.config = (dir.path() / "no.toml").string();
  expect_error(o, "no.toml");
  o = image(kFixture);
  o.models = (dir.path() / "nodir").string();
  expect_error(o, "nodir: not a folder of .trvs model files");
  std::filesystem::create_directories(dir.path() / "models");
  dir.write("models/broken.trvs", "TRVS but not really a model file at all");
  o.models = (dir.path() / "models").string();
  expect_error(o, "broken.trvs");
  o = image(kFixture);
  o.frames = 0;
  expect_error(o, "--frames 0");
  o = image(kFixture);
  o.out = (dir.path() / "no/such/dir/o.png").string();
  expect_error(o, "o.png: cannot write the overlay");
}

}  // namespace
}  // namespace traverse::tools
