#include "firmware_like/record/mcap_format.hpp"

#include <array>
#include <string_view>

namespace traverse::record {
namespace {

constexpr std::array<std::uint32_t, 256> make_crc_table() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k)
      c = (c & 1u) != 0 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    table[i] = c;
  }
  return table;
}

constexpr std::array<std::uint32_t, 256> kCrcTable = make_crc_table();

}  // namespace

const char* compression_name(Compression compression) {
  switch (compression) {
    case Compression::kZstd:
      return "zstd";
    case Compression::kLz4:
      return "lz4";
    case Compression::kNone:
      break;
  }
  return "";
}

bool compression_from_name(const char* name, std::size_t length, Compression& out) {
  const std::string_view n(name, length);
  if (n.empty())
    out = Compression::kNone;
  else if (n == "zstd")
    out = Compression::kZstd;
  else if (n == "lz4")
    out = Compression::kLz4;
  else
    return false;
  return true;
}

std::uint32_t crc32_update(std::uint32_t crc, std::span<const std::byte> bytes) {
  std::uint32_t c = ~crc;
  for (const std::byte b : bytes)
    c = kCrcTable[(c ^ std::to_integer<std::uint32_t>(b)) & 0xFFu] ^ (c >> 8);
  return ~c;
}

}  // namespace traverse::record
