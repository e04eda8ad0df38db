// Fuzzes the candump line parser (docs/can.md): every line is accepted or refused with a reason;
// an accepted line formats back to a line that parses to the same record.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "drivers/can/candump.hpp"

using namespace traverse::drivers::can;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view line(reinterpret_cast<const char*>(data), size);
  CandumpRecord record;
  if (parse_candump_line(line, record) != CandumpError::kOk)
    return 0;
  char text[kMaxCandumpLine];
  const std::size_t n = format_candump_line(record, text);
  if (n == 0)
    std::abort();  // accepted but cannot be written back
  CandumpRecord again;
  if (parse_candump_line(std::string_view(text, n), again) != CandumpError::kOk)
    std::abort();
  if (!(record == again))
    std::abort();
  return 0;
}
