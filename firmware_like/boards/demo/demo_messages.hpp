// Messages of the demo board (docs/demo.md): a 50 Hz source, a 10 Hz filter and a 5 Hz decider,
// an example of the kernel alone (DESIGN.md sections 3 and 4). They belong to the demo, not to
// the vehicle's message catalog (firmware_like/msg/catalog.hpp): demo_types.hpp adds them to the
// catalog's types for the demo's own placement file. Ids 100..102 are kept free in the catalog.
// Fixed layout: sizes are asserted so that every board and the wire agree.
#pragma once

#include <cstdint>
#include <initializer_list>

namespace traverse::boards {

struct DemoSample {
  static constexpr std::uint16_t kTypeId = 100;
  static constexpr const char* kTypeName = "DemoSample";
  std::uint64_t sequence = 0;
  std::int64_t stamp_ns = 0;
  double value = 0.0;
  std::uint32_t checksum = 0;  // of sequence and value, so a reader can tell a torn message
  std::uint32_t reserved = 0;
};
static_assert(sizeof(DemoSample) == 32);

struct DemoEstimate {
  static constexpr std::uint16_t kTypeId = 101;
  static constexpr const char* kTypeName = "DemoEstimate";
  std::uint64_t samples_used = 0;
  std::uint64_t samples_missed = 0;
  std::uint64_t bad_samples = 0;
  std::int64_t stamp_ns = 0;
  double mean = 0.0;
  double min = 0.0;
  double max = 0.0;
};
static_assert(sizeof(DemoEstimate) == 56);

struct DemoDecision {
  static constexpr std::uint16_t kTypeId = 102;
  static constexpr const char* kTypeName = "DemoDecision";
  std::int64_t stamp_ns = 0;
  std::uint64_t decisions = 0;
  double setpoint = 0.0;
  std::int32_t direction = 0;  // -1, 0, +1: where the estimate is heading
  std::uint32_t reserved = 0;
};
static_assert(sizeof(DemoDecision) == 32);

// Checksum a DemoSample carries: mixes the sequence with the value's bits (FNV-1a over both).
inline std::uint32_t demo_sample_checksum(std::uint64_t sequence, double value) {
  std::uint64_t bits = 0;
  __builtin_memcpy(&bits, &value, sizeof bits);
  std::uint32_t hash = 2166136261u;
  for (std::uint64_t word : {sequence, bits}) {
    for (int i = 0; i < 8; ++i) {
      hash = (hash ^ static_cast<std::uint32_t>((word >> (8 * i)) & 0xffu)) * 16777619u;
    }
  }
  return hash;
}

}  // namespace traverse::boards
