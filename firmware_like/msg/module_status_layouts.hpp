// Where the figures sit in a node's NodeStatus::module bytes, for the layouts that nodes other
// than the writer read (paper section 6: every module reports its status up the hierarchy): BG1
// watches the eyes' frame counts, the vehicle image's fault reports watch POSE's and SP1's
// counters. The writer and every reader use these offsets, so the layout is stated once.
// Little-endian u32 counters (saturating at 2^32 - 1), u16 and u8 fields as named.
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware_like/rcs/kernel_messages.hpp"
#include "firmware_like/rcs/wire.hpp"

namespace traverse::msg {

// POSE (mapping/pose), every field a u32 unless named otherwise.
namespace pose_status {
constexpr std::size_t kGpsFixes = 0;           // sentences with a fix
constexpr std::size_t kGpsAccepted = 4;        // fixes accepted (or reset to)
constexpr std::size_t kGpsRejectedGate = 8;    // fixes refused by the gate
constexpr std::size_t kNmeaRejected = 12;      // sentences refused by the parser
constexpr std::size_t kNmeaGarbageBytes = 16;  // bytes skipped looking for a sentence
constexpr std::size_t kImuFrames = 20;         // good IMU frames
constexpr std::size_t kImuRejected = 24;       // IMU frames refused by the parser
constexpr std::size_t kImuSkippedBytes = 28;   // bytes skipped looking for a frame
constexpr std::size_t kLocalInputErrors = 32;
constexpr std::size_t kReadErrors = 36;  // device read errors and ports closed
constexpr std::size_t kGpsOk = 40;       // u8: 1 while the global pose has a fresh fix
constexpr std::size_t kSlipping = 41;    // u8: 1 while the wheels slip
constexpr std::size_t kGpsResets = 44;   // resets to the fixes
}  // namespace pose_status

// SP1 (perception/sp1), one per eye.
namespace sp1_status {
constexpr std::size_t kFrames = 0;         // u32 pairs processed
constexpr std::size_t kBadFrames = 4;      // u32 pairs refused
constexpr std::size_t kValidFraction = 8;  // u16: valid disparity of the last good pair, 1/10000
constexpr std::size_t kCells = 10;         // u16: cost cells of the last pair
constexpr std::size_t kDroppedCells = 12;  // u32 cells that did not fit a batch
constexpr std::size_t kLastError = 16;     // u8: the last pair's error
constexpr std::size_t kFrozen = 17;        // u8: 1 while the image is frozen
constexpr std::size_t kFrozenPairs = 20;   // u32 pairs refused as frozen
}  // namespace sp1_status

inline void put_status_u32(std::uint8_t (&bytes)[rcs::kModuleStatusBytes], std::size_t offset,
                           std::uint64_t value) {
  rcs::store_le32(reinterpret_cast<std::byte*>(bytes + offset),
                  value > 0xffffffffu ? 0xffffffffu : static_cast<std::uint32_t>(value));
}

inline void put_status_u16(std::uint8_t (&bytes)[rcs::kModuleStatusBytes], std::size_t offset,
                           std::uint64_t value) {
  const auto v = static_cast<std::uint16_t>(value > 0xffffu ? 0xffffu : value);
  bytes[offset] = static_cast<std::uint8_t>(v & 0xffu);
  bytes[offset + 1] = static_cast<std::uint8_t>(v >> 8);
}

inline std::uint32_t status_u32(const std::uint8_t* bytes, std::size_t offset) {
  return rcs::load_le32(reinterpret_cast<const std::byte*>(bytes + offset));
}

}  // namespace traverse::msg
