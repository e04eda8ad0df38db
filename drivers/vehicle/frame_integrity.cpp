// Counter and checksum of the drive-base frames (see frame_integrity.hpp for the rule).
#include "drivers/vehicle/frame_integrity.hpp"

#include "drivers/vehicle/signal_codec.hpp"

namespace traverse::drivers::vehicle {

const char* to_string(IntegrityError error) {
  switch (error) {
    case IntegrityError::kNone:
      return "ok";
    case IntegrityError::kBadChecksum:
      return "bad checksum";
    case IntegrityError::kBadCounter:
      return "bad counter";
  }
  return "?";
}

std::uint8_t drive_base_checksum(std::uint32_t id, std::span<const std::uint8_t, 8> data,
                                 std::uint8_t dlc, std::uint8_t checksum_byte) {
  unsigned sum = (id & 0xFFu) + ((id >> 8) & 0xFFu) + ((id >> 16) & 0xFFu) + ((id >> 24) & 0xFFu);
  for (std::size_t i = 0; i < dlc && i < data.size(); ++i)
    if (i != checksum_byte)
      sum += data[i];
  return static_cast<std::uint8_t>(sum & 0xFFu);
}

bool resolve_integrity(const Dbc& dbc, const DbcMessage& message, std::string_view counter_signal,
                       std::string_view checksum_signal, IntegrityLayout& layout,
                       rcs::ConfigError& error) {
  const auto fail = [&](int line, std::string reason) {
    error = rcs::ConfigError{dbc.source_name(), line, 1, "", std::move(reason)};
    return false;
  };
  const std::string where = " in message '" + std::string(message.name.view()) + "'";
  const std::uint16_t counter = dbc.find_signal(message, counter_signal);
  const std::uint16_t checksum = dbc.find_signal(message, checksum_signal);
  if (counter == kNoIndex)
    return fail(message.line, "no counter signal '" + std::string(counter_signal) + "'" + where);
  if (checksum == kNoIndex)
    return fail(message.line, "no checksum signal '" + std::string(checksum_signal) + "'" + where);
  const DbcSignal& c = dbc.signals_of(message)[counter];
  const DbcSignal& k = dbc.signals_of(message)[checksum];
  if (c.length != 4 || c.is_signed)
    return fail(c.line, "the counter must be a 4-bit unsigned signal" + where);
  // Intel and Motorola agree on a whole byte when start bit % 8 is 0 (Intel) or 7 (Motorola).
  const bool aligned =
      k.byte_order == ByteOrder::kIntel ? k.start_bit % 8 == 0 : k.start_bit % 8 == 7;
  if (k.length != 8 || k.is_signed || !aligned)
    return fail(k.line, "the checksum must be an unsigned 8-bit signal filling one byte" + where);
  layout.counter = counter;
  layout.checksum_byte = static_cast<std::uint8_t>(k.start_bit / 8);
  return true;
}

IntegrityError CounterTracker::accept(std::uint8_t counter) {
  const bool expected = !seen_ || counter == (last_ + 1) % kCounterModulo;
  seen_ = true;
  last_ = static_cast<std::uint8_t>(counter % kCounterModulo);
  return expected ? IntegrityError::kNone : IntegrityError::kBadCounter;
}

IntegrityError verify_frame(const Dbc& dbc, const DbcMessage& message,
                            const IntegrityLayout& layout, std::span<const std::uint8_t, 8> data,
                            std::uint8_t dlc, CounterTracker& tracker) {
  if (data[layout.checksum_byte] !=
      drive_base_checksum(message.id, data, dlc, layout.checksum_byte))
    return IntegrityError::kBadChecksum;
  const DbcSignal& c = dbc.signals_of(message)[layout.counter];
  return tracker.accept(static_cast<std::uint8_t>(extract_raw(c, data)));
}

void seal_frame(const Dbc& dbc, const DbcMessage& message, const IntegrityLayout& layout,
                std::uint8_t counter, std::span<std::uint8_t, 8> data) {
  insert_raw(dbc.signals_of(message)[layout.counter], counter % kCounterModulo, data);
  data[layout.checksum_byte] =
      drive_base_checksum(message.id, data, message.dlc, layout.checksum_byte);
}

}  // namespace traverse::drivers::vehicle
