// Signal codec for the DBC tables (DESIGN.md section 5, the vehicle boundary): frame bytes to
// physical values and back, with Intel and Motorola layouts, sign extension and multiplexing.
// Cycle path: no allocation, no exceptions; every problem is an error value or a counter.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "drivers/vehicle/dbc.hpp"

namespace traverse::drivers::vehicle {

enum class CodecError : std::uint8_t {
  kNone,
  kUnknownId,       // the frame's id is not in the DBC: the caller counts and drops it
  kWrongLength,     // the frame's DLC differs from the message's
  kBufferTooSmall,  // the caller's value array is shorter than the message's signal count
};

const char* to_string(CodecError error);

// One decoded signal, at the same position as the signal within its message.
struct DecodedSignal {
  double physical = 0.0;  // raw * factor + offset
  std::int64_t raw = 0;   // sign-extended; an unsigned 64-bit raw value is kept as its bits
  bool present = false;   // false for multiplexed signals of another multiplexer value
};

// What encode had to change to fit the values into the frame.
struct EncodeReport {
  std::uint16_t clamped_to_limits = 0;  // outside the DBC's [min|max] (or NaN)
  std::uint16_t clamped_to_raw = 0;     // raw value did not fit the signal's bits
};

// The raw bits of one signal (not sign-extended), from an 8-byte frame buffer.
std::uint64_t extract_raw(const DbcSignal& signal, std::span<const std::uint8_t, 8> data);
// Writes the low `length` bits of `raw` into the signal's place; other bits are kept.
void insert_raw(const DbcSignal& signal, std::uint64_t raw, std::span<std::uint8_t, 8> data);
// Two's complement sign extension for signed signals; unsigned values pass through.
std::int64_t to_signed_raw(const DbcSignal& signal, std::uint64_t bits);

// Whether a multiplexed signal is present for the multiplexor's raw value.
bool mux_selects(const DbcSignal& signal, std::uint64_t multiplexor_raw);

// Decodes every signal of `message`; out[i] is the i-th signal of the message.
CodecError decode(const Dbc& dbc, const DbcMessage& message, std::span<const std::uint8_t, 8> data,
                  std::uint8_t dlc, std::span<DecodedSignal> out);

// Looks the id up, then decodes; `message` is set when the id is known.
CodecError decode_frame(const Dbc& dbc, std::uint32_t id, bool extended,
                        std::span<const std::uint8_t, 8> data, std::uint8_t dlc,
                        std::span<DecodedSignal> out, const DbcMessage*& message);

// Encodes values[i] (physical) for the i-th signal into `data` (zeroed first; message.dlc bytes
// are meaningful). raw = round((phys - offset) / factor), clamped to the DBC limits and the raw
// range, each clamp counted in `report`. In multiplexed messages the multiplexor's value decides
// which multiplexed signals are written; the others are ignored.
CodecError encode(const Dbc& dbc, const DbcMessage& message, std::span<const double> values,
                  std::span<std::uint8_t, 8> data, EncodeReport& report);

}  // namespace traverse::drivers::vehicle
