#include "drivers/serial/nmea.hpp"

#include "firmware_like/rcs/ascii.hpp"

namespace traverse::drivers::gps {
namespace {

constexpr std::size_t kMaxFields = 40;
constexpr double kKnotsToMps = 1852.0 / 3600.0;
constexpr double kKmhToMps = 1000.0 / 3600.0;
constexpr std::int32_t kMsPerDay = 86'400'000;

// Mode sources, weakest first: a later, stronger one in the same cycle wins.
constexpr std::uint8_t kModeFromRmc = 1;
constexpr std::uint8_t kModeFromGga = 2;
constexpr std::uint8_t kModeFromGsa = 3;

struct Fields {
  std::array<std::string_view, kMaxFields> f{};
  std::size_t n = 0;
  std::string_view operator[](std::size_t i) const { return i < n ? f[i] : std::string_view{}; }
};

Fields split(std::string_view body) {
  Fields out;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= body.size() && out.n < kMaxFields; ++i) {
    if (i == body.size() || body[i] == ',') {
      out.f[out.n++] = body.substr(start, i - start);
      start = i + 1;
    }
  }
  return out;
}

bool is_digit(char c) {
  return rcs::is_decimal_digit(c);
}

int hex_value(char c) {
  return rcs::hex_digit_value(c);
}

bool parse_int(std::string_view s, std::int64_t& out) {
  if (s.empty() || s.size() > 18)
    return false;
  std::int64_t v = 0;
  for (const char c : s) {
    if (!is_digit(c))
      return false;
    v = v * 10 + (c - '0');
  }
  out = v;
  return true;
}

// A decimal number without exponent; integer mantissa and one division keep it exact to the
// last digit the receiver sent.
bool parse_decimal(std::string_view s, double& out) {
  bool negative = false;
  if (!s.empty() && (s[0] == '-' || s[0] == '+')) {
    negative = s[0] == '-';
    s.remove_prefix(1);
  }
  if (s.empty())
    return false;
  std::int64_t mantissa = 0;
  int digits = 0;
  int scale = 0;
  bool point = false;
  for (const char c : s) {
    if (c == '.') {
      if (point)
        return false;
      point = true;
      continue;
    }
    if (!is_digit(c))
      return false;
    if (digits < 18) {
      mantissa = mantissa * 10 + (c - '0');
      ++digits;
      if (point)
        ++scale;
    } else if (!point) {
      return false;  // integer part too large to be a real NMEA value
    }
  }
  if (digits == 0)
    return false;
  double v = static_cast<double>(mantissa);
  double p = 1.0;
  for (int i = 0; i < scale; ++i)
    p *= 10.0;
  v /= p;
  out = negative ? -v : v;
  return true;
}

// hhmmss[.f...] to milliseconds of the day; digits past the millisecond are dropped.
bool parse_time_of_day(std::string_view s, std::int32_t& out) {
  if (s.size() < 6)
    return false;
  for (std::size_t i = 0; i < 6; ++i)
    if (!is_digit(s[i]))
      return false;
  const int h = (s[0] - '0') * 10 + (s[1] - '0');
  const int m = (s[2] - '0') * 10 + (s[3] - '0');
  const int sec = (s[4] - '0') * 10 + (s[5] - '0');
  if (h > 23 || m > 59 || sec > 60)
    return false;
  int ms = 0;
  if (s.size() > 6) {
    if (s[6] != '.')
      return false;
    int scale = 100;
    for (std::size_t i = 7; i < s.size(); ++i) {
      if (!is_digit(s[i]))
        return false;
      ms += (s[i] - '0') * scale;
      scale /= 10;
    }
  }
  out = ((h * 60 + m) * 60 + sec) * 1000 + ms;
  return true;
}

// ddmm.mmmm / dddmm.mmmm with its hemisphere letter.
bool parse_angle(std::string_view value, std::string_view hemisphere, char negative, double& out) {
  double v = 0.0;
  if (!parse_decimal(value, v) || v < 0.0 || hemisphere.size() != 1)
    return false;
  const double degrees = static_cast<double>(static_cast<std::int64_t>(v / 100.0));
  const double minutes = v - degrees * 100.0;
  if (minutes >= 60.0)
    return false;
  const double angle = degrees + minutes / 60.0;
  out = hemisphere[0] == negative ? -angle : angle;
  return true;
}

bool parse_position(const Fields& f, std::size_t i, double& lat, double& lon) {
  return parse_angle(f[i], f[i + 1], 'S', lat) && parse_angle(f[i + 2], f[i + 3], 'W', lon) &&
         (f[i + 1] == "N" || f[i + 1] == "S") && (f[i + 3] == "E" || f[i + 3] == "W") &&
         lat <= 90.0 && lon <= 180.0 && lat >= -90.0 && lon >= -180.0;
}

// A decimal field that is either empty (no value) or inside [low, high].
bool empty_or_within(std::string_view field, double low, double high) {
  double v = 0.0;
  if (field.empty() || !parse_decimal(field, v))
    return true;  // empty or not a number: decode leaves it absent, as before
  return v >= low && v <= high;
}

// The values of the sentence types decode() reads, against the physical bounds of nmea.hpp.
bool values_plausible(const Fields& f) {
  const std::string_view address = f[0];
  if (address.size() != 5 || address[0] == 'P')
    return true;
  const std::string_view type = address.substr(2);
  const double max_kmh = kNmeaMaxSpeedKnots * kKnotsToMps * 3.6;
  if (type == "GGA")
    return empty_or_within(f[8], 0.0, kNmeaMaxHdop) &&
           empty_or_within(f[9], kNmeaMinAltitudeM, kNmeaMaxAltitudeM);
  if (type == "RMC")
    return empty_or_within(f[7], 0.0, kNmeaMaxSpeedKnots) && empty_or_within(f[8], 0.0, 360.0);
  if (type == "VTG")
    return empty_or_within(f[1], 0.0, 360.0) && empty_or_within(f[3], 0.0, 360.0) &&
           empty_or_within(f[5], 0.0, kNmeaMaxSpeedKnots) && empty_or_within(f[7], 0.0, max_kmh);
  if (type == "GSA")
    return empty_or_within(f[15], 0.0, kNmeaMaxHdop) && empty_or_within(f[16], 0.0, kNmeaMaxHdop) &&
           empty_or_within(f[17], 0.0, kNmeaMaxHdop);
  if (type == "GST")
    return empty_or_within(f[6], 0.0, kNmeaMaxSigmaM) &&
           empty_or_within(f[7], 0.0, kNmeaMaxSigmaM) && empty_or_within(f[8], 0.0, kNmeaMaxSigmaM);
  return true;
}

}  // namespace

