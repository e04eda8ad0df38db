// CRC-32C (Castagnoli, reflected polynomial 0x82F63B78) for the wire encoding and saved files
// (DESIGN.md sections 4 and 6). Table-driven, slicing-by-8 over a table built at compile time;
// no allocation, usable on every cycle path.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

namespace traverse::rcs {

// The CRC of no bytes; also the starting value for crc32c_update.
constexpr std::uint32_t kCrc32cEmpty = 0;

// Extends `crc` (the CRC of the bytes so far, kCrc32cEmpty to start) by `length` more bytes. The
// pre- and post-inversion happen inside, so crc32c_update(crc32c_update(0, a), b) equals the CRC
// of a followed by b, as in zlib's crc32().
std::uint32_t crc32c_update(std::uint32_t crc, const void* data, std::size_t length);

inline std::uint32_t crc32c_update(std::uint32_t crc, std::span<const std::byte> data) {
  return crc32c_update(crc, data.data(), data.size());
}

inline std::uint32_t crc32c(std::span<const std::byte> data) {
  return crc32c_update(kCrc32cEmpty, data.data(), data.size());
}

}  // namespace traverse::rcs
