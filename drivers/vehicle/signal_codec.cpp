// Bit layouts: an Intel signal is a run of bits in the frame read as one little-endian 64-bit
// word; a Motorola signal is a run in the frame read as one big-endian word, its start bit (the
// MSB, sawtooth numbering) mapped to linear position (start / 8) * 8 + 7 - start % 8.
#include "drivers/vehicle/signal_codec.hpp"

#include <cmath>

namespace traverse::drivers::vehicle {

namespace {

std::uint64_t mask_of(std::uint8_t length) {
  return length >= 64 ? ~0ull : (1ull << length) - 1;
}

std::uint64_t load_le(std::span<const std::uint8_t, 8> d) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i)
    v = (v << 8) | d[static_cast<std::size_t>(i)];
  return v;
}

std::uint64_t load_be(std::span<const std::uint8_t, 8> d) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < 8; ++i)
    v = (v << 8) | d[i];
  return v;
}

void store_le(std::uint64_t v, std::span<std::uint8_t, 8> d) {
  for (std::size_t i = 0; i < 8; ++i)
    d[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

void store_be(std::uint64_t v, std::span<std::uint8_t, 8> d) {
  for (std::size_t i = 0; i < 8; ++i)
    d[i] = static_cast<std::uint8_t>(v >> (8 * (7 - i)));
}

// Shift of the signal's LSB within the loaded word; the parser guarantees it is 0..63.
unsigned shift_of(const DbcSignal& s) {
  if (s.byte_order == ByteOrder::kIntel)
    return s.start_bit;
  const unsigned msb = (s.start_bit / 8u) * 8u + (7u - s.start_bit % 8u);
  return 64u - msb - s.length;
}

// Raw value for a physical one, clamped to what the bits can hold.
std::uint64_t physical_to_raw(const DbcSignal& s, double physical, EncodeReport& report) {
  if (std::isnan(physical)) {
    ++report.clamped_to_limits;
    physical = s.has_limits() ? s.minimum : s.offset;
  }
  if (s.has_limits() && (physical < s.minimum || physical > s.maximum)) {
    ++report.clamped_to_limits;
    physical = physical < s.minimum ? s.minimum : s.maximum;
  }
  const double raw = std::round((physical - s.offset) / s.factor);
  // The parser keeps factor and offset finite, so raw is NaN only if they were not; casting NaN
  // to an integer is undefined, so it is clamped to raw 0 and counted like any other clamp.
  if (std::isnan(raw)) {
    ++report.clamped_to_raw;
    return 0;
  }
  if (s.is_signed) {
    const double limit = std::ldexp(1.0, s.length - 1);  // 2^(n-1), exact in a double
    const std::int64_t max =
        static_cast<std::int64_t>(mask_of(static_cast<std::uint8_t>(s.length - 1)));
    if (raw >= limit) {
      ++report.clamped_to_raw;
      return static_cast<std::uint64_t>(max);
    }
    if (raw < -limit) {
      ++report.clamped_to_raw;
      return static_cast<std::uint64_t>(-max - 1);
    }
    return static_cast<std::uint64_t>(static_cast<std::int64_t>(raw));
  }
  if (raw >= std::ldexp(1.0, s.length)) {
    ++report.clamped_to_raw;
    return mask_of(s.length);
  }
  if (raw < 0.0) {
    ++report.clamped_to_raw;
    return 0;
  }
  return static_cast<std::uint64_t>(raw);
}

}  // namespace

const char* to_string(CodecError error) {
  switch (error) {
    case CodecError::kNone:
      return "ok";
    case CodecError::kUnknownId:
      return "unknown id";
    case CodecError::kWrongLength:
      return "wrong length";
    case CodecError::kBufferTooSmall:
      return "buffer too small";
  }
  return "?";
}

std::uint64_t extract_raw(const DbcSignal& signal, std::span<const std::uint8_t, 8> data) {
  const std::uint64_t word = signal.byte_order == ByteOrder::kIntel ? load_le(data) : load_be(data);
  return (word >> shift_of(signal)) & mask_of(signal.length);
}

void insert_raw(const DbcSignal& signal, std::uint64_t raw, std::span<std::uint8_t, 8> data) {
  const bool intel = signal.byte_order == ByteOrder::kIntel;
  std::uint64_t word = intel ? load_le(data) : load_be(data);
  const unsigned shift = shift_of(signal);
  const std::uint64_t mask = mask_of(signal.length) << shift;
  word = (word & ~mask) | ((raw << shift) & mask);
  if (intel)
    store_le(word, data);
  else
    store_be(word, data);
}

std::int64_t to_signed_raw(const DbcSignal& signal, std::uint64_t bits) {
  if (signal.is_signed && signal.length < 64 && (bits >> (signal.length - 1)) & 1u)
    bits |= ~mask_of(signal.length);
  return static_cast<std::int64_t>(bits);
}

bool mux_selects(const DbcSignal& signal, std::uint64_t multiplexor_raw) {
  if (signal.mux != MuxRole::kMultiplexed)
    return true;
  if (signal.mux_range_count == 0)
    return multiplexor_raw == signal.mux_value;
  for (std::size_t i = 0; i < signal.mux_range_count; ++i)
    if (multiplexor_raw >= signal.mux_ranges[i].low && multiplexor_raw <= signal.mux_ranges[i].high)
      return true;
  return false;
}

CodecError decode(const Dbc& dbc, const DbcMessage& message, std::span<const std::uint8_t, 8> data,
                  std::uint8_t dlc, std::span<DecodedSignal> out) {
  if (dlc != message.dlc)
    return CodecError::kWrongLength;
  if (out.size() < message.signal_count)
    return CodecError::kBufferTooSmall;
  const std::span<const DbcSignal> signals = dbc.signals_of(message);
  std::uint64_t selector = 0;
  if (message.multiplexor != kNoIndex)
    selector = extract_raw(signals[message.multiplexor], data);
  for (std::size_t i = 0; i < signals.size(); ++i) {
    const DbcSignal& s = signals[i];
    DecodedSignal& d = out[i];
    d.present = mux_selects(s, selector);
    if (!d.present) {
      d.raw = 0;
      d.physical = 0.0;
      continue;
    }
    const std::uint64_t bits = extract_raw(s, data);
    d.raw = to_signed_raw(s, bits);
    const double raw = s.is_signed ? static_cast<double>(d.raw) : static_cast<double>(bits);
    d.physical = raw * s.factor + s.offset;
  }
  return CodecError::kNone;
}

CodecError decode_frame(const Dbc& dbc, std::uint32_t id, bool extended,
                        std::span<const std::uint8_t, 8> data, std::uint8_t dlc,
                        std::span<DecodedSignal> out, const DbcMessage*& message) {
  message = dbc.find_message(id, extended);
  if (message == nullptr)
    return CodecError::kUnknownId;
  return decode(dbc, *message, data, dlc, out);
}

CodecError encode(const Dbc& dbc, const DbcMessage& message, std::span<const double> values,
                  std::span<std::uint8_t, 8> data, EncodeReport& report) {
  if (values.size() < message.signal_count)
    return CodecError::kBufferTooSmall;
  for (std::uint8_t& b : data)
    b = 0;
  const std::span<const DbcSignal> signals = dbc.signals_of(message);
  std::uint64_t selector = 0;
  if (message.multiplexor != kNoIndex) {
    const DbcSignal& m = signals[message.multiplexor];
    selector = physical_to_raw(m, values[message.multiplexor], report) & mask_of(m.length);
    insert_raw(m, selector, data);
  }
  for (std::size_t i = 0; i < signals.size(); ++i) {
    if (i == message.multiplexor || !mux_selects(signals[i], selector))
      continue;
    insert_raw(signals[i], physical_to_raw(signals[i], values[i], report), data);
  }
  return CodecError::kNone;
}

}  // namespace traverse::drivers::vehicle