const char* to_string(NmeaReject reason) {
  switch (reason) {
    case NmeaReject::kBadChecksum:
      return "bad_checksum";
    case NmeaReject::kNoChecksum:
      return "no_checksum";
    case NmeaReject::kTooLong:
      return "too_long";
    case NmeaReject::kTruncated:
      return "truncated";
    case NmeaReject::kMalformed:
      return "malformed";
    case NmeaReject::kOutOfRange:
      return "out_of_range";
    case NmeaReject::kCount:
      break;
  }
  return "unknown";
}

std::uint64_t NmeaCounters::rejected_total() const {
  std::uint64_t total = 0;
  for (const std::uint64_t r : rejected)
    total += r;
  return total;
}

std::int64_t days_from_civil(int year, int month, int day) {
  // H. Hinnant's algorithm: exact for every proleptic Gregorian date.
  const std::int64_t y = static_cast<std::int64_t>(year) - (month <= 2 ? 1 : 0);
  const std::int64_t era = (y >= 0 ? y : y - 399) / 400;
  const std::int64_t yoe = y - era * 400;
  const std::int64_t mp = (month + 9) % 12;
  const std::int64_t doy = (153 * mp + 2) / 5 + day - 1;
  const std::int64_t doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + doe - 719468;
}

CivilDate civil_from_days(std::int64_t z) {
  z += 719468;
  const std::int64_t era = (z >= 0 ? z : z - 146096) / 146097;
  const std::int64_t doe = z - era * 146097;
  const std::int64_t yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const std::int64_t doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const std::int64_t mp = (5 * doy + 2) / 153;
  const int day = static_cast<int>(doy - (153 * mp + 2) / 5 + 1);
  const int month = static_cast<int>(mp < 10 ? mp + 3 : mp - 9);
  const int year = static_cast<int>(yoe + era * 400 + (month <= 2 ? 1 : 0));
  return {year, month, day};
}

void NmeaParser::set_date(int year, int month, int day) {
  set_date_days(days_from_civil(year, month, day), false);
}

void NmeaParser::set_date_days(std::int64_t days, bool from_receiver) {
  date_days_ = days;
  has_date_ = true;
  date_from_receiver_ = from_receiver;
}

