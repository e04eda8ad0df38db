// Incremental, allocation-free NMEA 0183 parser for the GPS receiver (DESIGN.md sections 3 and 5):
// bytes in, checked sentences and one GpsFix per reporting cycle out, resynchronising after garbage
// and binary packets. Errors are values; rejected sentences are counted by reason.
// See docs/serial-nmea.md for the sentences, limits and how it matches gpsd's fixtures.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

namespace traverse::drivers::gps {

// From '$' to the last checksum digit. The standard says 82 with CR LF; real receivers (RTK
// extensions, long GSA lists) send up to ~91, so we allow slack.
constexpr std::size_t kNmeaMaxSentence = 120;

enum class NmeaReject : std::uint8_t {
  kBadChecksum,  // *hh present but does not match
  kNoChecksum,   // line ended without *hh (gpsd rejects these too)
  kTooLong,      // more than kNmeaMaxSentence characters before the line end
  kTruncated,    // interrupted by a new '$', a non-text byte or the end of the stream
  kMalformed,    // bad address field or checksum syntax
  kOutOfRange,   // checksum good, but a value no receiver reports (see kNmeaMaxSpeedKnots, ...)
  kCount
};
constexpr std::size_t kNmeaRejectCount = static_cast<std::size_t>(NmeaReject::kCount);

// Bounds of physically possible values; a sentence with a value outside them is refused whole
// (kOutOfRange) although its checksum is good. Receivers stop reporting above 1000 knots (the
// COCOM export limit); a course is 0..360 degrees; HDOP is 0..100 (99.99 is the usual "none").
constexpr double kNmeaMaxSpeedKnots = 1000.0;
constexpr double kNmeaMaxHdop = 100.0;
constexpr double kNmeaMinAltitudeM = -1000.0;  // below the Dead Sea shore
constexpr double kNmeaMaxAltitudeM = 50000.0;  // above any ground vehicle's receiver
constexpr double kNmeaMaxSigmaM = 100000.0;    // GST error estimates
const char* to_string(NmeaReject reason);

enum class NmeaEvent : std::uint8_t { kNone, kAccepted, kRejected };

// One reporting cycle merged from every sentence carrying its time of day. Each value has a
// presence flag: a receiver without a fix sends empty fields, and those stay absent.
struct GpsFix {
  bool has_time = false;     // UTC date and time known
  std::int64_t time_ms = 0;  // UTC milliseconds since 1970-01-01
  bool has_time_of_day = false;
  std::int32_t time_of_day_ms = 0;
  bool has_position = false;
  double lat_deg = 0.0;
  double lon_deg = 0.0;
  bool has_alt_msl = false;
  double alt_msl_m = 0.0;
  bool has_mode = false;
  std::uint8_t mode = 0;  // 1 no fix, 2 2D, 3 3D
  bool has_quality = false;
  std::uint8_t quality = 0;  // GGA quality: 0 invalid, 1 GPS, 2 DGPS, 4 RTK fixed, 5 RTK float...
  bool has_sats = false;
  std::uint8_t sats = 0;  // satellites used (GGA)
  bool has_hdop = false;
  double hdop = 0.0;
  bool has_speed = false;
  double speed_mps = 0.0;
  bool has_course = false;
  double course_deg = 0.0;  // true
  bool has_sats_in_view = false;
  std::uint8_t sats_in_view = 0;  // GSV
  bool has_error = false;         // GST one-sigma errors
  double lat_sigma_m = 0.0;
  double lon_sigma_m = 0.0;
  double alt_sigma_m = 0.0;
};

struct NmeaCounters {
  std::uint64_t accepted = 0;  // framing and checksum good
  std::uint64_t decoded = 0;   // accepted and one of the sentence types we read
  std::array<std::uint64_t, kNmeaRejectCount> rejected{};
  std::uint64_t garbage_bytes = 0;  // bytes outside any sentence
  std::uint64_t fixes = 0;          // reporting cycles completed
  std::uint64_t rejected_total() const;
};

// Days since 1970-01-01 of a civil date (proleptic Gregorian).
std::int64_t days_from_civil(int year, int month, int day);

struct CivilDate {
  int year;
  int month;
  int day;
};

// The inverse: the proleptic Gregorian date of a day count since 1970-01-01.
CivilDate civil_from_days(std::int64_t days);

class NmeaParser {
 public:
  // One byte of the stream. After kAccepted/kRejected, sentence() holds the text (without CR LF).
  // fix_ready() tells whether this byte also completed a reporting cycle.
  NmeaEvent push(std::uint8_t byte);

  // End of stream: rejects a sentence in progress (kTruncated) and completes the open cycle.
  NmeaEvent finish();

  // Calls on_event(event, parser) for every accepted or rejected sentence and
  // on_fix(fix) for every completed cycle.
  template <class OnEvent, class OnFix>
  void feed(std::span<const std::uint8_t> bytes, OnEvent&& on_event, OnFix&& on_fix) {
    for (const std::uint8_t b : bytes) {
      const NmeaEvent e = push(b);
      if (fix_ready_)
        on_fix(fix_);
      if (e != NmeaEvent::kNone)
        on_event(e, *this);
    }
  }

  // The date for logs and receivers whose sentences carry none (no RMC/ZDA); a date from RMC or
  // ZDA replaces it. Rolls over at midnight when the time of day wraps.
  void set_date(int year, int month, int day);

  bool fix_ready() const { return fix_ready_; }
  const GpsFix& fix() const { return fix_; }
  std::string_view sentence() const { return {buffer_.data(), length_}; }
  NmeaReject last_reject() const { return last_reject_; }
  const NmeaCounters& counters() const { return counters_; }

 private:
  enum class State : std::uint8_t { kIdle, kSentence, kSkipLine };

  void start_sentence();
  NmeaEvent reject(NmeaReject reason);
  NmeaEvent end_of_line();
  void decode();
  void begin_cycle(std::int32_t time_of_day_ms);
  void complete_cycle();
  void set_date_days(std::int64_t days, bool from_receiver);

  std::array<char, kNmeaMaxSentence + 1> buffer_{};
  std::size_t length_ = 0;
  State state_ = State::kIdle;
  NmeaReject last_reject_ = NmeaReject::kMalformed;
  bool fix_ready_ = false;
  bool pending_restart_ = false;  // a '$' cut the last sentence; the buffer restarts next byte
  bool address_done_ = false;
  bool cycle_open_ = false;
  std::uint8_t mode_rank_ = 0;
  std::uint32_t last_type_ = 0;  // three letters packed, of the last sentence read this cycle
  std::uint32_t ender_candidate_ = 0;
  std::uint8_t ender_votes_ = 0;
  GpsFix current_{};
  GpsFix fix_{};
  bool has_date_ = false;
  bool date_from_receiver_ = false;
  std::int64_t date_days_ = 0;
  std::int32_t last_time_of_day_ms_ = -1;
  NmeaCounters counters_{};
};

}  // namespace traverse::drivers::gps
