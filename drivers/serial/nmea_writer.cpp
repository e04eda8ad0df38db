// NMEA 0183 encoders: fixed-point formatting by hand (no printf, no locale, no allocation) so the
// simulator and the mock peers produce exactly the bytes a u-blox receiver would.
#include "drivers/serial/nmea_writer.hpp"

#include "drivers/serial/nmea.hpp"

#include <cmath>

namespace traverse::drivers::gps {
namespace {

constexpr double kKnotsPerMps = 3600.0 / 1852.0;
constexpr double kKmhPerMps = 3.6;
constexpr std::int64_t kMsPerDay = 86'400'000;
constexpr char kHex[] = "0123456789ABCDEF";

constexpr std::int64_t pow10(int n) {
  std::int64_t p = 1;
  for (int i = 0; i < n; ++i)
    p *= 10;
  return p;
}

// Appends to the caller's buffer; remembers overflow and bad values instead of failing midway,
// so each encoder reads straight through and checks once at the end.
class SentenceOut {
 public:
  SentenceOut(std::span<char> out, const NmeaFixData& fix, const char* type) : out_(out) {
    put('$');
    put(fix.talker[0]);
    put(fix.talker[1]);
    text(type);
    if (fix.time_ms < 0 || fix.minute_decimals < 1 || fix.minute_decimals > 7)
      bad_ = true;
  }

  void put(char c) {
    if (n_ < out_.size())
      out_[n_] = c;
    else
      bad_ = true;
    ++n_;
  }
  void text(const char* s) {
    for (; *s != '\0'; ++s)
      put(*s);
  }
  void comma() { put(','); }

  // Zero-padded to at least `width` digits.
  void unsigned_int(std::uint64_t v, int width) {
    std::array<char, 20> digits{};
    int count = 0;
    do {
      digits[static_cast<std::size_t>(count++)] = static_cast<char>('0' + v % 10);
      v /= 10;
    } while (v != 0 && count < 20);
    for (int i = count; i < width; ++i)
      put('0');
    while (count > 0)
      put(digits[static_cast<std::size_t>(--count)]);
  }

  // Rounded half away from zero to `decimals` places; "-" only when the rounded value is not 0.
  void fixed(double v, int decimals) {
    if (!std::isfinite(v) || std::fabs(v) > 1e12) {
      bad_ = true;
      return;
    }
    const std::int64_t scale = pow10(decimals);
    const std::int64_t q = std::llround(std::fabs(v) * static_cast<double>(scale));
    if (v < 0 && q != 0)
      put('-');
    unsigned_int(static_cast<std::uint64_t>(q / scale), 1);
    if (decimals > 0) {
      put('.');
      unsigned_int(static_cast<std::uint64_t>(q % scale), decimals);
    }
  }

  // ddmm.mmmmm,N or dddmm.mmmmm,E. Rounded in whole units of the last minute digit, so 59.999996'
  // carries into the degrees instead of printing "60.00000".
  void coordinate(double deg, int degree_width, char positive, char negative, int decimals) {
    if (!std::isfinite(deg) || std::fabs(deg) > 180.0) {
      bad_ = true;
      return;
    }
    const std::int64_t frac_scale = pow10(decimals);
    const std::int64_t unit = 60 * frac_scale;
    const std::int64_t total = std::llround(std::fabs(deg) * static_cast<double>(unit));
    const std::int64_t rem = total % unit;
    unsigned_int(static_cast<std::uint64_t>(total / unit), degree_width);
    unsigned_int(static_cast<std::uint64_t>(rem / frac_scale), 2);
    put('.');
    unsigned_int(static_cast<std::uint64_t>(rem % frac_scale), decimals);
    comma();
    put(deg < 0 && total != 0 ? negative : positive);
  }

