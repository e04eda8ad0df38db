#include "sim/faults/nmea_shift.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string_view>

namespace traverse::sim {
namespace {

constexpr std::size_t kMaxFields = 24;

struct Field {
  std::size_t begin = 0;
  std::size_t end = 0;  // exclusive
};

// "ddmm.mmmmm" (or "dddmm..." for longitude) and a hemisphere letter to signed degrees; the
// number of minute decimals is returned for writing back with the same resolution.
bool parse_coordinate(std::string_view value, std::string_view hemisphere, char positive,
                      char negative, double& degrees, int& decimals) {
  if (value.empty() || hemisphere.size() != 1)
    return false;
  double raw = 0.0;
  const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), raw);
  if (ec != std::errc{} || end != value.data() + value.size() || !std::isfinite(raw) || raw < 0.0)
    return false;
  const std::size_t dot = value.find('.');
  decimals = dot == std::string_view::npos ? 0 : static_cast<int>(value.size() - dot - 1);
  const double whole = std::floor(raw / 100.0);
  degrees = whole + (raw - whole * 100.0) / 60.0;
  if (hemisphere[0] == negative)
    degrees = -degrees;
  else if (hemisphere[0] != positive)
    return false;
  return true;
}

// Signed degrees back to "ddmm.mmmmm,H" with `decimals` minute decimals; returns the length.
int format_coordinate(double degrees, int degree_digits, int decimals, char positive, char negative,
                      char* out, std::size_t room) {
  const char hemisphere = degrees < 0.0 ? negative : positive;
  double magnitude = std::abs(degrees);
  int whole = static_cast<int>(std::floor(magnitude));
  const double scale = std::pow(10.0, decimals);
  double minutes = std::round((magnitude - whole) * 60.0 * scale) / scale;
  if (minutes >= 60.0) {  // rounding carried into the next degree
    minutes -= 60.0;
    ++whole;
  }
  return std::snprintf(out, room, "%0*d%0*.*f,%c", degree_digits, whole,
                       decimals > 0 ? 3 + decimals : 2, decimals, minutes, hemisphere);
}

}  // namespace

std::size_t shift_nmea_sentence(std::span<const char> sentence, const GeoFrame& frame,
                                double east_m, double north_m, std::span<char> out) {
  const std::string_view s(sentence.data(), sentence.size());
  const std::size_t star = s.rfind('*');
  if (s.size() < 7 || s[0] != '$' || star == std::string_view::npos || star < 6)
    return 0;
  const std::string_view type = s.substr(3, 3);
  std::size_t lat_field = 0;
  if (type == "RMC")
    lat_field = 3;
  else if (type == "GGA")
    lat_field = 2;
  else if (type == "GLL")
    lat_field = 1;
  else
    return 0;
  std::array<Field, kMaxFields> fields{};
  std::size_t count = 0;
  std::size_t begin = 0;
  for (std::size_t i = 0; i <= star && count < kMaxFields; ++i) {
    if (i == star || s[i] == ',') {
      fields[count++] = Field{begin, i};
      begin = i + 1;
    }
  }
  if (count < lat_field + 4)
    return 0;
  auto text = [&](std::size_t f) {
    return s.substr(fields[f].begin, fields[f].end - fields[f].begin);
  };
  double lat = 0.0;
  double lon = 0.0;
  int lat_decimals = 0;
  int lon_decimals = 0;
  if (!parse_coordinate(text(lat_field), text(lat_field + 1), 'N', 'S', lat, lat_decimals) ||
      !parse_coordinate(text(lat_field + 2), text(lat_field + 3), 'E', 'W', lon, lon_decimals))
    return 0;  // no fix: nothing to move
  double x = 0.0;
  double y = 0.0;
  frame.lat_lon_to_local(lat, lon, x, y);
  frame.local_to_lat_lon(x + east_m, y + north_m, lat, lon);

  // Head up to the latitude, the two new coordinates, the rest up to '*', then the checksum.
  std::size_t n = 0;
  const auto put = [&](std::string_view part) {
    if (n + part.size() > out.size())
      return false;
    std::memcpy(out.data() + n, part.data(), part.size());
    n += part.size();
    return true;
  };
  char coordinates[64];
  const int a = format_coordinate(lat, 2, lat_decimals, 'N', 'S', coordinates, 32);
  if (a <= 0 || a >= 31)
    return 0;
  coordinates[a] = ',';
  const int b = format_coordinate(lon, 3, lon_decimals, 'E', 'W', coordinates + a + 1, 31);
  if (b <= 0 || b >= 31)
    return 0;
  if (!put(s.substr(0, fields[lat_field].begin)) ||
      !put(std::string_view(coordinates, static_cast<std::size_t>(a + 1 + b))) ||
      !put(s.substr(fields[lat_field + 3].end, star - fields[lat_field + 3].end)))
    return 0;
  unsigned char checksum = 0;
  for (std::size_t i = 1; i < n; ++i)
    checksum = static_cast<unsigned char>(checksum ^ static_cast<unsigned char>(out[i]));
  char tail[4];
  std::snprintf(tail, sizeof tail, "*%02X", checksum);
  if (!put(std::string_view(tail, 3)))
    return 0;
  return n;
}

std::size_t NmeaPositionShifter::emit_line(std::span<char> out, std::size_t at) {
  // The line without its "\r\n", moved if it has a position; then the line end again.
  std::size_t body = length_;
  while (body > 0 && (line_[body - 1] == '\n' || line_[body - 1] == '\r'))
    --body;
  const std::size_t room = out.size() - at;
  std::array<char, kNmeaShiftLine> moved{};
  std::size_t m = 0;
  if (!overlong_)
    m = shift_nmea_sentence(std::span<const char>(line_.data(), body), frame_, east_m_, north_m_,
                            moved);
  const char* source = m > 0 ? moved.data() : line_.data();
  const std::size_t size = m > 0 ? m : body;
  const std::size_t ending = length_ - body;
  if (size + ending > room) {
    ++dropped_;
    return 0;
  }
  std::memcpy(out.data() + at, source, size);
  std::memcpy(out.data() + at + size, line_.data() + body, ending);
  moved_ += m > 0 ? 1 : 0;
  return size + ending;
}

std::size_t NmeaPositionShifter::feed(std::span<const char> in, std::span<char> out) {
  std::size_t written = 0;
  for (const char c : in) {
    if (length_ == line_.size()) {
      // Too long to be NMEA: what was kept goes out raw, and so does the rest of the line.
      overlong_ = true;
      if (written + length_ <= out.size()) {
        std::memcpy(out.data() + written, line_.data(), length_);
        written += length_;
      } else {
        ++dropped_;
      }
      length_ = 0;
    }
    line_[length_++] = c;
    if (c == '\n') {
      written += emit_line(out, written);
      length_ = 0;
      overlong_ = false;
    }
  }
  return written;
}

}  // namespace traverse::sim
