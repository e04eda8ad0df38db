// Fuzzes the DBC parser (docs/vehicle-protocol.md): any text is either accepted into the fixed
// tables or refused with a line and a reason; nothing else may happen.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string_view>

#include "drivers/vehicle/dbc.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static auto dbc = std::make_unique<traverse::drivers::vehicle::Dbc>();
  traverse::rcs::ConfigError error;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  if (!dbc->parse(text, "fuzz.dbc", error)) {
    if (error.reason.empty() || error.line < 0)
      std::abort();  // a refusal always says why
  }
  return 0;
}
