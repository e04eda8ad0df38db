// Fuzzes the NMEA 0183 parser (docs/serial-nmea.md) on arbitrary byte streams: it never crashes,
// never holds a sentence beyond its limit, and every position it reports is on the Earth.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "drivers/serial/nmea.hpp"

using namespace traverse::drivers::gps;

namespace {
void check_fix(const GpsFix& fix) {
  if (fix.has_position) {
    if (!(std::fabs(fix.lat_deg) <= 90.0) || !(std::fabs(fix.lon_deg) <= 180.0))
      std::abort();
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  NmeaParser parser;
  parser.feed(
      std::span(data, size),
      [](NmeaEvent, const NmeaParser& p) {
        if (p.sentence().size() > kNmeaMaxSentence + 1)
          std::abort();
      },
      [](const GpsFix& fix) { check_fix(fix); });
  parser.finish();
  if (parser.fix_ready())
    check_fix(parser.fix());
  return 0;
}
