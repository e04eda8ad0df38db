// `traverse stereo` (paper section 3.1.1; DESIGN.md section 10): on a synthetic pair whose top
// half is shifted by 8 px and bottom half by 4 px, the PFM it writes has the Middlebury header,
// stores rows bottom to top, marks invalid pixels +infinity, and every pixel equals the matcher's
// own output (the block matcher's, or with --matcher sgm the semi-global one's); the OpenCV
// matchers find the same shifts; bad options and missing files exit 1.
#include "tools/stereo_command.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <sstream>
#include <vector>

#include "drivers/camera/pnm.hpp"
#include "perception/stereo/disparity_matcher.hpp"
#include "perception/stereo/sgm_matcher.hpp"
#include "tests/support/temp_dir.hpp"

namespace traverse::tools {
namespace {

constexpr int kW = 160, kH = 96;

class StereoCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    std::mt19937 random(7);
    std::uniform_int_distribution<int> grey(0, 255);
    // Blocky texture (2 px squares) so both shifts match cleanly.
    std::vector<std::uint8_t> texture(static_cast<std::size_t>(kW + 16) * kH);
    for (int y = 0; y < kH; y += 2)
      for (int x = 0; x < kW + 16; x += 2) {
        const auto v = static_cast<std::uint8_t>(grey(random));
        for (int dy = 0; dy < 2; ++dy)
          for (int dx = 0; dx < 2; ++dx)
            texture[static_cast<std::size_t>(y + dy) * (kW + 16) + x + dx] = v;
      }
    left_.resize(static_cast<std::size_t>(kW) * kH);
    right_.resize(left_.size());
    for (int y = 0; y < kH; ++y) {
      const int shift = y < kH / 2 ? 8 : 4;
      for (int x = 0; x < kW; ++x) {
        // right(x) = left(x + d): a point at left column x is at x - d in the right image.
        left_[static_cast<std::size_t>(y) * kW + x] =
            texture[static_cast<std::size_t>(y) * (kW + 16) + x + 8];
        right_[static_cast<std::size_t>(y) * kW + x] =
            texture[static_cast<std::size_t>(y) * (kW + 16) + x + 8 + shift];
      }
    }
    // right(x) = texture(x + 8 + shift) = left(x + shift): left pixel x matches right x - shift.
    write("left.pgm", left_);
    write("right.pgm", right_);
    options_.left = dir_.path().string() + "/left.pgm";
    options_.right = dir_.path().string() + "/right.pgm";
    options_.out = dir_.path().string() + "/d.pfm";
    options_.num_disparities = 16;
    options_.block = 9;
  }
  void write(const char* name, std::vector<std::uint8_t>& pixels) {
    drivers::camera::Image image{pixels.data(), kW, kH, kW, drivers::camera::PixelFormat::kGrey8};
    ASSERT_TRUE(drivers::camera::write_pnm((dir_.path().string() + "/" + name).c_str(), image).ok);
  }
  int run(std::string& err_text) {
    std::ostringstream out, err;
    const int code = run_stereo_command(options_, out, err);
    err_text = err.str();
    return code;
  }

  test::TempDir dir_;
  std::vector<std::uint8_t> left_, right_;
  StereoCommandOptions options_;
};

TEST_F(StereoCommand, PfmHoldsTheMatchersOutputBottomRowFirst) {
  std::string err;
  ASSERT_EQ(run(err), 0) << err;

  std::ifstream f(options_.out, std::ios::binary);
  std::string header(std::istreambuf_iterator<char>(f), {});
  const std::string want_header = "Pf\n160 96\n-1.0\n";
  ASSERT_EQ(header.substr(0, want_header.size()), want_header);
  ASSERT_EQ(header.size(), want_header.size() + 4u * kW * kH);
  // Rows are stored bottom first: stored row 9 is image row kH - 10, in the 4 px half (a raw
  // little-endian float); the bottom 4 rows are the window's invalid border.
  float stored = 0.0f;
  std::memcpy(&stored, header.data() + want_header.size() + 4 * (9 * kW + 100), 4);
  EXPECT_NEAR(stored, 4.0f, 0.2f);
  std::memcpy(&stored, header.data() + want_header.size() + 4 * 100, 4);
  EXPECT_TRUE(std::isinf(stored));

  PfmImage image;
  ASSERT_TRUE(read_pfm(options_.out, image, err)) << err;
  ASSERT_EQ(image.width, kW);
  ASSERT_EQ(image.height, kH);
  EXPECT_EQ(image.scale, -1.0);

  perception::MatcherParams params;
  params.num_disparities = 16;
  params.window_size = 9;
  perception::DisparityMatcher matcher(kW, kH, params);
  std::vector<std::int16_t> d(static_cast<std::size_t>(kW) * kH);
  matcher.match({left_.data(), kW, kH, kW}, {right_.data(), kW, kH, kW}, {d.data(), kW, kH, kW});
  int mismatches = 0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    const float want = d[i] == perception::kInvalidDisparity
                           ? std::numeric_limits<float>::infinity()
                           : static_cast<float>(d[i]) / perception::kDisparityScale;
    mismatches += image.pixels[i] == want ? 0 : 1;
  }
  EXPECT_EQ(mismatches, 0);
  // The 2 px blocks bias the sub-pixel fit by an eighth of a pixel.
  EXPECT_NEAR(image.pixels[20 * kW + 100], 8.0f, 0.2f);  // top half
  EXPECT_NEAR(image.pixels[70 * kW + 100], 4.0f, 0.2f);  // bottom half
  EXPECT_TRUE(std::isinf(image.pixels[20 * kW + 2]));    // left border: no full range
}

