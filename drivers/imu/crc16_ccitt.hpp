// CRC-16/CCITT-FALSE (polynomial 0x1021, initial 0xFFFF, not reflected, no final XOR) for the IMU
// serial frames (DESIGN.md section 5: "IMU as binary frames with a checksum"; docs/imu-frame.md).
// Table built at compile time; no allocation, usable on every cycle path.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace traverse::drivers::imu {

constexpr std::uint16_t kCrc16CcittInit = 0xFFFF;

namespace detail {
constexpr std::array<std::uint16_t, 256> make_crc16_ccitt_table() {
  std::array<std::uint16_t, 256> table{};
  for (unsigned i = 0; i < 256; ++i) {
    unsigned crc = i << 8;
    for (int bit = 0; bit < 8; ++bit)
      crc = (crc & 0x8000u) != 0 ? (crc << 1) ^ 0x1021u : crc << 1;
    table[i] = static_cast<std::uint16_t>(crc & 0xFFFFu);
  }
  return table;
}
inline constexpr std::array<std::uint16_t, 256> kCrc16CcittTable = make_crc16_ccitt_table();
}  // namespace detail

// Extends `crc` (kCrc16CcittInit to start) by `data`; chaining equals one call over the whole.
constexpr std::uint16_t crc16_ccitt_update(std::uint16_t crc, std::span<const std::byte> data) {
  for (const std::byte b : data) {
    const unsigned index = ((crc >> 8) ^ static_cast<unsigned>(b)) & 0xFFu;
    crc = static_cast<std::uint16_t>(((crc << 8) & 0xFF00u) ^ detail::kCrc16CcittTable[index]);
  }
  return crc;
}

constexpr std::uint16_t crc16_ccitt(std::span<const std::byte> data) {
  return crc16_ccitt_update(kCrc16CcittInit, data);
}

}  // namespace traverse::drivers::imu
