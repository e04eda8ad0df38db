// Allocation-free NMEA 0183 sentence encoders (GGA, RMC, VTG, GSA) for the simulator's GPS and the
// mock peers of the host tests (DESIGN.md sections 3 and 5): one fix in, checked sentences ending
// in "*hh\r\n" out, written into the caller's buffer in the u-blox NMEA 4.x layout that
// NmeaParser reads. See docs/serial-nmea.md, "The writer".
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace traverse::drivers::gps {

// Room for the longest sentence we write; the standard's 82 plus our 120-character parser slack.
constexpr std::size_t kNmeaMaxEncoded = 128;
constexpr std::size_t kNmeaGsaSlots = 12;

// What a receiver reports in one cycle. quality 0 means no fix: position, altitude, speed and
// course fields are written empty, RMC says 'V' and GSA mode 1, as real receivers do.
struct NmeaFixData {
  std::array<char, 2> talker{'G', 'P'};  // "GP" GPS only, "GN" multi-constellation
  std::int64_t time_ms = 0;              // UTC milliseconds since 1970-01-01 (date and time of day)
  double lat_deg = 0.0;                  // north positive
  double lon_deg = 0.0;                  // east positive
  double alt_msl_m = 0.0;
  double geoid_separation_m = 0.0;
  std::uint8_t quality = 1;  // GGA: 0 invalid, 1 GPS, 2 DGPS, 4 RTK fixed, 5 RTK float
  std::uint8_t sats = 0;     // satellites used
  double hdop = 0.0;
  double pdop = 0.0;
  double vdop = 0.0;
  double speed_mps = 0.0;
  bool has_course = true;  // receivers leave course empty when nearly stationary
  double course_deg = 0.0;
  std::uint8_t fix_mode = 3;                       // GSA: 1 no fix, 2 2D, 3 3D
  std::array<std::uint8_t, kNmeaGsaSlots> prns{};  // satellites used, for GSA
  std::uint8_t prn_count = 0;
  int minute_decimals = 5;  // of lat/lon minutes: 5 (u-blox) or 4 (older receivers)
};

// Each returns the sentence's length including "\r\n", or 0 (nothing usable written) when `out`
// is too small or the fix cannot be written (time before 1970, minute_decimals outside 1..7).
std::size_t encode_gga(const NmeaFixData& fix, std::span<char> out);
std::size_t encode_rmc(const NmeaFixData& fix, std::span<char> out);
std::size_t encode_vtg(const NmeaFixData& fix, std::span<char> out);
std::size_t encode_gsa(const NmeaFixData& fix, std::span<char> out);

// A whole reporting cycle in a u-blox receiver's order: RMC, VTG, GGA, GSA. Returns the total
// length, or 0 when any sentence does not fit.
std::size_t encode_nmea_cycle(const NmeaFixData& fix, std::span<char> out);

// XOR of the characters between '$' and '*' (the argument excludes both).
std::uint8_t nmea_checksum(std::span<const char> body);

}  // namespace traverse::drivers::gps