  void time_of_day(std::int64_t time_ms) {
    const std::int64_t tod = ((time_ms % kMsPerDay) + kMsPerDay) % kMsPerDay;
    unsigned_int(static_cast<std::uint64_t>(tod / 3'600'000), 2);
    unsigned_int(static_cast<std::uint64_t>(tod / 60'000 % 60), 2);
    unsigned_int(static_cast<std::uint64_t>(tod / 1000 % 60), 2);
    put('.');
    unsigned_int(static_cast<std::uint64_t>(tod % 1000 / 10), 2);  // receivers send centiseconds
  }

  // Appends "*hh\r\n"; returns the length, or 0 when anything did not fit or was not writable.
  std::size_t finish() {
    if (bad_ || n_ < 1 || n_ + 5 > out_.size())
      return 0;
    const std::uint8_t sum = nmea_checksum(out_.subspan(1, n_ - 1));
    put('*');
    put(kHex[sum >> 4]);
    put(kHex[sum & 0x0F]);
    put('\r');
    put('\n');
    return n_;
  }

 private:
  std::span<char> out_;
  std::size_t n_ = 0;
  bool bad_ = false;
};

// The NMEA 2.3+ mode indicator that RMC and VTG end with.
char mode_indicator(std::uint8_t quality) {
  switch (quality) {
    case 0:
      return 'N';
    case 2:
      return 'D';
    case 4:
      return 'R';
    case 5:
      return 'F';
    case 6:
      return 'E';
    default:
      return 'A';
  }
}

}  // namespace

std::uint8_t nmea_checksum(std::span<const char> body) {
  std::uint8_t sum = 0;
  for (const char c : body)
    sum = static_cast<std::uint8_t>(sum ^ static_cast<std::uint8_t>(c));
  return sum;
}

std::size_t encode_gga(const NmeaFixData& fix, std::span<char> out) {
  SentenceOut s(out, fix, "GGA,");
  s.time_of_day(fix.time_ms);
  s.comma();
  if (fix.quality == 0) {
    // u-blox without a fix: "$GPGGA,hhmmss.ss,,,,,0,00,99.99,,,,,,*hh".
    s.text(",,,,0,");
    s.unsigned_int(fix.sats, 2);
    s.comma();
    s.fixed(fix.hdop, 2);
    s.text(",,,,,,");
    return s.finish();
  }
  s.coordinate(fix.lat_deg, 2, 'N', 'S', fix.minute_decimals);
  s.comma();
  s.coordinate(fix.lon_deg, 3, 'E', 'W', fix.minute_decimals);
  s.comma();
  s.unsigned_int(fix.quality, 1);
  s.comma();
  s.unsigned_int(fix.sats, 2);
  s.comma();
  s.fixed(fix.hdop, 2);
  s.comma();
  s.fixed(fix.alt_msl_m, 1);
  s.text(",M,");
  s.fixed(fix.geoid_separation_m, 1);
  s.text(",M,,");  // age and station of differential corrections: none
  return s.finish();
}

std::size_t encode_rmc(const NmeaFixData& fix, std::span<char> out) {
  SentenceOut s(out, fix, "RMC,");
  s.time_of_day(fix.time_ms);
  if (fix.quality == 0) {
    s.text(",V,,,,,,,");
  } else {
    s.text(",A,");
    s.coordinate(fix.lat_deg, 2, 'N', 'S', fix.minute_decimals);
    s.comma();
    s.coordinate(fix.lon_deg, 3, 'E', 'W', fix.minute_decimals);
    s.comma();
    s.fixed(fix.speed_mps * kKnotsPerMps, 3);
    s.comma();
    if (fix.has_course)
      s.fixed(fix.course_deg, 2);
    s.comma();
  }
  const CivilDate date = civil_from_days(fix.time_ms / kMsPerDay);
  s.unsigned_int(static_cast<std::uint64_t>(date.day), 2);
  s.unsigned_int(static_cast<std::uint64_t>(date.month), 2);
  s.unsigned_int(static_cast<std::uint64_t>(date.year % 100), 2);
  s.text(",,,");  // magnetic variation and its direction: not known
  s.put(mode_indicator(fix.quality));
  return s.finish();
}

std::size_t encode_vtg(const NmeaFixData& fix, std::span<char> out) {
  SentenceOut s(out, fix, "VTG,");
  if (fix.quality == 0) {
    s.text(",,,,,,,,N");
    return s.finish();
  }
  if (fix.has_course)
    s.fixed(fix.course_deg, 2);
  s.text(",T,,M,");  // magnetic course: not known
  s.fixed(fix.speed_mps * kKnotsPerMps, 3);
  s.text(",N,");
  s.fixed(fix.speed_mps * kKmhPerMps, 3);
  s.text(",K,");
  s.put(mode_indicator(fix.quality));
  return s.finish();
}

std::size_t encode_gsa(const NmeaFixData& fix, std::span<char> out) {
  SentenceOut s(out, fix, "GSA,A,");  // A: the receiver chooses 2D/3D itself
  s.unsigned_int(fix.quality == 0 ? 1 : fix.fix_mode, 1);
  for (std::size_t i = 0; i < kNmeaGsaSlots; ++i) {
    s.comma();
    if (i < fix.prn_count && fix.prns[i] != 0)
      s.unsigned_int(fix.prns[i], 2);
  }
  s.comma();
  s.fixed(fix.pdop, 2);
  s.comma();
  s.fixed(fix.hdop, 2);
  s.comma();
  s.fixed(fix.vdop, 2);
  return s.finish();
}

std::size_t encode_nmea_cycle(const NmeaFixData& fix, std::span<char> out) {
  std::size_t total = 0;
  for (auto* encode : {encode_rmc, encode_vtg, encode_gga, encode_gsa}) {
    const std::size_t n = encode(fix, out.subspan(total));
    if (n == 0)
      return 0;
    total += n;
  }
  return total;
}

}  // namespace traverse::drivers::gps
