// `traverse nmea FILE|-`: decodes an NMEA 0183 log with the driver's parser and prints one fix per
// reporting cycle, as JSON lines or a table, then the sentence counts (DESIGN.md section 5).
// A tool, not a cycle path: it may use the standard library freely. See docs/serial-nmea.md.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>

namespace traverse::drivers::gps {

struct NmeaCommandOptions {
  bool json = false;
  // yyyy-mm-dd for logs whose sentences carry no date (no RMC/ZDA); RMC/ZDA dates replace it.
  std::optional<std::string> date;
};

// Reads `in` to its end. Returns 0, or 2 for a bad option (message on err).
int run_nmea(const NmeaCommandOptions& options, std::istream& in, std::ostream& out,
             std::ostream& err);

// Opens `path` ("-" is standard input) and runs run_nmea on it. Regular files, FIFOs and
// character devices (a terminal or a serial port with a live receiver) are read; anything else,
// such as a directory, is refused with exit 1 and one line naming the path and what it is.
int run_nmea_file(const NmeaCommandOptions& options, const std::string& path,
                  std::istream& standard_input, std::ostream& out, std::ostream& err);

// 2004-03-05T18:22:00.000Z
std::string format_iso8601_ms(std::int64_t utc_ms);

}  // namespace traverse::drivers::gps
