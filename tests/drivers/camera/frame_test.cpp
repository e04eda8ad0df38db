// Frame ring, slot copy and recorded-index parsing: the OpenCV-free part of the camera driver,
// which runs on every board (DESIGN.md sections 3 and 5).
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "drivers/camera/frame.hpp"
#include "drivers/camera/recorded_index.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/support/temp_dir.hpp"

namespace traverse::drivers::camera {
namespace {

TEST(FrameRing, AllocatesPackedSlotsOnce) {
  FrameRing ring;
  const ImageFormat format{64, 48, PixelFormat::kBgr8};
  ASSERT_TRUE(ring.allocate(format, 3));
  EXPECT_EQ(ring.size(), 3u);
  EXPECT_EQ(ring.bytes(), 3u * 2 * 64 * 48 * 3);
  for (std::size_t i = 0; i < ring.size(); ++i) {
    const StereoFrame& s = ring.slot(i);
    EXPECT_TRUE(s.left.matches(format));
    EXPECT_TRUE(s.right.matches(format));
    EXPECT_EQ(s.left.stride, 64 * 3);
    EXPECT_EQ(s.right.data, s.left.data + format.bytes());
  }
}

TEST(FrameRing, RejectsBadSizes) {
  FrameRing ring;
  EXPECT_FALSE(ring.allocate({0, 48, PixelFormat::kGrey8}, 2));
  EXPECT_FALSE(ring.allocate({64, 48, PixelFormat::kGrey8}, 0));
  EXPECT_FALSE(ring.allocate({64, 48, PixelFormat::kGrey8}, FrameRing::kMaxSlots + 1));
  // An unallocated ring hands out an empty slot that matches no format.
  EXPECT_FALSE(ring.next().left.matches({64, 48, PixelFormat::kGrey8}));
}

TEST(FrameRing, NextWrapsAndSlotsDoNotMove) {
  FrameRing ring;
  ASSERT_TRUE(ring.allocate({8, 4, PixelFormat::kGrey8}, 3));
  std::uint8_t* first = ring.slot(0).left.data;
  EXPECT_EQ(&ring.next(), &ring.slot(0));
  EXPECT_EQ(&ring.next(), &ring.slot(1));
  EXPECT_EQ(&ring.next(), &ring.slot(2));
  EXPECT_EQ(&ring.next(), &ring.slot(0));
  EXPECT_EQ(ring.slot(0).left.data, first);
}

TEST(CopyInto, CopiesStridedRowsAndRejectsMismatch) {
  FrameRing ring;
  ASSERT_TRUE(ring.allocate({4, 3, PixelFormat::kGrey8}, 1));
  std::vector<std::uint8_t> src(3 * 6);  // stride 6, two bytes of padding per row
  for (std::size_t i = 0; i < src.size(); ++i)
    src[i] = static_cast<std::uint8_t>(i);
  Image& dst = ring.slot(0).left;
  ASSERT_TRUE(copy_into(src.data(), 6, 4, 3, PixelFormat::kGrey8, dst));
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 4; ++x)
      EXPECT_EQ(dst.row(y)[x], y * 6 + x);
  EXPECT_FALSE(copy_into(src.data(), 6, 5, 3, PixelFormat::kGrey8, dst));  // width
  EXPECT_FALSE(copy_into(src.data(), 6, 4, 2, PixelFormat::kGrey8, dst));  // height
  EXPECT_FALSE(copy_into(src.data(), 12, 4, 3, PixelFormat::kBgr8, dst));  // format
  EXPECT_FALSE(copy_into(src.data(), 3, 4, 3, PixelFormat::kGrey8, dst));  // stride too short
}

TEST(CopyInto, NextAndCopyDoNotAllocate) {
  ASSERT_TRUE(test::allocation_counting_active());
  FrameRing ring;
  const ImageFormat format{64, 48, PixelFormat::kBgr8};
  ASSERT_TRUE(ring.allocate(format, 4));
  std::vector<std::uint8_t> src(format.bytes(), 7);
  const auto allocations = test::allocations_in_steady_state(2, 50, [&] {
    StereoFrame& s = ring.next();
    copy_into(src.data(), format.stride(), 64, 48, PixelFormat::kBgr8, s.left);
    copy_into(src.data(), format.stride(), 64, 48, PixelFormat::kBgr8, s.right);
  });
  EXPECT_EQ(allocations, 0u);
}

TEST(RecordedIndex, ParsesTimestampsExactly) {
  rcs::Nanos t = 0;
  ASSERT_TRUE(parse_timestamp("12.5", t));
  EXPECT_EQ(t, 12'500'000'000);
  ASSERT_TRUE(parse_timestamp("0.000000001", t));
  EXPECT_EQ(t, 1);
  ASSERT_TRUE(parse_timestamp("1700000000.123456789", t));
  EXPECT_EQ(t, 1'700'000'000'123'456'789);
  ASSERT_TRUE(parse_timestamp("3", t));
  EXPECT_EQ(t, 3'000'000'000);
  for (const char* bad : {"", ".5", "1.", "1.0000000001", "-1.0", "1e3", "1.2.3", "x"})
    EXPECT_FALSE(parse_timestamp(bad, t)) << bad;
}

// Found by fuzz_recorded_index: 11 digits of seconds overflowed the int64 nanoseconds (signed
// overflow, undefined). The largest time a Nanos holds is 9223372036.854775807 s.
TEST(RecordedIndex, RefusesTimestampsBeyondNanos) {
  rcs::Nanos t = 0;
  ASSERT_TRUE(parse_timestamp("9223372035.999999999", t));
  EXPECT_EQ(t, 9'223'372'035'999'999'999);
  for (const char* bad : {"9223372037", "17000000000", "99999999999.999999999"})
    EXPECT_FALSE(parse_timestamp(bad, t)) << bad;
}

TEST(RecordedIndex, ParsesLinesCommentsAndBlanks) {
  std::vector<RecordedPair> pairs;
  OpenError error;
  ASSERT_TRUE(
      parse_recorded_index("# stereo log\n\n0.100 l0.png r0.png\n"
                           "  0.2\tl1.png  r1.png   # second\r\n",
                           "idx", pairs, error))
      << error.to_string();
  ASSERT_EQ(pairs.size(), 2u);
  EXPECT_EQ(pairs[0].timestamp, 100'000'000);
  EXPECT_EQ(pairs[0].left, "l0.png");
  EXPECT_EQ(pairs[0].line, 3);
  EXPECT_EQ(pairs[1].right, "r1.png");
  EXPECT_EQ(pairs[1].line, 4);
}

TEST(RecordedIndex, ErrorsNameTheLine) {
  std::vector<RecordedPair> pairs;
  OpenError error;
  EXPECT_FALSE(parse_recorded_index("0.1 a.png b.png\nnope a.png b.png\n", "idx", pairs, error));
  EXPECT_EQ(error.line, 2);
  EXPECT_NE(error.to_string().find("idx:2: bad timestamp 'nope'"), std::string::npos)
      << error.to_string();
  EXPECT_FALSE(parse_recorded_index("0.1 a.png\n", "idx", pairs, error));
  EXPECT_EQ(error.line, 1);
  EXPECT_FALSE(parse_recorded_index("0.1 a.png b.png c.png\n", "idx", pairs, error));
  EXPECT_EQ(error.line, 1);
  EXPECT_FALSE(parse_recorded_index("0.2 a.png b.png\n0.2 c.png d.png\n", "idx", pairs, error));
  EXPECT_EQ(error.line, 2);
  EXPECT_NE(error.reason.find("does not increase"), std::string::npos);
  EXPECT_FALSE(parse_recorded_index("# nothing\n", "idx", pairs, error));
  EXPECT_NE(error.reason.find("no image pairs"), std::string::npos);
}

TEST(RecordedIndex, LoadNamesAMissingFileAndItsLine) {
  test::TempDir dir;
  dir.write("l0.png", "x");
  dir.write("r0.png", "xyz");
  dir.write("l1.png", "x");
  dir.write("timestamps.txt", "0.0 l0.png r0.png\n# gap\n0.1 l1.png r1.png\n");
  std::vector<RecordedPair> pairs;
  std::size_t max_bytes = 0;
  OpenError error;
  ASSERT_FALSE(load_recorded_index(dir.path().string(), pairs, max_bytes, error));
  EXPECT_EQ(error.line, 3);
  EXPECT_NE(error.source.find("timestamps.txt"), std::string::npos);
  EXPECT_NE(error.reason.find("r1.png"), std::string::npos) << error.to_string();

  dir.write("r1.png", "x");
  ASSERT_TRUE(load_recorded_index(dir.path().string(), pairs, max_bytes, error))
      << error.to_string();
  EXPECT_EQ(pairs.size(), 2u);
  EXPECT_EQ(max_bytes, 3u);
}

TEST(RecordedIndex, LoadNamesAMissingIndex) {
  test::TempDir dir;
  std::vector<RecordedPair> pairs;
  std::size_t max_bytes = 0;
  OpenError error;
  ASSERT_FALSE(load_recorded_index(dir.path().string(), pairs, max_bytes, error));
  EXPECT_NE(error.to_string().find("timestamps.txt: cannot read"), std::string::npos)
      << error.to_string();
}

}  // namespace
}  // namespace traverse::drivers::camera
