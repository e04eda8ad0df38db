// Fuzzes the DBC parser (docs/vehicle-protocol.md): any text is either accepted into the tables
// or refused with the file, a line inside the text and a reason; nothing else may happen. What
// is accepted must be safe for the codec on the cycle path: finite numbers, a physical range a
// double holds, a signal inside its frame, and a decode of all-ones bits that stays finite.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>
#include <string_view>

#include "drivers/vehicle/dbc.hpp"
#include "drivers/vehicle/signal_codec.hpp"

namespace {

using traverse::drivers::vehicle::Dbc;
using traverse::drivers::vehicle::DbcSignal;

void require(bool condition) {
  if (!condition)
    std::abort();
}

void check_signal(const Dbc& dbc, const DbcSignal& s) {
  require(std::isfinite(s.factor) && s.factor != 0.0 && std::isfinite(s.offset));
  require(std::isfinite(s.minimum) && std::isfinite(s.maximum));
  require(!s.has_limits() || s.minimum <= s.maximum);
  require(s.length >= 1 && s.length <= 64 && s.start_bit <= 63);
  require(s.message < dbc.messages().size());
  require(traverse::drivers::vehicle::bytes_needed(s) <= dbc.messages()[s.message].dlc);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace vehicle = traverse::drivers::vehicle;
  static auto dbc = std::make_unique<Dbc>();
  traverse::rcs::ConfigError error;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  if (!dbc->parse(text, "fuzz.dbc", error)) {
    // A refusal says why and where: the file and a line of the text (one past the last for
    // something missing at the end).
    const int lines = 1 + static_cast<int>(std::count(text.begin(), text.end(), '\n'));
    require(!error.reason.empty() && error.file == "fuzz.dbc");
    require(error.line >= 1 && error.line <= lines + 1);
    require(error.to_string().starts_with("fuzz.dbc:" + std::to_string(error.line) + ":"));
    require(dbc->messages().empty() && dbc->signals().empty());
    return 0;
  }
  std::array<vehicle::DecodedSignal, vehicle::kMaxSignalsPerMessage> decoded{};
  std::array<double, vehicle::kMaxSignalsPerMessage> values{};
  for (const vehicle::DbcMessage& m : dbc->messages()) {
    require(m.signal_count <= vehicle::kMaxSignalsPerMessage);
    for (const DbcSignal& s : dbc->signals_of(m))
      check_signal(*dbc, s);
    // All-ones and all-zero frames decode to finite values, and those encode back without UB.
    for (const std::uint8_t fill : {std::uint8_t{0x00}, std::uint8_t{0xFF}}) {
      std::array<std::uint8_t, 8> frame{};
      frame.fill(fill);
      require(vehicle::decode(*dbc, m, frame, m.dlc, decoded) == vehicle::CodecError::kNone);
      for (std::size_t i = 0; i < m.signal_count; ++i) {
        require(std::isfinite(decoded[i].physical));
        values[i] = decoded[i].physical;
      }
      vehicle::EncodeReport report;
      require(vehicle::encode(*dbc, m, values, frame, report) == vehicle::CodecError::kNone);
    }
  }
  return 0;
}