void NmeaParser::start_sentence() {
  buffer_[0] = '$';
  length_ = 1;
  address_done_ = false;
  state_ = State::kSentence;
}

NmeaEvent NmeaParser::reject(NmeaReject reason) {
  last_reject_ = reason;
  ++counters_.rejected[static_cast<std::size_t>(reason)];
  return NmeaEvent::kRejected;
}

NmeaEvent NmeaParser::push(std::uint8_t byte) {
  fix_ready_ = false;
  const char c = static_cast<char>(byte);
  switch (state_) {
    case State::kIdle:
      if (c == '$')
        start_sentence();
      else if (c != '\r' && c != '\n')
        ++counters_.garbage_bytes;
      return NmeaEvent::kNone;
    case State::kSkipLine:
      if (c == '$')
        start_sentence();
      else if (c == '\r' || c == '\n')
        state_ = State::kIdle;
      return NmeaEvent::kNone;
    case State::kSentence:
      break;
  }
  if (pending_restart_) {
    pending_restart_ = false;
    start_sentence();
  }
  if (c == '\r' || c == '\n') {
    state_ = State::kIdle;
    if (!address_done_) {
      counters_.garbage_bytes += length_;  // no address and no fields: not a sentence
      return NmeaEvent::kNone;
    }
    return end_of_line();
  }
  if (c == '$' && !address_done_) {
    counters_.garbage_bytes += length_;  // "$$": the first was not a sentence start
    start_sentence();
    return NmeaEvent::kNone;
  }
  if (c == '$') {
    // The previous sentence was cut short; report it, and this '$' starts the next one.
    const NmeaEvent e = reject(NmeaReject::kTruncated);
    // The rejected text stays visible to the caller until the next byte.
    pending_restart_ = true;
    return e;
  }
  if (byte < 0x20 || byte > 0x7e) {
    state_ = State::kIdle;  // a binary packet; resynchronise on the next '$'
    if (!address_done_) {
      counters_.garbage_bytes += length_ + 1;  // a '$' that was binary data too
      return NmeaEvent::kNone;
    }
    ++counters_.garbage_bytes;
    return reject(NmeaReject::kTruncated);
  }
  if (!address_done_) {
    // A '$' inside a binary packet is not a sentence start: drop it without a rejection.
    if (c == ',' || c == '*') {
      address_done_ = true;
    } else if (!((c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9')) || length_ > 8) {
      counters_.garbage_bytes += length_ + 1;
      state_ = State::kIdle;
      return NmeaEvent::kNone;
    }
  }
  if (length_ >= kNmeaMaxSentence) {
    state_ = State::kSkipLine;
    return reject(NmeaReject::kTooLong);
  }
  buffer_[length_++] = c;
  return NmeaEvent::kNone;
}

NmeaEvent NmeaParser::end_of_line() {
  const std::string_view s(buffer_.data(), length_);
  const std::size_t star = s.rfind('*');
  if (star == std::string_view::npos)
    return reject(NmeaReject::kNoChecksum);
  if (star + 3 != s.size())
    return reject(NmeaReject::kMalformed);
  const int hi = hex_value(s[star + 1]);
  const int lo = hex_value(s[star + 2]);
  if (hi < 0 || lo < 0)
    return reject(NmeaReject::kMalformed);
  unsigned sum = 0;
  for (std::size_t i = 1; i < star; ++i)
    sum ^= static_cast<unsigned char>(s[i]);
  if (sum != static_cast<unsigned>(hi * 16 + lo))
    return reject(NmeaReject::kBadChecksum);
  // Address: talker + type (or P + maker + type), letters and digits only.
  std::size_t address = 1;
  while (address < star && s[address] != ',')
    ++address;
  if (address < 4)
    return reject(NmeaReject::kMalformed);
  for (std::size_t i = 1; i < address; ++i) {
    const char a = s[i];
    if (!((a >= 'A' && a <= 'Z') || is_digit(a)))
      return reject(NmeaReject::kMalformed);
  }
  // A good checksum proves only that the bytes arrived as sent, not that the receiver (or
  // whoever wrote them) reported something possible.
  if (!values_plausible(split(std::string_view(s.data() + 1, star - 1))))
    return reject(NmeaReject::kOutOfRange);
  ++counters_.accepted;
  decode();
  return NmeaEvent::kAccepted;
}

NmeaEvent NmeaParser::finish() {
  fix_ready_ = false;
  NmeaEvent e = NmeaEvent::kNone;
  if (state_ == State::kSentence) {
    if (pending_restart_) {
      pending_restart_ = false;
      start_sentence();
    }
    e = reject(NmeaReject::kTruncated);
  }
  state_ = State::kIdle;
  if (cycle_open_)
    complete_cycle();
  return e;
}

void NmeaParser::begin_cycle(std::int32_t time_of_day_ms) {
  if (cycle_open_ && current_.has_time_of_day && current_.time_of_day_ms != time_of_day_ms) {
    // Learn which sentence ends a cycle, as gpsd does: after two cycles agree, that sentence
    // completes the cycle at once instead of waiting for the next one to start.
    if (last_type_ == ender_candidate_) {
      if (ender_votes_ < 2)
        ++ender_votes_;
    } else {
      ender_candidate_ = last_type_;
      ender_votes_ = 1;
    }
    complete_cycle();
  }
  if (!cycle_open_ && fix_.has_time_of_day && fix_.time_of_day_ms == time_of_day_ms &&
      ender_votes_ >= 2) {
    // A sentence of the cycle we completed early: the guess was wrong. Reopen it and unlearn.
    current_ = fix_;
    current_.has_time = false;
    cycle_open_ = true;
    ender_votes_ = 0;
    ender_candidate_ = 0;
    return;
  }
  if (!cycle_open_) {
    current_ = GpsFix{};
    mode_rank_ = 0;
    cycle_open_ = true;
  }
  if (!current_.has_time_of_day) {
    // A date from the caller rolls over when the time of day wraps past midnight.
    if (has_date_ && !date_from_receiver_ && last_time_of_day_ms_ >= 0 &&
        time_of_day_ms + kMsPerDay / 2 < last_time_of_day_ms_)
      ++date_days_;
    last_time_of_day_ms_ = time_of_day_ms;
    current_.has_time_of_day = true;
    current_.time_of_day_ms = time_of_day_ms;
  }
}

void NmeaParser::complete_cycle() {
  if (current_.has_time_of_day && has_date_) {
    current_.has_time = true;
    current_.time_ms = date_days_ * kMsPerDay + current_.time_of_day_ms;
  }
  fix_ = current_;
  fix_ready_ = true;
  cycle_open_ = false;
  ++counters_.fixes;
}

void NmeaParser::decode() {
  const std::size_t star = length_ - 3;
  const Fields f = split(std::string_view(buffer_.data() + 1, star - 1));
  const std::string_view address = f[0];
  if (address.size() != 5 || address[0] == 'P')
    return;  // proprietary or unknown: accepted, not read
  const std::string_view type = address.substr(2);
  const std::uint32_t code = static_cast<std::uint32_t>(static_cast<unsigned char>(type[0])) << 16 |
                             static_cast<std::uint32_t>(static_cast<unsigned char>(type[1])) << 8 |
                             static_cast<unsigned char>(type[2]);

  // Sentences that carry a time of day start or join that cycle; the others join the open one.
  std::int32_t tod = 0;
  std::string_view time_field;
  if (type == "GGA" || type == "RMC" || type == "ZDA" || type == "GST")
    time_field = f[1];
  else if (type == "GLL")
    time_field = f[5];
  else if (type != "VTG" && type != "GSA" && type != "GSV")
    return;
  ++counters_.decoded;
  if (!time_field.empty() && parse_time_of_day(time_field, tod)) {
    begin_cycle(tod);
  } else if (!cycle_open_) {
    current_ = GpsFix{};
    mode_rank_ = 0;
    cycle_open_ = true;
  }
  GpsFix& x = current_;
  auto set_mode = [&](std::uint8_t mode, std::uint8_t rank) {
    if (rank >= mode_rank_) {
      x.has_mode = true;
      x.mode = mode;
      mode_rank_ = rank;
    }
  };
  // RMC and GLL say "valid fix" but not 2D or 3D: keep what the last cycle knew, as gpsd does.
  auto position_mode = [&]() -> std::uint8_t { return fix_.has_mode && fix_.mode == 3 ? 3 : 2; };
  double lat = 0.0;
  double lon = 0.0;
  double v = 0.0;
  std::int64_t n = 0;

  if (type == "GGA") {
    if (parse_int(f[6], n) && n <= 9) {
      x.has_quality = true;
      x.quality = static_cast<std::uint8_t>(n);
    }
    bool fixed = x.has_quality && x.quality > 0;
    if (parse_int(f[7], n) && n <= 255) {
      x.has_sats = true;
      x.sats = static_cast<std::uint8_t>(n);
      // A "fix" from no satellites is a receiver coasting on stale data: gpsd drops it too.
      if (n == 0)
        fixed = false;
    }
    if (parse_decimal(f[8], v)) {
      x.has_hdop = true;
      x.hdop = v;
    }
    bool has_alt = false;
    if (fixed && parse_position(f, 2, lat, lon)) {
      x.has_position = true;
      x.lat_deg = lat;
      x.lon_deg = lon;
      if (parse_decimal(f[9], v)) {
        x.has_alt_msl = true;
        x.alt_msl_m = v;
        has_alt = true;
      }
    }
    if (x.has_quality)
      set_mode(fixed ? (has_alt ? 3 : 2) : 1, kModeFromGga);
  } else if (type == "RMC") {
    const bool valid = f[2] == "A";
    std::int64_t date = 0;
    // gpsd ignores the whole of a 'V' (void) RMC, date included; so do we.
    if (valid && f[9].size() == 6 && parse_int(f[9], date) && date != 0) {
      const int day = static_cast<int>(date / 10000);
      const int month = static_cast<int>(date / 100 % 100);
      const int yy = static_cast<int>(date % 100);
      if (day >= 1 && day <= 31 && month >= 1 && month <= 12)
        set_date_days(days_from_civil(yy < 80 ? 2000 + yy : 1900 + yy, month, day), true);
    }
    if (valid && parse_position(f, 3, lat, lon)) {
      x.has_position = true;
      x.lat_deg = lat;
      x.lon_deg = lon;
      if (parse_decimal(f[7], v)) {
        x.has_speed = true;
        x.speed_mps = v * kKnotsToMps;
      }
      if (parse_decimal(f[8], v)) {
        x.has_course = true;
        x.course_deg = v;
      }
    }
    set_mode(valid ? position_mode() : 1, kModeFromRmc);
  } else if (type == "GLL") {
    if (f[6] == "A" && parse_position(f, 1, lat, lon)) {
      x.has_position = true;
      x.lat_deg = lat;
      x.lon_deg = lon;
      set_mode(position_mode(), kModeFromRmc);
    }
  } else if (type == "VTG") {
    if (parse_decimal(f[1], v)) {
      x.has_course = true;
      x.course_deg = v;
    }
    if (parse_decimal(f[5], v)) {
      x.has_speed = true;
      x.speed_mps = v * kKnotsToMps;
    } else if (parse_decimal(f[7], v)) {
      x.has_speed = true;
      x.speed_mps = v * kKmhToMps;
    }
  } else if (type == "GSA") {
    if (parse_int(f[2], n) && n >= 1 && n <= 3)
      set_mode(static_cast<std::uint8_t>(n), kModeFromGsa);
    if (!x.has_hdop && parse_decimal(f[16], v)) {
      x.has_hdop = true;
      x.hdop = v;
    }
  } else if (type == "GSV") {
    if (parse_int(f[3], n) && n <= 255) {
      x.has_sats_in_view = true;
      x.sats_in_view = static_cast<std::uint8_t>(n);
    }
  } else if (type == "ZDA") {
    std::int64_t day = 0;
    std::int64_t month = 0;
    std::int64_t year = 0;
    if (parse_int(f[2], day) && parse_int(f[3], month) && parse_int(f[4], year) && day >= 1 &&
        day <= 31 && month >= 1 && month <= 12 && year >= 1980 && year < 10000)
      set_date_days(
          days_from_civil(static_cast<int>(year), static_cast<int>(month), static_cast<int>(day)),
          true);
  } else if (type == "GST") {
    double la = 0.0;
    double lo = 0.0;
    double al = 0.0;
    if (parse_decimal(f[6], la) && parse_decimal(f[7], lo) && parse_decimal(f[8], al)) {
      x.has_error = true;
      x.lat_sigma_m = la;
      x.lon_sigma_m = lo;
      x.alt_sigma_m = al;
    }
  }
  // A GSV group ends the cycle only with its last part.
  std::int64_t part = 0;
  std::int64_t parts = 0;
  if (type != "GSV" || (parse_int(f[1], parts) && parse_int(f[2], part) && part == parts))
    last_type_ = code;
  if (ender_votes_ >= 2 && code == ender_candidate_ && current_.has_time_of_day)
    complete_cycle();
}

}  // namespace traverse::drivers::gps
