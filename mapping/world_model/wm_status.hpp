// The module bytes of WM1's and WM2's NodeStatus (paper section 2: status goes up; DESIGN.md
// section 1): the counters a supervisor or the diagnostics tool needs to see that the map is fed,
// as fixed little-endian fields. Offsets are listed in docs/world-model.md, "WM1 and WM2 nodes".
#pragma once

#include <cstdint>
#include <cstring>

#include "firmware_like/rcs/kernel_messages.hpp"
#include "firmware_like/rcs/wire.hpp"

namespace traverse::mapping::wm {

// Offsets of 32-bit fields in NodeStatus::module (saturating at 2^32 - 1).
constexpr std::size_t kStatusGeneration = 0;
constexpr std::size_t kStatusBatches = 4;
constexpr std::size_t kStatusBatchesRefused = 8;
constexpr std::size_t kStatusBatchesMissed = 12;
constexpr std::size_t kStatusCellsRejected = 16;
constexpr std::size_t kStatusCyclesWithoutPose = 20;
constexpr std::size_t kStatusMemoryError = 24;         // WM2: rcs::SavedError of the last load/save
constexpr std::size_t kStatusLoadFailures = 28;        // WM2: map files refused at the first pose
constexpr std::size_t kStatusSaves = 32;               // WM2: commanded saves written
constexpr std::size_t kStatusSaveFailures = 36;        // WM2: commanded saves that failed
constexpr std::size_t kStatusCheckpoints = 40;         // WM2: checkpoints written
constexpr std::size_t kStatusCheckpointFailures = 44;  // WM2: failed, or skipped (still busy)

inline void put_status_u32(std::uint8_t (&bytes)[rcs::kModuleStatusBytes], std::size_t offset,
                           std::uint64_t value) {
  const std::uint32_t v = value > 0xffffffffu ? 0xffffffffu : static_cast<std::uint32_t>(value);
  rcs::store_le32(reinterpret_cast<std::byte*>(bytes + offset), v);
}

template <class Counters>
void write_wm_status(const Counters& c, std::uint64_t generation,
                     std::uint8_t (&bytes)[rcs::kModuleStatusBytes]) {
  put_status_u32(bytes, kStatusGeneration, generation);
  put_status_u32(bytes, kStatusBatches, c.batches);
  put_status_u32(bytes, kStatusBatchesRefused, c.batches_refused);
  put_status_u32(bytes, kStatusBatchesMissed, c.batches_missed);
  put_status_u32(bytes, kStatusCellsRejected, c.cells_rejected);
  put_status_u32(bytes, kStatusCyclesWithoutPose, c.cycles_without_pose);
}

}  // namespace traverse::mapping::wm
