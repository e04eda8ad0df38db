// See counter_epoch.hpp.
#include "firmware_like/rcs/counter_epoch.hpp"

#include <array>
#include <cstddef>

#include "firmware_like/rcs/saved_file.hpp"

namespace traverse::rcs {
namespace {
constexpr std::uint16_t kEpochPayloadVersion = 1;
constexpr std::size_t kEpochPayloadBytes = 4;  // u32 LE
}  // namespace

bool next_counter_epoch(const std::string& path, std::int64_t realtime_s, CounterEpoch& out,
                        std::string& error) {
  out = CounterEpoch{};
  std::array<std::byte, kEpochPayloadBytes> payload{};
  const SavedResult loaded =
      load_file(path, SavedKind::kCounterEpoch, kEpochPayloadVersion, payload);
  std::uint64_t next = 1;
  if (loaded.ok() && loaded.payload_length == kEpochPayloadBytes) {
    std::uint32_t saved = 0;
    for (std::size_t i = 0; i < kEpochPayloadBytes; ++i)
      saved |= static_cast<std::uint32_t>(payload[i]) << (8 * i);
    next = static_cast<std::uint64_t>(saved) + 1;
  } else if (loaded.error != SavedError::kMissing) {
    out.warning = std::string(loaded.ok() ? "wrong payload size" : loaded.what()) +
                  ": the counter epoch starts again from the real-time clock";
  }
  if (realtime_s > 0 && static_cast<std::uint64_t>(realtime_s) > next)
    next = static_cast<std::uint64_t>(realtime_s);
  if (next > 0xFFFFFFFFull) {
    error = path + ": the counter epoch would pass 2^32 - 1 (the real-time clock past 2106?)";
    return false;
  }
  out.epoch = static_cast<std::uint32_t>(next);
  for (std::size_t i = 0; i < kEpochPayloadBytes; ++i)
    payload[i] = static_cast<std::byte>((out.epoch >> (8 * i)) & 0xFF);
  const SavedResult saved =
      save_file(path, SavedKind::kCounterEpoch, kEpochPayloadVersion, payload);
  if (!saved.ok()) {
    error = std::string(saved.what()) + " (the counter epoch must be saved before any datagram)";
    return false;
  }
  return true;
}

}  // namespace traverse::rcs
