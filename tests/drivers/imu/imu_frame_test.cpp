// IMU frame codec tests (DESIGN.md section 5; docs/imu-frame.md): CRC-16 known answer, a
// hand-written frame, round trips, resynchronisation after garbage and damage, zero allocations.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "drivers/imu/crc16_ccitt.hpp"
#include "drivers/imu/imu_frame.hpp"
#include "tests/support/alloc_guard.hpp"

namespace traverse::drivers::imu {
namespace {

std::vector<std::byte> bytes_of(std::initializer_list<unsigned> values) {
  std::vector<std::byte> out;
  for (unsigned v : values)
    out.push_back(static_cast<std::byte>(v));
  return out;
}

// The sample the hand-written frame below encodes (every value exact in float32).
ImuSample known_sample() {
  ImuSample s;
  s.sequence = 0x0102;
  s.timestamp_us = 0x0A0B0C0D;
  s.gyro_rad_s = {0.5f, -1.0f, 2.0f};
  s.accel_m_s2 = {0.25f, -0.125f, 9.75f};
  s.temperature_c = 25.5f;
  return s;
}
// Computed independently (Python struct + bitwise CRC-16/CCITT-FALSE).
const std::vector<std::byte> kKnownFrame =
    bytes_of({0xA5, 0x5A, 0x21, 0x00, 0x02, 0x01, 0x0D, 0x0C, 0x0B, 0x0A, 0x00, 0x00, 0x00,
              0x3F, 0x00, 0x00, 0x80, 0xBF, 0x00, 0x00, 0x00, 0x40, 0x00, 0x00, 0x80, 0x3E,
              0x00, 0x00, 0x00, 0xBE, 0x00, 0x00, 0x1C, 0x41, 0xF6, 0x09, 0xD6, 0xCD});

ImuSample known_mag_sample() {
  ImuSample s;
  s.sequence = 7;
  s.timestamp_us = 1000;
  s.accel_m_s2 = {0.0f, 0.0f, -9.75f};
  s.temperature_c = -10.0f;
  s.has_magnetometer = true;
  s.mag_ut = {20.0f, -5.5f, 42.0f};
  return s;
}
const std::vector<std::byte> kKnownMagFrame =
    bytes_of({0xA5, 0x5A, 0x2D, 0x01, 0x07, 0x00, 0xE8, 0x03, 0x00, 0x00, 0x00, 0x00, 0x00,
              0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
              0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x1C, 0xC1, 0x18, 0xFC, 0x00, 0x00, 0xA0,
              0x41, 0x00, 0x00, 0xB0, 0xC0, 0x00, 0x00, 0x28, 0x42, 0x2D, 0xC8});

void expect_same(const ImuSample& a, const ImuSample& b) {
  EXPECT_EQ(a.sequence, b.sequence);
  EXPECT_EQ(a.timestamp_us, b.timestamp_us);
  EXPECT_EQ(a.gyro_rad_s, b.gyro_rad_s);
  EXPECT_EQ(a.accel_m_s2, b.accel_m_s2);
  EXPECT_FLOAT_EQ(a.temperature_c, b.temperature_c);
  EXPECT_EQ(a.has_magnetometer, b.has_magnetometer);
  if (a.has_magnetometer && b.has_magnetometer) {
    EXPECT_EQ(a.mag_ut, b.mag_ut);
  }
}

std::vector<std::byte> encode(const ImuSample& s) {
  std::vector<std::byte> out(kImuMaxFrameSize);
  out.resize(encode_imu_frame(s, out));
  return out;
}

// Feeds `bytes` in pieces of `chunk` and collects every sample.
std::vector<ImuSample> parse_all(ImuFrameParser& parser, const std::vector<std::byte>& bytes,
                                 std::size_t chunk = 4096) {
  std::vector<ImuSample> samples;
  for (std::size_t at = 0; at < bytes.size(); at += chunk) {
    std::span<const std::byte> piece(bytes.data() + at, std::min(chunk, bytes.size() - at));
    while (!piece.empty()) {
      ImuSample s;
      const ImuFeedResult r = parser.feed(piece, s);
      piece = piece.subspan(r.consumed);
      if (r.frame) {
        samples.push_back(s);
      } else {
        EXPECT_TRUE(piece.empty());
      }
    }
  }
  return samples;
}

ImuSample numbered(std::uint16_t i, bool mag) {
  ImuSample s;
  s.sequence = i;
  s.timestamp_us = 5000u * i;
  s.gyro_rad_s = {0.01f * i, -0.02f * i, 0.5f};
  s.accel_m_s2 = {0.1f, 0.2f, 9.80665f};
  s.temperature_c = 31.25f;
  s.has_magnetometer = mag;
  s.mag_ut = {12.5f, -3.0f, 40.0f + static_cast<float>(i)};
  return s;
}

TEST(Crc16Ccitt, KnownAnswers) {
  const char* text = "123456789";
  EXPECT_EQ(crc16_ccitt(std::as_bytes(std::span(text, 9))), 0x29B1);
  EXPECT_EQ(crc16_ccitt({}), 0xFFFF);
  // Chaining equals one pass.
  const auto all = std::as_bytes(std::span(text, 9));
  EXPECT_EQ(crc16_ccitt_update(crc16_ccitt(all.first(4)), all.subspan(4)), 0x29B1);
}

TEST(ImuFrame, EncodesTheHandWrittenFrame) {
  EXPECT_EQ(encode(known_sample()), kKnownFrame);
  EXPECT_EQ(encode(known_mag_sample()), kKnownMagFrame);
  EXPECT_EQ(kKnownFrame.size(), kImuFrameSizeBasic);
  EXPECT_EQ(kKnownMagFrame.size(), kImuFrameSizeWithMag);
}

TEST(ImuFrame, ParsesTheHandWrittenFrame) {
  ImuFrameParser parser;
  auto samples = parse_all(parser, kKnownFrame);
  ASSERT_EQ(samples.size(), 1u);
  expect_same(samples[0], known_sample());
  samples = parse_all(parser, kKnownMagFrame);
  ASSERT_EQ(samples.size(), 1u);
  expect_same(samples[0], known_mag_sample());
  EXPECT_EQ(parser.frames(), 2u);
  EXPECT_EQ(parser.rejected_total(), 0u);
  EXPECT_EQ(parser.skipped_bytes(), 0u);
}

TEST(ImuFrame, RoundTripWithAndWithoutMagnetometer) {
  for (bool mag : {false, true}) {
    ImuFrameParser parser;
    std::vector<std::byte> stream;
    for (std::uint16_t i = 0; i < 50; ++i) {
      const auto f = encode(numbered(i, mag));
      ASSERT_EQ(f.size(), mag ? kImuFrameSizeWithMag : kImuFrameSizeBasic);
      stream.insert(stream.end(), f.begin(), f.end());
    }
    const auto samples = parse_all(parser, stream);
    ASSERT_EQ(samples.size(), 50u);
    for (std::uint16_t i = 0; i < 50; ++i)
      expect_same(samples[i], numbered(i, mag));
    EXPECT_EQ(parser.pending(), 0u);
  }
}

TEST(ImuFrame, EncoderRefusesWhatItCannotRepresent) {
  std::array<std::byte, kImuMaxFrameSize> out{};
  ImuSample s = numbered(1, true);
  EXPECT_EQ(encode_imu_frame(s, std::span(out).first(kImuFrameSizeWithMag - 1)), 0u);
  EXPECT_EQ(encode_imu_frame(s, out), kImuFrameSizeWithMag);
  s.has_magnetometer = false;
  EXPECT_EQ(encode_imu_frame(s, std::span(out).first(kImuFrameSizeBasic)), kImuFrameSizeBasic);
  s.temperature_c = 400.0f;  // 40000 hundredths does not fit int16
  EXPECT_EQ(encode_imu_frame(s, out), 0u);
  s.temperature_c = 20.0f;
  s.gyro_rad_s[1] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(encode_imu_frame(s, out), 0u);
}

TEST(ImuFrame, SplitAtEveryByteBoundary) {
  std::vector<std::byte> stream = kKnownMagFrame;
  stream.insert(stream.end(), kKnownFrame.begin(), kKnownFrame.end());
  for (std::size_t cut = 0; cut <= stream.size(); ++cut) {
    ImuFrameParser parser;
    std::vector<std::byte> a(stream.begin(), stream.begin() + static_cast<std::ptrdiff_t>(cut));
    std::vector<std::byte> b(stream.begin() + static_cast<std::ptrdiff_t>(cut), stream.end());
    auto samples = parse_all(parser, a);
    const auto more = parse_all(parser, b);
    samples.insert(samples.end(), more.begin(), more.end());
    ASSERT_EQ(samples.size(), 2u) << "cut at " << cut;
    expect_same(samples[0], known_mag_sample());
    expect_same(samples[1], known_sample());
  }
  // And one byte at a time.
  ImuFrameParser parser;
  EXPECT_EQ(parse_all(parser, stream, 1).size(), 2u);
}

TEST(ImuFrame, ResynchronisesAfterRandomGarbage) {
  std::mt19937 rng(12345);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<int> length(0, 80);
  std::vector<std::byte> stream;
  for (std::uint16_t i = 0; i < 200; ++i) {
    const int n = length(rng);
    for (int k = 0; k < n; ++k) {
      // Plenty of sync bytes, so false starts (with plausible lengths) really happen.
      const int r = byte(rng);
      stream.push_back(static_cast<std::byte>(r < 40 ? 0xA5 : r < 80 ? 0x5A : r < 100 ? 0x21 : r));
    }
    const auto f = encode(numbered(i, i % 3 == 0));
    stream.insert(stream.end(), f.begin(), f.end());
  }
  ImuFrameParser parser;
  const auto samples = parse_all(parser, stream, 7);
  ASSERT_EQ(samples.size(), 200u);
  for (std::uint16_t i = 0; i < 200; ++i)
    expect_same(samples[i], numbered(i, i % 3 == 0));
  EXPECT_GT(parser.skipped_bytes(), 0u);
  EXPECT_GT(parser.rejected(ImuReject::kBadLength) + parser.rejected(ImuReject::kBadCrc), 0u);
}

TEST(ImuFrame, EveryBitFlipIsRejectedAndTheNextFrameStillParsed) {
  for (bool mag : {false, true}) {
    const auto first = encode(numbered(1, mag));
    const auto second = encode(numbered(2, !mag));
    for (std::size_t bit = 0; bit < first.size() * 8; ++bit) {
      std::vector<std::byte> stream = first;
      stream[bit / 8] ^= static_cast<std::byte>(1u << (bit % 8));
      stream.insert(stream.end(), second.begin(), second.end());
      ImuFrameParser parser;
      const auto samples = parse_all(parser, stream);
      ASSERT_EQ(samples.size(), 1u) << "bit " << bit;
      expect_same(samples[0], numbered(2, !mag));
      if (bit >= 16) {  // past the sync bytes the damaged frame is counted as a rejection
        EXPECT_GE(parser.rejected_total(), 1u) << "bit " << bit;
      }
    }
  }
}

TEST(ImuFrame, CountsRejectionsByReason) {
  ImuFrameParser parser;
  std::vector<std::byte> bad_length = {std::byte{0xA5}, std::byte{0x5A}, std::byte{0x22}};
  parse_all(parser, bad_length);
  EXPECT_EQ(parser.rejected(ImuReject::kBadLength), 1u);

  auto bad_crc = kKnownFrame;
  bad_crc.back() ^= std::byte{0x01};
  parse_all(parser, bad_crc);
  EXPECT_EQ(parser.rejected(ImuReject::kBadCrc), 1u);

  // Valid CRC, unknown flag bit: a newer device firmware, refused rather than guessed at.
  auto with_flags = [](std::uint8_t flags, float gyro_x) {
    ImuSample s = known_sample();
    s.gyro_rad_s[0] = gyro_x;
    auto f = encode(s);
    f[kImuOffsetFlags] = std::byte{flags};
    const std::uint16_t crc = crc16_ccitt(
        std::span<const std::byte>(f).subspan(kImuOffsetLength, f.size() - 2 - kImuOffsetLength));
    f[f.size() - 2] = static_cast<std::byte>(crc & 0xFF);
    f[f.size() - 1] = static_cast<std::byte>(crc >> 8);
    return f;
  };
  parse_all(parser, with_flags(0x80, 0.5f));
  EXPECT_EQ(parser.rejected(ImuReject::kBadFlags), 1u);
  // Magnetometer flag on a frame too short to carry it.
  parse_all(parser, with_flags(kImuFlagMagnetometer, 0.5f));
  EXPECT_EQ(parser.rejected(ImuReject::kBadLength), 2u);
  // A NaN with a good CRC (bit pattern 0x7FC00000 written by hand).
  auto nan_frame = with_flags(0, 0.5f);
  nan_frame[kImuOffsetGyro + 0] = std::byte{0x00};
  nan_frame[kImuOffsetGyro + 1] = std::byte{0x00};
  nan_frame[kImuOffsetGyro + 2] = std::byte{0xC0};
  nan_frame[kImuOffsetGyro + 3] = std::byte{0x7F};
  const std::uint16_t crc = crc16_ccitt(std::span<const std::byte>(nan_frame).subspan(
      kImuOffsetLength, nan_frame.size() - 2 - kImuOffsetLength));
  nan_frame[nan_frame.size() - 2] = static_cast<std::byte>(crc & 0xFF);
  nan_frame[nan_frame.size() - 1] = static_cast<std::byte>(crc >> 8);
  parse_all(parser, nan_frame);
  EXPECT_EQ(parser.rejected(ImuReject::kBadValue), 1u);

  // Cut off: the first half of a frame, then the port closes.
  parse_all(parser, std::vector<std::byte>(kKnownFrame.begin(), kKnownFrame.begin() + 20));
  EXPECT_EQ(parser.pending(), 20u);
  parser.flush();
  EXPECT_EQ(parser.rejected(ImuReject::kTruncated), 1u);
  EXPECT_EQ(parser.pending(), 0u);
  EXPECT_EQ(parser.frames(), 0u);
  // Still works afterwards.
  EXPECT_EQ(parse_all(parser, kKnownFrame).size(), 1u);
  EXPECT_STREQ(to_string(ImuReject::kBadCrc), "bad CRC");
}

TEST(ImuFrame, NoAllocationsWhenEncodingOrParsing) {
  ASSERT_TRUE(test::allocation_counting_active());
  std::vector<std::byte> stream(kImuMaxFrameSize * 2 + 13, std::byte{0x5A});
  const std::size_t n = encode_imu_frame(numbered(3, true), std::span(stream).subspan(13));
  ASSERT_EQ(n, kImuFrameSizeWithMag);
  stream[5] = kImuSync0;  // a false start in the garbage
  ImuFrameParser parser;
  std::array<std::byte, kImuMaxFrameSize> out{};
  std::uint64_t frames = 0;
  const auto allocations = test::allocations_in_steady_state(10, 1000, [&] {
    ImuSample s = numbered(4, false);
    frames += encode_imu_frame(s, out) == kImuFrameSizeBasic ? 0 : 1000000;
    std::span<const std::byte> in(stream);
    while (!in.empty()) {
      const ImuFeedResult r = parser.feed(in, s);
      in = in.subspan(r.consumed);
      frames += r.frame ? 1 : 0;
    }
  });
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(frames, 1010u);
}

}  // namespace
}  // namespace traverse::drivers::imu
