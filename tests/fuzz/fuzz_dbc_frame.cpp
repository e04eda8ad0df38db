// Fuzzes the DBC frame decoder (docs/vehicle-protocol.md) with the drive base's protocol and a
// large real DBC: any id, flags, length and data decode or are refused with a reason.
// Input: 4 bytes id (little-endian), 1 byte flags (bit 7 extended, low 4 bits dlc), 8 data bytes.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <span>

#include "drivers/vehicle/dbc.hpp"
#include "drivers/vehicle/signal_codec.hpp"

using namespace traverse::drivers::vehicle;

namespace {
std::unique_ptr<Dbc> load(const char* path) {
  auto dbc = std::make_unique<Dbc>();
  traverse::rcs::ConfigError error;
  if (!dbc->load_file(path, error))
    std::abort();  // the fixtures must load
  return dbc;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* input, std::size_t size) {
  static const std::unique_ptr<Dbc> kDbcs[] = {
      load(TRAVERSE_SOURCE_DIR "/config/vehicle.dbc"),
      load(TRAVERSE_SOURCE_DIR "/tests/fixtures/dbc/abs.dbc"),
      load(TRAVERSE_SOURCE_DIR "/tests/fixtures/dbc/multiplex.dbc"),
  };
  if (size < 13)
    return 0;
  std::uint32_t id = 0;
  std::memcpy(&id, input, 4);
  const bool extended = (input[4] & 0x80) != 0;
  const auto dlc = static_cast<std::uint8_t>(input[4] & 0x0F);
  std::array<std::uint8_t, 8> data{};
  std::memcpy(data.data(), input + 5, 8);
  std::array<DecodedSignal, kMaxSignalsPerMessage> values{};
  for (const auto& dbc : kDbcs) {
    const DbcMessage* message = nullptr;
    // The id as given, and the id of one of the DBC's own messages, so known ids get exercised.
    decode_frame(*dbc, id, extended, data, dlc, values, message);
    if (!dbc->messages().empty()) {
      const DbcMessage& known = dbc->messages()[id % dbc->messages().size()];
      decode(*dbc, known, data, dlc, values);
    }
  }
  return 0;
}
