// Binary PGM/PPM header parser and writer (drivers/camera/pnm.hpp): the Netpbm header rules
// (comments, any whitespace, one delimiter before the raster), each kind of bad header with its
// reason, and the writer's exact bytes (RGB on disk from BGR frames). OpenCV-free: every board.
#include "drivers/camera/pnm.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <string_view>

#include "tests/support/alloc_guard.hpp"
#include "tests/support/temp_dir.hpp"

namespace traverse::drivers::camera {
namespace {

PnmError parse(std::string_view text, PnmHeader& header) {
  return parse_pnm_header(std::span<const std::uint8_t>(
                              reinterpret_cast<const std::uint8_t*>(text.data()), text.size()),
                          header);
}

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

TEST(PnmHeader, ParsesTheCanonicalHeaders) {
  PnmHeader h;
  ASSERT_EQ(parse("P6\n64 48\n255\nRGBRGB", h), PnmError::kNone);
  EXPECT_EQ(h.format, PixelFormat::kBgr8);
  EXPECT_EQ(h.width, 64);
  EXPECT_EQ(h.height, 48);
  EXPECT_EQ(h.maxval, 255);
  EXPECT_EQ(h.header_bytes, 13u);
  ASSERT_EQ(parse("P5\n1 8192\n255\n", h), PnmError::kNone);
  EXPECT_EQ(h.format, PixelFormat::kGrey8);
  EXPECT_EQ(h.width, 1);
  EXPECT_EQ(h.height, 8192);
  EXPECT_EQ(h.header_bytes, 14u);
}

TEST(PnmHeader, CommentsAndAnyWhitespaceAreAccepted) {
  struct Case {
    const char* text;
    std::size_t raster;  // bytes of `text` after the header (the first pixel bytes)
  };
  const Case cases[] = {
      {"P6 64 48 255 ", 0},
      {"P6\t64\t\t48\r255\n", 0},
      {"P6\v64\f48\n\n255\t", 0},
      {"P6   64   48   255\n", 0},
      {"P6\n# made by the simulator\n64 48\n255\n", 0},
      {"P6#c\n64#w\n48#h\n255\n", 0},
      {"P6\n64 48\n# two\n# comment lines\n255\n", 0},
      {"P6\n64 48\n255# after maxval, up to the line end\n", 0},
      {"P6\n#\n64\r\n48\r\n255\r\n", 1},  // "\r" ends the header: "\n" is the first pixel byte
      {"P6\n0064 048\n00255\n", 0},       // leading zeros are plain decimal
      {"P6\n64 48\n255\n\n\n", 2},        // raster bytes that look like whitespace
  };
  for (const Case& c : cases) {
    PnmHeader h;
    ASSERT_EQ(parse(c.text, h), PnmError::kNone) << c.text;
    EXPECT_EQ(h.width, 64) << c.text;
    EXPECT_EQ(h.height, 48) << c.text;
    EXPECT_EQ(h.maxval, 255) << c.text;
    EXPECT_EQ(h.header_bytes, std::strlen(c.text) - c.raster) << c.text;
  }
}

TEST(PnmHeader, BadHeadersSayWhy) {
  struct Case {
    std::string_view text;
    PnmError want;
  };
  using namespace std::string_view_literals;
  const Case cases[] = {
      {"\x89PNG\r\n\x1a\n"sv, PnmError::kBadMagic},
      {"P3\n64 48\n255\n"sv, PnmError::kBadMagic},  // ASCII PPM
      {"P2\n64 48\n255\n"sv, PnmError::kBadMagic},
      {"P7\nWIDTH 64\n"sv, PnmError::kBadMagic},  // PAM
      {"not a pnm at all"sv, PnmError::kBadMagic},
      {"p6\n64 48\n255\n"sv, PnmError::kBadMagic},
      {"P65 48 255\n"sv, PnmError::kBadHeader},
      {"P6\n64x48\n255\n"sv, PnmError::kBadHeader},
      {"P6\n64 48\nabc\n"sv, PnmError::kBadHeader},
      {"P6\n-64 48\n255\n"sv, PnmError::kBadHeader},
      {"P6\n0 48\n255\n"sv, PnmError::kBadHeader},
      {"P6\n64 48\n0\n"sv, PnmError::kBadHeader},
      {"P6\n64 48\n65536\n"sv, PnmError::kBadHeader},
      {"P6\n1234567 48\n255\n"sv, PnmError::kBadHeader},
      {"P6\n64 48\n255x"sv, PnmError::kBadHeader},
      {""sv, PnmError::kTruncated},
      {"P"sv, PnmError::kTruncated},
      {"P6"sv, PnmError::kTruncated},
      {"P6\n64 48"sv, PnmError::kTruncated},
      {"P6\n64 48\n255"sv, PnmError::kTruncated},
      {"P6\n64 48\n255# no line end"sv, PnmError::kTruncated},
  };
  for (const Case& c : cases) {
    PnmHeader h;
    h.width = -7;
    EXPECT_EQ(parse(c.text, h), c.want) << c.text;
    EXPECT_EQ(h.width, -7) << c.text;  // untouched on failure
  }
}

TEST(PnmHeader, CheckedAgainstTheConfiguredFormat) {
  PnmHeader h;
  ASSERT_EQ(parse("P6\n64 48\n255\n", h), PnmError::kNone);
  EXPECT_EQ(check_pnm_header(h, {64, 48, PixelFormat::kBgr8}), PnmError::kNone);
  EXPECT_EQ(check_pnm_header(h, {64, 48, PixelFormat::kGrey8}), PnmError::kWrongFormat);
  EXPECT_EQ(check_pnm_header(h, {64, 47, PixelFormat::kBgr8}), PnmError::kWrongSize);
  EXPECT_EQ(check_pnm_header(h, {63, 48, PixelFormat::kBgr8}), PnmError::kWrongSize);
  ASSERT_EQ(parse("P6\n64 48\n65535\n", h), PnmError::kNone);  // valid 16-bit PNM, not ours
  EXPECT_EQ(check_pnm_header(h, {64, 48, PixelFormat::kBgr8}), PnmError::kWrongMaxval);
  ASSERT_EQ(parse("P5\n64 48\n127\n", h), PnmError::kNone);
  EXPECT_EQ(check_pnm_header(h, {64, 48, PixelFormat::kGrey8}), PnmError::kWrongMaxval);
}

TEST(PnmHeader, FormatsTheHeader) {
  char text[32];
  EXPECT_EQ(format_pnm_header({640, 480, PixelFormat::kBgr8}, text), 15u);
  EXPECT_STREQ(text, "P6\n640 480\n255\n");
  EXPECT_EQ(format_pnm_header({8192, 8192, PixelFormat::kGrey8}, text), 17u);
  EXPECT_STREQ(text, "P5\n8192 8192\n255\n");
  EXPECT_EQ(format_pnm_header({640, 480, PixelFormat::kBgr8}, std::span(text).first(15)), 0u);
  EXPECT_EQ(format_pnm_header({0, 480, PixelFormat::kBgr8}, text), 0u);
}

TEST(PnmWrite, WritesRgbFromBgrWithExactBytes) {
  test::TempDir dir;
  // 2x2 BGR with a padded stride of 8: the padding must not reach the file.
  std::uint8_t pixels[16] = {1, 2, 3, 4, 5, 6, 0xEE, 0xEE, 7, 8, 9, 10, 11, 12, 0xEE, 0xEE};
  const Image image{pixels, 2, 2, 8, PixelFormat::kBgr8};
  const std::string path = (dir.path() / "a.ppm").string();
  const PnmWriteResult result = write_pnm(path.c_str(), image);
  ASSERT_TRUE(result.ok) << result.errno_value;
  const std::string want = std::string("P6\n2 2\n255\n") +
                           std::string("\x03\x02\x01\x06\x05\x04\x09\x08\x07\x0c\x0b\x0a", 12);
  EXPECT_EQ(read_all(path), want);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  EXPECT_EQ(pixels[0], 1);  // the caller's image is not swapped in place
}

TEST(PnmWrite, WritesGreyAndWideRowsInChunks) {
  test::TempDir dir;
  std::uint8_t grey[6] = {0, 127, 255, 9, 8, 7};
  const std::string g = (dir.path() / "g.pgm").string();
  ASSERT_TRUE(write_pnm(g.c_str(), Image{grey, 3, 2, 3, PixelFormat::kGrey8}).ok);
  EXPECT_EQ(read_all(g), std::string("P5\n3 2\n255\n\x00\x7f\xff\x09\x08\x07", 17));
  // Wider than the writer's 2048-pixel chunk: every pixel must still be swapped once.
  constexpr int kWide = 5000;
  std::string bgr(3 * kWide, '\0');
  for (int x = 0; x < kWide; ++x) {
    bgr[3 * x] = static_cast<char>(x & 0xFF);
    bgr[3 * x + 1] = static_cast<char>((x >> 8) & 0xFF);
    bgr[3 * x + 2] = static_cast<char>(0x5A);
  }
  const std::string w = (dir.path() / "w.ppm").string();
  ASSERT_TRUE(write_pnm(w.c_str(), Image{reinterpret_cast<std::uint8_t*>(bgr.data()), kWide, 1,
                                         3 * kWide, PixelFormat::kBgr8})
                  .ok);
  const std::string file = read_all(w);
  const std::string header = "P6\n5000 1\n255\n";
  ASSERT_EQ(file.size(), header.size() + bgr.size());
  int wrong = 0;
  for (int x = 0; x < kWide; ++x) {
    const char* p = file.data() + header.size() + 3 * x;
    wrong += p[0] != static_cast<char>(0x5A) || p[1] != bgr[3 * x + 1] || p[2] != bgr[3 * x];
  }
  EXPECT_EQ(wrong, 0);
}

TEST(PnmWrite, ErrorsAreValuesAndNothingIsLeftBehind) {
  test::TempDir dir;
  std::uint8_t grey[4] = {};
  const std::string missing = (dir.path() / "no_such_dir" / "a.pgm").string();
  const PnmWriteResult r = write_pnm(missing.c_str(), Image{grey, 2, 2, 2, PixelFormat::kGrey8});
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.errno_value, ENOENT);
  const std::string path = (dir.path() / "a.pgm").string();
  EXPECT_EQ(write_pnm(path.c_str(), Image{grey, 2, 2, 1, PixelFormat::kGrey8}).errno_value,
            EINVAL);  // stride shorter than a row
  EXPECT_EQ(write_pnm(path.c_str(), Image{nullptr, 2, 2, 2, PixelFormat::kGrey8}).errno_value,
            EINVAL);
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

TEST(PnmWrite, RecordingAFrameDoesNotAllocate) {
  ASSERT_TRUE(test::allocation_counting_active());
  test::TempDir dir;
  static std::uint8_t pixels[3 * 64 * 48] = {};
  const Image image{pixels, 64, 48, 3 * 64, PixelFormat::kBgr8};
  const std::string path = (dir.path() / "frame.ppm").string();
  const char* c_path = path.c_str();
  bool ok = true;
  const auto allocations =
      test::allocations_in_steady_state(2, 20, [&] { ok = ok && write_pnm(c_path, image).ok; });
  EXPECT_TRUE(ok);
  EXPECT_EQ(allocations, 0u);
}

TEST(Pnm, SwapsRedAndBlue) {
  std::uint8_t p[6] = {1, 2, 3, 4, 5, 6};
  swap_red_blue(p, 2);
  const std::uint8_t want[6] = {3, 2, 1, 6, 5, 4};
  EXPECT_EQ(std::memcmp(p, want, 6), 0);
}

}  // namespace
}  // namespace traverse::drivers::camera
