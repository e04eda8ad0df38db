// Rolling counter and checksum of the Traverse drive-base frames (DESIGN.md section 5; the rule
// is written down in docs/vehicle-protocol.md): a lost, repeated or corrupted drive command must
// be seen as such, not acted on. Cycle path: no allocation; errors are values.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>

#include "drivers/vehicle/dbc.hpp"

namespace traverse::drivers::vehicle {

constexpr std::uint8_t kCounterModulo = 16;  // a 4-bit rolling counter

enum class IntegrityError : std::uint8_t {
  kNone,
  kBadChecksum,  // the checksum byte does not match the rule below
  kBadCounter,   // the counter is not previous + 1 (mod 16): a frame was lost or repeated
};

const char* to_string(IntegrityError error);

// checksum = (sum of the frame's bytes except the checksum byte + the four bytes of the id)
// & 0xFF. Only the first dlc bytes count.
std::uint8_t drive_base_checksum(std::uint32_t id, std::span<const std::uint8_t, 8> data,
                                 std::uint8_t dlc, std::uint8_t checksum_byte);

// Where counter and checksum live in one message, resolved at start-up.
struct IntegrityLayout {
  std::uint16_t counter = kNoIndex;  // position of the counter signal within the message
  std::uint8_t checksum_byte = 0;    // byte index of the 8-bit, byte-aligned checksum signal
};

// Start-up: the counter must be a 4-bit unsigned signal and the checksum an 8-bit unsigned signal
// filling one byte.
bool resolve_integrity(const Dbc& dbc, const DbcMessage& message, std::string_view counter_signal,
                       std::string_view checksum_signal, IntegrityLayout& layout,
                       rcs::ConfigError& error);

// Follows one sender's counter. The first frame after reset() is accepted whatever its value;
// after a bad counter it follows the new value, so one lost frame is one error.
class CounterTracker {
 public:
  IntegrityError accept(std::uint8_t counter);
  void reset() { seen_ = false; }

 private:
  bool seen_ = false;
  std::uint8_t last_ = 0;
};

// Checks checksum, then counter (a frame with a bad checksum leaves the tracker unchanged).
IntegrityError verify_frame(const Dbc& dbc, const DbcMessage& message,
                            const IntegrityLayout& layout, std::span<const std::uint8_t, 8> data,
                            std::uint8_t dlc, CounterTracker& tracker);

// Writes `counter` (mod 16) and then the checksum into an encoded frame.
void seal_frame(const Dbc& dbc, const DbcMessage& message, const IntegrityLayout& layout,
                std::uint8_t counter, std::span<std::uint8_t, 8> data);

}  // namespace traverse::drivers::vehicle
