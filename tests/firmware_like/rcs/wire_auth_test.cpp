// The authenticated datagram (docs/wire.md "The authentication trailer"): HMAC-SHA-256 against
// RFC 4231's test vectors, the trailer's byte layout, a round trip, and every flipped byte, cut
// length, other key, plain datagram and unknown flag refused with its reason. No allocation.
#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <string_view>
#include <vector>

#include "firmware_like/rcs/wire.hpp"
#include "tests/support/alloc_guard.hpp"

namespace traverse::rcs {
namespace {

struct TestCommand {
  static constexpr std::uint16_t kTypeId = 170;
  static constexpr const char* kTypeName = "TestCommand";
  std::uint32_t a = 0;
  std::uint32_t b = 0;
  double c = 0.0;
};
struct Other {
  static constexpr std::uint16_t kTypeId = 999;
  static constexpr const char* kTypeName = "Other";
  std::uint32_t x = 0;
};
constexpr std::array<MessageTypeInfo, 1> kTypes = {type_info_of<TestCommand>()};

std::vector<std::byte> from_hex(std::string_view hex) {
  std::vector<std::byte> out;
  for (std::size_t i = 0; i + 1 < hex.size(); i += 2)
    out.push_back(static_cast<std::byte>(std::stoi(std::string(hex.substr(i, 2)), nullptr, 16)));
  return out;
}

std::array<std::byte, kWireMacBytes> mac_of(std::span<const std::byte> key, std::string_view text) {
  std::array<std::byte, kWireMacBytes> mac{};
  hmac_sha256(key, std::as_bytes(std::span(text.data(), text.size())), mac);
  return mac;
}

std::vector<std::byte> as_vector(std::span<const std::byte> s) {
  return {s.begin(), s.end()};
}

WireKey test_key(std::uint32_t id, std::uint8_t fill) {
  WireKey key;
  key.id = id;
  for (std::size_t i = 0; i < key.bytes.size(); ++i)
    key.bytes[i] = static_cast<std::byte>(fill + i);
  return key;
}

// RFC 4231 section 4.2: key 0x0b x 20, "Hi There".
TEST(WireAuth, HmacRfc4231TestCase1) {
  const std::vector<std::byte> key(20, std::byte{0x0b});
  EXPECT_EQ(as_vector(mac_of(key, "Hi There")),
            from_hex("b0344c61d8db38535ca8afceaf0bf12b881dc200c9833da726e9376c2e32cff7"));
}

// Section 4.3: a key shorter than the block, "Jefe".
TEST(WireAuth, HmacRfc4231TestCase2) {
  const std::string_view jefe = "Jefe";
  EXPECT_EQ(as_vector(mac_of(std::as_bytes(std::span(jefe.data(), jefe.size())),
                             "what do ya want for nothing?")),
            from_hex("5bdcc146bf60754e6a042426089575c75a003f089d2739839dec58b964ec3843"));
}

// Section 4.7: a key longer than the block (hashed first).
TEST(WireAuth, HmacRfc4231TestCase6) {
  const std::vector<std::byte> key(131, std::byte{0xaa});
  EXPECT_EQ(as_vector(mac_of(key, "Test Using Larger Than Block-Size Key - Hash Key First")),
            from_hex("60e431591ee0b67f0d8a26aacbf5b77f8e0bc6213728c5140546040f0ee37f54"));
}

TEST(WireAuth, TrailerLayoutIsTheDocumentedOne) {
  const WireKey key = test_key(0x01020304u, 7);
  const TestCommand command{1, 2, 3.5};
  std::array<std::byte, 256> out{};
  WireHeader header;
  header.channel_id = 9;
  header.sequence = 5;
  const std::size_t n =
      encode_authenticated_message(header, command, key, 0x1122334455667788ull, out);
  ASSERT_EQ(n, kWireHeaderSize + sizeof(TestCommand) + kWireTrailerSize);
  EXPECT_EQ(n, 36u + 16u + 44u);
  // The flag is set in the header and the CRC is over the header as sent (flags = 1).
  EXPECT_EQ(load_le16(out.data() + kWireOffsetFlags), kWireFlagAuthenticated);
  std::array<std::byte, 256> plain{};
  WireHeader flagged = header;
  flagged.flags = kWireFlagAuthenticated;
  ASSERT_EQ(encode_message(flagged, command, plain), kWireHeaderSize + sizeof(TestCommand));
  EXPECT_EQ(std::memcmp(plain.data(), out.data(), kWireHeaderSize + sizeof(TestCommand)), 0);
  const std::byte* trailer = out.data() + kWireHeaderSize + sizeof(TestCommand);
  EXPECT_EQ(load_le32(trailer), 0x01020304u);
  EXPECT_EQ(static_cast<unsigned>(trailer[0]), 0x04u);  // little-endian
  EXPECT_EQ(load_le64(trailer + 4), 0x1122334455667788ull);
  // The MAC is HMAC-SHA-256 over every byte before it, computed here independently.
  std::array<std::byte, kWireMacBytes> mac{};
  hmac_sha256(key.bytes, std::span<const std::byte>(out.data(), n - kWireMacBytes), mac);
  EXPECT_EQ(std::memcmp(mac.data(), trailer + 12, kWireMacBytes), 0);
}

TEST(WireAuth, RoundTripWithoutAllocation) {
  const WireKey keys[] = {test_key(3, 1), test_key(8, 50)};
  const TestCommand command{42, 7, -1.25};
  std::array<std::byte, 256> out{};
  WireHeader header;
  header.sequence = 77;
  header.timestamp = 123456789;
  test::AllocationGuard guard;
  const std::size_t n = encode_authenticated_message(header, command, keys[1], 99, out);
  const AuthResult r = decode_authenticated(std::span(out.data(), n), kTypes, keys);
  EXPECT_EQ(guard.count(), 0u);
  ASSERT_EQ(r.error, AuthError::kNone) << to_string(r.wire.error);
  EXPECT_EQ(r.key_id, 8u);
  EXPECT_EQ(r.key, &keys[1]);
  EXPECT_EQ(r.counter, 99u);
  EXPECT_EQ(r.wire.header.sequence, 77u);
  EXPECT_EQ(r.wire.header.timestamp, 123456789);
  TestCommand back;
  ASSERT_TRUE(payload_as(r.wire, back));
  EXPECT_EQ(back.a, 42u);
  EXPECT_EQ(back.b, 7u);
  EXPECT_EQ(back.c, -1.25);
}

TEST(WireAuth, EveryFlippedByteIsRefused) {
  const WireKey keys[] = {test_key(3, 1)};
  std::array<std::byte, 256> out{};
  const std::size_t n =
      encode_authenticated_message(WireHeader{}, TestCommand{1, 2, 3}, keys[0], 1000, out);
  ASSERT_GT(n, 0u);
  for (std::size_t i = 0; i < n; ++i) {
    for (const unsigned mask : {0x01u, 0x80u, 0xFFu}) {
      std::array<std::byte, 256> bad = out;
      bad[i] ^= static_cast<std::byte>(mask);
      const AuthResult r = decode_authenticated(std::span(bad.data(), n), kTypes, keys);
      EXPECT_NE(r.error, AuthError::kNone) << "byte " << i << " mask " << mask;
    }
  }
}

TEST(WireAuth, EachRefusalHasItsReason) {
  const WireKey key = test_key(3, 1);
  const WireKey keys[] = {key};
  std::array<std::byte, 256> out{};
  const TestCommand command{1, 2, 3};
  const std::size_t n = encode_authenticated_message(WireHeader{}, command, key, 5, out);
  const auto decode = [&](std::span<const std::byte> d) {
    return decode_authenticated(d, kTypes, keys);
  };
  // A plain datagram of the same message.
  std::array<std::byte, 256> plain{};
  const std::size_t plain_n = encode_message(WireHeader{}, command, plain);
  EXPECT_EQ(decode(std::span(plain.data(), plain_n)).error, AuthError::kNotAuthenticated);
  // And the plain path refuses the authenticated one (its trailer is not a payload).
  EXPECT_NE(decode_datagram(std::span(out.data(), n), kTypes).error, WireError::kNone);
  // Another key id, and the right id with other bytes.
  const WireKey other_id = test_key(4, 1);
  std::array<std::byte, 256> forged{};
  std::size_t m = encode_authenticated_message(WireHeader{}, command, other_id, 6, forged);
  const AuthResult unknown = decode(std::span(forged.data(), m));
  EXPECT_EQ(unknown.error, AuthError::kUnknownKey);
  EXPECT_EQ(unknown.key_id, 4u);
  const WireKey other_bytes = test_key(3, 2);
  m = encode_authenticated_message(WireHeader{}, command, other_bytes, 6, forged);
  EXPECT_EQ(decode(std::span(forged.data(), m)).error, AuthError::kBadMac);
  // Cut at every length: never accepted.
  for (std::size_t len = 0; len < n; ++len)
    EXPECT_NE(decode(std::span(out.data(), len)).error, AuthError::kNone) << len;
  EXPECT_EQ(decode(std::span(out.data(), 20)).error, AuthError::kMalformed);
  EXPECT_EQ(decode(std::span(out.data(), 36 + 43)).error, AuthError::kMalformed);
  // An unknown flag bit: malformed, before any key is looked at.
  std::array<std::byte, 256> flags = out;
  flags[kWireOffsetFlags] |= std::byte{0x02};
  const AuthResult bad_flags = decode(std::span(flags.data(), n));
  EXPECT_EQ(bad_flags.error, AuthError::kMalformed);
  EXPECT_EQ(bad_flags.wire.error, WireError::kBadFlags);
  // A correctly MACed datagram whose inner wire is wrong (an unknown type) is malformed.
  m = encode_authenticated_message(WireHeader{}, Other{}, key, 7, forged);
  const AuthResult wrong = decode(std::span(forged.data(), m));
  EXPECT_EQ(wrong.error, AuthError::kMalformed);
  EXPECT_EQ(wrong.wire.error, WireError::kUnknownType);
  // Key id 0 is never encoded.
  WireKey zero = key;
  zero.id = 0;
  EXPECT_EQ(encode_authenticated_message(WireHeader{}, command, zero, 1, forged), 0u);
  EXPECT_STREQ(to_string(AuthError::kBadMac), "bad mac");
}

}  // namespace
}  // namespace traverse::rcs
