// CRC-32C against the RFC 3720 B.4 vectors, the check value, a bitwise reference and splits.
#include "firmware_like/rcs/crc32c.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <random>
#include <vector>

#include "tests/support/alloc_guard.hpp"

namespace traverse::rcs {
namespace {

// The definition, one bit at a time: slow, obviously right.
std::uint32_t reference_crc32c(const std::vector<std::uint8_t>& data) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::uint8_t b : data) {
    c ^= b;
    for (int i = 0; i < 8; ++i)
      c = (c >> 1) ^ ((c & 1u) != 0 ? 0x82F63B78u : 0u);
  }
  return ~c;
}

std::uint32_t crc_of(const std::vector<std::uint8_t>& data) {
  return crc32c_update(kCrc32cEmpty, data.data(), data.size());
}

TEST(Crc32c, Rfc3720Vectors) {
  std::vector<std::uint8_t> data(32, 0x00);
  EXPECT_EQ(crc_of(data), 0x8A9136AAu);
  data.assign(32, 0xFF);
  EXPECT_EQ(crc_of(data), 0x62A8AB43u);
  for (int i = 0; i < 32; ++i)
    data[i] = static_cast<std::uint8_t>(i);
  EXPECT_EQ(crc_of(data), 0x46DD794Eu);
  for (int i = 0; i < 32; ++i)
    data[i] = static_cast<std::uint8_t>(31 - i);
  EXPECT_EQ(crc_of(data), 0x113FDB5Cu);
}

TEST(Crc32c, CheckValue) {
  const char* text = "123456789";
  EXPECT_EQ(crc32c_update(kCrc32cEmpty, text, std::strlen(text)), 0xE3069283u);
  EXPECT_EQ(crc32c(std::as_bytes(std::span(text, 9))), 0xE3069283u);
}

TEST(Crc32c, EmptyInputLeavesCrcUnchanged) {
  EXPECT_EQ(crc32c_update(kCrc32cEmpty, nullptr, 0), 0u);
  EXPECT_EQ(crc32c_update(0xE3069283u, nullptr, 0), 0xE3069283u);
}

TEST(Crc32c, IncrementalEqualsWholeAtEverySplit) {
  std::vector<std::uint8_t> data(67);
  for (std::size_t i = 0; i < data.size(); ++i)
    data[i] = static_cast<std::uint8_t>(i * 37 + 11);
  const std::uint32_t whole = crc_of(data);
  for (std::size_t split = 0; split <= data.size(); ++split) {
    std::uint32_t crc = crc32c_update(kCrc32cEmpty, data.data(), split);
    crc = crc32c_update(crc, data.data() + split, data.size() - split);
    EXPECT_EQ(crc, whole) << "split at " << split;
  }
}

TEST(Crc32c, MatchesBitwiseReferenceOnRandomData) {
  std::mt19937 rng(20240611);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<int> length(0, 300);
  for (int round = 0; round < 500; ++round) {
    std::vector<std::uint8_t> data(static_cast<std::size_t>(length(rng)));
    for (auto& b : data)
      b = static_cast<std::uint8_t>(byte(rng));
    const std::uint32_t expected = reference_crc32c(data);
    EXPECT_EQ(crc_of(data), expected) << "length " << data.size();
    // Every start alignment goes through the same byte-wise loads.
    if (data.size() > 8) {
      std::vector<std::uint8_t> tail(data.begin() + 3, data.end());
      EXPECT_EQ(crc32c_update(kCrc32cEmpty, data.data() + 3, data.size() - 3),
                reference_crc32c(tail));
    }
  }
}

TEST(Crc32c, NoAllocation) {
  std::array<std::byte, 1500> buffer{};
  std::uint32_t crc = 0;
  const auto allocations = traverse::test::allocations_in_steady_state(
      10, 1000, [&] { crc = crc32c_update(crc, buffer.data(), buffer.size()); });
  EXPECT_EQ(allocations, 0u);
  EXPECT_NE(crc, 0u);
}

}  // namespace
}  // namespace traverse::rcs
