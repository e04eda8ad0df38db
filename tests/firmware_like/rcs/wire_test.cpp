// The wire encoding: a known byte layout, round trips, every rejection reason, single bit flips,
// truncation at every length, and no allocation on encode or decode.
#include "firmware_like/rcs/wire.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <random>
#include <vector>

#include "tests/support/alloc_guard.hpp"

namespace traverse::rcs {
namespace {

struct TestPose {
  static constexpr std::uint16_t kTypeId = 358;
  static constexpr const char* kTypeName = "TestPose";
  double x;
  double y;
  float heading;
  std::uint32_t flags;
};

struct TestBytes {
  static constexpr std::uint16_t kTypeId = 0x0165;
  static constexpr const char* kTypeName = "TestBytes";
  std::uint8_t bytes[8];
};

struct TestBig {
  static constexpr std::uint16_t kTypeId = 400;
  static constexpr const char* kTypeName = "TestBig";
  std::uint8_t bytes[300];
};

constexpr std::array<MessageTypeInfo, 3> kTypes = {
    type_info_of<TestBytes>(), type_info_of<TestPose>(), type_info_of<TestBig>()};

template <std::size_t N>
std::span<const std::byte> bytes_of(const std::array<std::uint8_t, N>& a) {
  return std::as_bytes(std::span(a));
}

// Written by hand from the layout in docs/wire.md (CRC computed independently).
constexpr std::array<std::uint8_t, 44> kKnownDatagram = {
    0x54, 0x52, 0x56, 0x31,                          // magic "TRV1"
    0x01, 0x00,                                      // version 1
    0x65, 0x01,                                      // type id 0x0165
    0x04, 0x03,                                      // channel id 0x0304
    0x00, 0x00,                                      // flags
    0xEF, 0xCD, 0xAB, 0x89, 0x67, 0x45, 0x23, 0x01,  // sequence 0x0123456789ABCDEF
    0xFE, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF,  // timestamp -2 ns
    0x08, 0x00, 0x00, 0x00,                          // payload length 8
    0x1D, 0x01, 0xBA, 0xEA,                          // CRC-32C 0xEABA011D
    0xDE, 0xAD, 0xBE, 0xEF, 0x01, 0x02, 0x03, 0x04,  // payload
};

WireHeader known_header() {
  WireHeader h;
  h.type_id = 0x0165;
  h.channel_id = 0x0304;
  h.sequence = 0x0123456789ABCDEFull;
  h.timestamp = -2;
  return h;
}

constexpr std::array<std::uint8_t, 8> kKnownPayload = {0xDE, 0xAD, 0xBE, 0xEF,
                                                       0x01, 0x02, 0x03, 0x04};

TEST(Wire, KnownAnswerEncoding) {
  std::array<std::byte, 64> out{};
  const std::size_t n = encode_datagram(known_header(), bytes_of(kKnownPayload), out);
  ASSERT_EQ(n, kKnownDatagram.size());
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_EQ(static_cast<unsigned>(out[i]), kKnownDatagram[i]) << "byte " << i;
  }
}

TEST(Wire, KnownAnswerDecoding) {
  const DecodeResult r = decode_datagram(bytes_of(kKnownDatagram), kTypes);
  ASSERT_EQ(r.error, WireError::kNone) << to_string(r.error);
  EXPECT_EQ(r.header.type_id, 0x0165);
  EXPECT_EQ(r.header.channel_id, 0x0304);
  EXPECT_EQ(r.header.flags, 0);
  EXPECT_EQ(r.header.sequence, 0x0123456789ABCDEFull);
  EXPECT_EQ(r.header.timestamp, -2);
  EXPECT_EQ(r.header.payload_length, 8u);
  ASSERT_EQ(r.payload.size(), 8u);
  EXPECT_EQ(r.payload.data(), reinterpret_cast<const std::byte*>(kKnownDatagram.data()) + 36);
  ASSERT_NE(r.type, nullptr);
  EXPECT_STREQ(r.type->name, "TestBytes");
}

TEST(Wire, LittleEndianHelpers) {
  std::array<std::byte, 8> b{};
  store_le16(b.data(), 0xA1B2);
  EXPECT_EQ(static_cast<unsigned>(b[0]), 0xB2u);
  EXPECT_EQ(static_cast<unsigned>(b[1]), 0xA1u);
  EXPECT_EQ(load_le16(b.data()), 0xA1B2);
  store_le32(b.data(), 0xDEADBEEFu);
  EXPECT_EQ(static_cast<unsigned>(b[0]), 0xEFu);
  EXPECT_EQ(static_cast<unsigned>(b[3]), 0xDEu);
  EXPECT_EQ(load_le32(b.data()), 0xDEADBEEFu);
  store_le64(b.data(), 0x0102030405060708ull);
  EXPECT_EQ(static_cast<unsigned>(b[0]), 0x08u);
  EXPECT_EQ(static_cast<unsigned>(b[7]), 0x01u);
  EXPECT_EQ(load_le64(b.data()), 0x0102030405060708ull);
}

TEST(Wire, TypedRoundTrip) {
  const TestPose pose{12.5, -3.25, 1.5f, 7u};
  WireHeader h;
  h.channel_id = 9;
  h.sequence = 123456789012ull;
  h.timestamp = 1'700'000'000'123'456'789;
  std::array<std::byte, 128> buffer{};
  const std::size_t n = encode_message(h, pose, buffer);
  ASSERT_EQ(n, kWireHeaderSize + sizeof(TestPose));
  const DecodeResult r = decode_datagram(std::span(buffer).first(n), kTypes);
  ASSERT_EQ(r.error, WireError::kNone) << to_string(r.error);
  EXPECT_EQ(r.header.type_id, TestPose::kTypeId);
  EXPECT_EQ(r.header.channel_id, 9);
  EXPECT_EQ(r.header.sequence, 123456789012ull);
  EXPECT_EQ(r.header.timestamp, 1'700'000'000'123'456'789);
  TestPose back{};
  ASSERT_TRUE(payload_as(r, back));
  EXPECT_EQ(back.x, 12.5);
  EXPECT_EQ(back.y, -3.25);
  EXPECT_EQ(back.heading, 1.5f);
  EXPECT_EQ(back.flags, 7u);
  TestBytes wrong{};
  EXPECT_FALSE(payload_as(r, wrong));
}

TEST(Wire, EncodeRefusesSmallBufferAndHugePayload) {
  std::array<std::byte, 43> small{};
  EXPECT_EQ(encode_datagram(known_header(), bytes_of(kKnownPayload), small), 0u);
  std::array<std::byte, 44> exact{};
  EXPECT_EQ(encode_datagram(known_header(), bytes_of(kKnownPayload), exact), 44u);
  std::vector<std::byte> huge(kWireMaxPayload + 1);
  std::vector<std::byte> out(kWireMaxDatagram + 16);
  EXPECT_EQ(encode_datagram(known_header(), huge, out), 0u);
  huge.pop_back();
  EXPECT_EQ(encode_datagram(known_header(), huge, out), kWireMaxDatagram);
}

// Re-seals a datagram after a header edit, so a test reaches checks that come after the CRC.
void reseal(std::span<std::byte> d) {
  std::array<std::byte, 1024> copy{};
  WireHeader h;
  h.type_id = load_le16(d.data() + kWireOffsetTypeId);
  h.channel_id = load_le16(d.data() + kWireOffsetChannelId);
  h.flags = load_le16(d.data() + kWireOffsetFlags);
  h.sequence = load_le64(d.data() + kWireOffsetSequence);
  h.timestamp = static_cast<Nanos>(load_le64(d.data() + kWireOffsetTimestamp));
  ASSERT_EQ(encode_datagram(h, d.subspan(kWireHeaderSize), copy), d.size());
  std::copy_n(copy.begin(), d.size(), d.begin());
}

TEST(Wire, EveryRejectionReasonIsDetectedAndCounted) {
  WireRejectCounters counters;
  auto known = [] {
    std::vector<std::byte> d(kKnownDatagram.size());
    std::memcpy(d.data(), kKnownDatagram.data(), d.size());
    return d;
  };
  auto check = [&](std::vector<std::byte> d, WireError expected) {
    const DecodeResult r = decode_datagram(d, kTypes);
    EXPECT_EQ(r.error, expected) << "got " << to_string(r.error) << ", wanted "
                                 << to_string(expected);
    EXPECT_TRUE(r.payload.empty() || r.error == WireError::kNone);
    counters.record(r.error);
  };

  check(known(), WireError::kNone);

  auto d = known();
  d.resize(kWireHeaderSize - 1);
  check(d, WireError::kShort);

  d = known();
  d.pop_back();  // the header says 8 payload bytes, 7 arrived
  check(d, WireError::kShort);

  d = known();
  d.push_back(std::byte{0});  // trailing byte
  check(d, WireError::kLong);

  d = known();
  store_le32(d.data() + kWireOffsetLength, static_cast<std::uint32_t>(kWireMaxPayload + 1));
  check(d, WireError::kLong);

  d = known();
  store_le32(d.data() + kWireOffsetLength, 0xFFFFFFFFu);  // must not wrap on 32-bit size_t
  check(d, WireError::kLong);

  d = known();
  d[0] = std::byte{'X'};
  check(d, WireError::kBadMagic);

  d = known();
  store_le16(d.data() + kWireOffsetVersion, 2);
  check(d, WireError::kBadVersion);

  d = known();
  d[40] ^= std::byte{0x10};  // payload damage
  check(d, WireError::kBadCrc);

  d = known();
  d[kWireOffsetCrc] ^= std::byte{0x01};  // damage to the CRC itself
  check(d, WireError::kBadCrc);

  d = known();
  store_le16(d.data() + kWireOffsetFlags, 0x8000);
  reseal(d);
  check(d, WireError::kBadFlags);

  d = known();
  store_le16(d.data() + kWireOffsetTypeId, 999);
  reseal(d);
  check(d, WireError::kUnknownType);

  d = known();
  store_le16(d.data() + kWireOffsetTypeId, TestPose::kTypeId);  // 8 bytes, TestPose is 24
  reseal(d);
  check(d, WireError::kLengthMismatch);

  EXPECT_EQ(counters.accepted(), 1u);
  EXPECT_EQ(counters.count(WireError::kNone), 1u);
  EXPECT_EQ(counters.count(WireError::kShort), 2u);
  EXPECT_EQ(counters.count(WireError::kLong), 3u);
  EXPECT_EQ(counters.count(WireError::kBadMagic), 1u);
  EXPECT_EQ(counters.count(WireError::kBadVersion), 1u);
  EXPECT_EQ(counters.count(WireError::kBadCrc), 2u);
  EXPECT_EQ(counters.count(WireError::kBadFlags), 1u);
  EXPECT_EQ(counters.count(WireError::kUnknownType), 1u);
  EXPECT_EQ(counters.count(WireError::kLengthMismatch), 1u);
  EXPECT_EQ(counters.total(), 12u);
  // Every reason below kCount has been seen at least once.
  for (std::size_t i = 0; i < static_cast<std::size_t>(WireError::kCount); ++i) {
    EXPECT_GT(counters.count(static_cast<WireError>(i)), 0u)
        << to_string(static_cast<WireError>(i));
  }
  counters.record(WireError::kCount);  // out of range: ignored, not a crash
  EXPECT_EQ(counters.total(), 12u);
  counters.reset();
  EXPECT_EQ(counters.total(), 0u);
  EXPECT_EQ(counters.accepted(), 0u);
}

TEST(Wire, ReasonNames) {
  EXPECT_STREQ(to_string(WireError::kNone), "none");
  EXPECT_STREQ(to_string(WireError::kBadCrc), "bad crc");
  EXPECT_STREQ(to_string(WireError::kLengthMismatch), "length mismatch");
  EXPECT_STREQ(to_string(WireError::kCount), "invalid");
}

// A random valid datagram of one of the known types.
std::size_t random_datagram(std::mt19937& rng, std::span<std::byte> out) {
  const MessageTypeInfo& type = kTypes[rng() % kTypes.size()];
  std::array<std::byte, 512> payload{};
  for (std::uint32_t i = 0; i < type.size; ++i)
    payload[i] = static_cast<std::byte>(rng() & 0xFF);
  WireHeader h;
  h.type_id = type.id;
  h.channel_id = static_cast<std::uint16_t>(rng());
  h.sequence = (static_cast<std::uint64_t>(rng()) << 32) | rng();
  h.timestamp = static_cast<Nanos>((static_cast<std::uint64_t>(rng()) << 32) | rng());
  return encode_datagram(h, std::span(payload).first(type.size), out);
}

TEST(Wire, AnySingleBitFlipIsRejected) {
  std::mt19937 rng(4242);
  std::array<std::byte, 1024> d{};
  WireRejectCounters counters;
  for (int i = 0; i < 1000; ++i) {
    const std::size_t n = random_datagram(rng, d);
    ASSERT_GT(n, 0u);
    const auto datagram = std::span<const std::byte>(d).first(n);
    ASSERT_EQ(decode_datagram(datagram, kTypes).error, WireError::kNone);
    const std::size_t bit = rng() % (n * 8);
    d[bit / 8] ^= static_cast<std::byte>(1u << (bit % 8));
    const WireError e = decode_datagram(datagram, kTypes).error;
    EXPECT_NE(e, WireError::kNone) << "datagram " << i << " bit " << bit;
    counters.record(e);
  }
  EXPECT_EQ(counters.total(), 1000u);
  EXPECT_EQ(counters.accepted(), 0u);
  // Most flips land in the CRC-covered body; magic, version and length catch the rest first.
  EXPECT_GT(counters.count(WireError::kBadCrc), 500u);
}

TEST(Wire, EveryBitOfOneDatagramIsProtected) {
  std::mt19937 rng(7);
  std::array<std::byte, 1024> d{};
  const std::size_t n = random_datagram(rng, d);
  const auto datagram = std::span<const std::byte>(d).first(n);
  for (std::size_t bit = 0; bit < n * 8; ++bit) {
    d[bit / 8] ^= static_cast<std::byte>(1u << (bit % 8));
    EXPECT_NE(decode_datagram(datagram, kTypes).error, WireError::kNone) << "bit " << bit;
    d[bit / 8] ^= static_cast<std::byte>(1u << (bit % 8));
  }
  EXPECT_EQ(decode_datagram(datagram, kTypes).error, WireError::kNone);
}

TEST(Wire, TruncationAtEveryLengthIsRejected) {
  std::mt19937 rng(99);
  std::array<std::byte, 1024> d{};
  for (int round = 0; round < 20; ++round) {
    const std::size_t n = random_datagram(rng, d);
    for (std::size_t len = 0; len < n; ++len) {
      const DecodeResult r = decode_datagram(std::span<const std::byte>(d).first(len), kTypes);
      EXPECT_EQ(r.error, WireError::kShort) << "length " << len << " of " << n;
    }
    EXPECT_EQ(decode_datagram(std::span<const std::byte>(d).first(n), kTypes).error,
              WireError::kNone);
  }
}

TEST(Wire, EncodeAndDecodeDoNotAllocate) {
  std::array<std::byte, 512> buffer{};
  TestPose pose{1.0, 2.0, 3.0f, 4u};
  WireHeader h;
  h.channel_id = 3;
  std::size_t n = 0;
  const auto encode_allocs = traverse::test::allocations_in_steady_state(10, 1000, [&] {
    ++h.sequence;
    pose.x += 1.0;
    n = encode_message(h, pose, buffer);
  });
  EXPECT_EQ(encode_allocs, 0u);
  ASSERT_EQ(n, kWireHeaderSize + sizeof(TestPose));

  WireRejectCounters counters;
  TestPose back{};
  const auto decode_allocs = traverse::test::allocations_in_steady_state(10, 1000, [&] {
    const DecodeResult r = decode_datagram(std::span(buffer).first(n), kTypes);
    counters.record(r.error);
    (void)payload_as(r, back);
  });
  EXPECT_EQ(decode_allocs, 0u);
  EXPECT_EQ(counters.accepted(), 1010u);
  EXPECT_EQ(back.x, pose.x);

  buffer[40] ^= std::byte{1};
  const auto reject_allocs = traverse::test::allocations_in_steady_state(10, 1000, [&] {
    counters.record(decode_datagram(std::span(buffer).first(n), kTypes).error);
  });
  EXPECT_EQ(reject_allocs, 0u);
  EXPECT_EQ(counters.count(WireError::kBadCrc), 1010u);
}

}  // namespace
}  // namespace traverse::rcs