// Pixels of `image` that differ from the matcher output `d` (invalid as +infinity).
int mismatches(const PfmImage& image, const std::vector<std::int16_t>& d) {
  int count = 0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    const float want = d[i] == perception::kInvalidDisparity
                           ? std::numeric_limits<float>::infinity()
                           : static_cast<float>(d[i]) / perception::kDisparityScale;
    count += image.pixels[i] == want ? 0 : 1;
  }
  return count;
}

TEST_F(StereoCommand, MatcherSgmWritesTheSemiGlobalMatchersOutput) {
  options_.matcher = "sgm";
  std::string err;
  ASSERT_EQ(run(err), 0) << err;
  PfmImage image;
  ASSERT_TRUE(read_pfm(options_.out, image, err)) << err;
  perception::MatcherParams params;
  params.method = perception::MatcherMethod::kSemiGlobal;
  params.num_disparities = 16;
  params.subpixel = perception::SubpixelFit::kParabola;
  perception::SgmMatcher matcher(kW, kH, params);
  ASSERT_TRUE(matcher.ready()) << matcher.why();
  std::vector<std::int16_t> d(static_cast<std::size_t>(kW) * kH);
  matcher.match({left_.data(), kW, kH, kW}, {right_.data(), kW, kH, kW}, {d.data(), kW, kH, kW});
  EXPECT_EQ(mismatches(image, d), 0);
  EXPECT_NEAR(image.pixels[20 * kW + 100], 8.0f, 0.2f);
  EXPECT_NEAR(image.pixels[70 * kW + 100], 4.0f, 0.2f);
  // Unlike the block matcher it searches the disparities that exist near the left edge.
  EXPECT_NEAR(image.pixels[70 * kW + 6], 4.0f, 0.2f);

  // "block" is the block matcher, as "ours".
  options_.matcher = "block";
  ASSERT_EQ(run(err), 0) << err;
  PfmImage block;
  ASSERT_TRUE(read_pfm(options_.out, block, err)) << err;
  options_.matcher = "ours";
  ASSERT_EQ(run(err), 0) << err;
  PfmImage ours;
  ASSERT_TRUE(read_pfm(options_.out, ours, err)) << err;
  EXPECT_EQ(block.pixels, ours.pixels);
  EXPECT_NE(block.pixels, image.pixels);
}

TEST_F(StereoCommand, OpenCvMatchersFindTheSameShifts) {
  for (const char* name : {"opencv-bm", "opencv-sgbm"}) {
    options_.matcher = name;
    std::string err;
    ASSERT_EQ(run(err), 0) << name << ": " << err;
    PfmImage image;
    ASSERT_TRUE(read_pfm(options_.out, image, err)) << err;
    EXPECT_NEAR(image.pixels[20 * kW + 100], 8.0f, 0.25f) << name;
    EXPECT_NEAR(image.pixels[70 * kW + 100], 4.0f, 0.25f) << name;
    EXPECT_TRUE(std::isinf(image.pixels[20 * kW + 2])) << name;
  }
}

TEST_F(StereoCommand, BadInputExitsOneNamingIt) {
  std::string err;
  options_.right = dir_.path().string() + "/missing.png";
  EXPECT_EQ(run(err), 1);
  EXPECT_NE(err.find("missing.png"), std::string::npos) << err;
  options_.right = dir_.path().string() + "/right.pgm";
  options_.num_disparities = 300;
  EXPECT_EQ(run(err), 1);
  EXPECT_NE(err.find("--num-disp"), std::string::npos) << err;
  options_.num_disparities = 16;
  options_.matcher = "census";
  EXPECT_EQ(run(err), 1);
  EXPECT_NE(err.find("--matcher"), std::string::npos) << err;
  options_.matcher = "ours";
  options_.calib = dir_.path().string() + "/left.pgm";  // not a calibration
  EXPECT_EQ(run(err), 1);
  EXPECT_FALSE(err.empty());
}

TEST(Pfm, WriteReadRoundTripKeepsInfinityAndOrder) {
  test::TempDir dir;
  PfmImage image{
      3, 2, -1.0, {1.0f, 2.0f, 3.0f, 4.5f, std::numeric_limits<float>::infinity(), 6.0f}};
  std::string err;
  ASSERT_TRUE(write_pfm(dir.path().string() + "/x.pfm", image, err)) << err;
  PfmImage back;
  ASSERT_TRUE(read_pfm(dir.path().string() + "/x.pfm", back, err)) << err;
  ASSERT_EQ(back.pixels.size(), 6u);
  for (std::size_t i = 0; i < 6; ++i)
    EXPECT_EQ(back.pixels[i], image.pixels[i]);
  EXPECT_FALSE(read_pfm(dir.path().string() + "/none.pfm", back, err));
  EXPECT_NE(err.find("none.pfm"), std::string::npos);
}

}  // namespace
}  // namespace traverse::tools
