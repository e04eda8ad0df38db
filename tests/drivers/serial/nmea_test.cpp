// Known-answer tests of the NMEA parser against gpsd's regression logs (tests/fixtures/nmea):
// it accepts exactly the sentences gpsd echoed, rejects the rest for the right reason, and its
// per-cycle fixes carry gpsd's TPV times and positions.
#include "drivers/serial/nmea.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/alloc_guard.hpp"

namespace traverse::drivers::gps {
namespace {

std::string fixture(const std::string& name) {
  std::ifstream in(std::string(TRAVERSE_SOURCE_DIR) + "/tests/fixtures/nmea/" + name,
                   std::ios::binary);
  EXPECT_TRUE(in.good()) << name;
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::int64_t iso_to_ms(const std::string& t) {
  int y = 0, mo = 0, d = 0, h = 0, mi = 0, s = 0, ms = 0;
  EXPECT_EQ(std::sscanf(t.c_str(), "%d-%d-%dT%d:%d:%d.%dZ", &y, &mo, &d, &h, &mi, &s, &ms), 7) << t;
  return days_from_civil(y, mo, d) * 86'400'000 + ((h * 60 + mi) * 60 + s) * 1000 + ms;
}

// gpsd's regression harness drops '#' comment lines and reads the date from "# Date: ...".
struct Log {
  std::string bytes;
  int year = 0, month = 0, day = 0;
};

Log load_log(const std::string& name) {
  Log log;
  const std::string raw = fixture(name + ".log");
  std::size_t pos = 0;
  while (pos < raw.size()) {
    std::size_t end = raw.find('\n', pos);
    end = end == std::string::npos ? raw.size() : end + 1;
    const std::string line = raw.substr(pos, end - pos);
    if (!line.empty() && line[0] == '#') {
      if (line.rfind("# Date", 0) == 0)
        std::sscanf(line.c_str() + 6, "%*[ :=]%d-%d-%d", &log.year, &log.month, &log.day);
    } else {
      log.bytes += line;
    }
    pos = end;
  }
  return log;
}

struct Tpv {
  std::int64_t time_ms;
  double lat, lon;
  double mode;
  bool has_alt;
  double alt_msl;
};

struct Expected {
  std::vector<std::string> sentences;
  std::vector<Tpv> tpvs;  // those with time and position
};

bool json_number(const std::string& line, const std::string& key, double& out) {
  const std::size_t at = line.find("\"" + key + "\":");
  if (at == std::string::npos)
    return false;
  out = std::strtod(line.c_str() + at + key.size() + 3, nullptr);
  return true;
}

constexpr std::int64_t kMsPerWeek = 7LL * 86'400'000;

Expected load_chk(const std::string& name, std::int64_t shift_weeks = 0) {
  Expected e;
  std::istringstream in(fixture(name + ".log.chk"));
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r')
      line.pop_back();
    if (!line.empty() && line[0] == '$') {
      e.sentences.push_back(line);
    } else if (line.find("\"class\":\"TPV\"") != std::string::npos) {
      const std::size_t t = line.find("\"time\":\"");
      Tpv tpv{};
      if (t != std::string::npos && json_number(line, "lat", tpv.lat) &&
          json_number(line, "lon", tpv.lon)) {
        json_number(line, "mode", tpv.mode);
        tpv.has_alt = json_number(line, "altMSL", tpv.alt_msl);
        tpv.time_ms =
            iso_to_ms(line.substr(t + 8, line.find('"', t + 8) - t - 8)) - shift_weeks * kMsPerWeek;
        e.tpvs.push_back(tpv);
      }
    }
  }
  return e;
}

struct LogRun {
  std::vector<std::string> accepted;
  std::vector<std::string> rejected;
  std::vector<GpsFix> fixes;
  std::vector<GpsFix> flushed;  // completed by finish() at the end of the stream
  NmeaCounters counters;
};

// gpsd takes the date only from RMC and ZDA, never from the "# Date" comment; pass
// with_date to use it the way a caller would for a receiver that sends no date.
LogRun run_log(const Log& log, bool with_date = false) {
  LogRun r;
  NmeaParser parser;
  if (with_date && log.year != 0)
    parser.set_date(log.year, log.month, log.day);
  const auto* data = reinterpret_cast<const std::uint8_t*>(log.bytes.data());
  auto on_event = [&](NmeaEvent e, const NmeaParser& p) {
    (e == NmeaEvent::kAccepted ? r.accepted : r.rejected).emplace_back(p.sentence());
  };
  auto on_fix = [&](const GpsFix& f) { r.fixes.push_back(f); };
  parser.feed({data, log.bytes.size()}, on_event, on_fix);
  if (parser.finish() == NmeaEvent::kRejected)
    r.rejected.emplace_back(parser.sentence());
  if (parser.fix_ready())
    r.flushed.push_back(parser.fix());
  r.counters = parser.counters();
  return r;
}

struct Case {
  const char* name;
  std::uint64_t bad_checksum, no_checksum, truncated;
  // gpsd moved neo-m8n's 2015 dates forward by 1024 GPS weeks (its week-rollover guess); the
  // receiver's own RMC date is right, so the comparison undoes gpsd's shift.
  std::int64_t gpsd_shift_weeks = 0;
  // gpsd reports a cycle when it sees the sentence it learned ends cycles; a log that stops
  // before that sentence leaves its last cycle unreported there, while finish() reports it.
  bool gpsd_drops_last_cycle = false;
};

class GpsdLog : public ::testing::TestWithParam<Case> {};

TEST_P(GpsdLog, AcceptsExactlyWhatGpsdAccepted) {
  const Case c = GetParam();
  const LogRun r = run_log(load_log(c.name));
  const Expected e = load_chk(c.name);
  EXPECT_EQ(r.accepted, e.sentences);
  EXPECT_EQ(r.counters.accepted, e.sentences.size());
  EXPECT_EQ(r.counters.rejected[static_cast<std::size_t>(NmeaReject::kBadChecksum)],
            c.bad_checksum);
  EXPECT_EQ(r.counters.rejected[static_cast<std::size_t>(NmeaReject::kNoChecksum)], c.no_checksum);
  EXPECT_EQ(r.counters.rejected[static_cast<std::size_t>(NmeaReject::kTruncated)], c.truncated);
  EXPECT_EQ(r.counters.rejected[static_cast<std::size_t>(NmeaReject::kTooLong)], 0u);
}

TEST_P(GpsdLog, FixesCarryGpsdTimesAndPositions) {
  const Case c = GetParam();
  const LogRun r = run_log(load_log(c.name));
  const Expected e = load_chk(c.name, c.gpsd_shift_weeks);
  auto matches = [](const GpsFix& f, const Tpv& t) {
    return f.time_ms == t.time_ms && std::fabs(f.lat_deg - t.lat) < 1e-8 &&
           std::fabs(f.lon_deg - t.lon) < 1e-8;
  };
  std::size_t ours = 0;
  std::set<std::int64_t> our_times;
  std::vector<GpsFix> fixes = r.fixes;
  if (!c.gpsd_drops_last_cycle)
    fixes.insert(fixes.end(), r.flushed.begin(), r.flushed.end());
  for (const GpsFix& f : fixes) {
    if (!f.has_time || !f.has_position)
      continue;
    ++ours;
    our_times.insert(f.time_ms);
    bool found = false;
    const Tpv* last = nullptr;  // gpsd's report at the end of this cycle
    for (const Tpv& t : e.tpvs) {
      found = found || matches(f, t);
      if (t.time_ms == f.time_ms)
        last = &t;
    }
    if (last != nullptr) {
      EXPECT_EQ(f.mode, static_cast<int>(last->mode)) << c.name << " at " << f.time_ms;
      EXPECT_EQ(f.has_alt_msl, last->has_alt) << c.name << " at " << f.time_ms;
      if (f.has_alt_msl && last->has_alt) {
        EXPECT_NEAR(f.alt_msl_m, last->alt_msl, 1e-4) << c.name << " at " << f.time_ms;
      }
    }
    EXPECT_TRUE(found) << c.name << ": our fix at " << f.time_ms << " " << f.lat_deg << " "
                       << f.lon_deg << " is not among gpsd's TPVs";
  }
  std::set<std::int64_t> gpsd_times;
  for (const Tpv& t : e.tpvs)
    gpsd_times.insert(t.time_ms);
  EXPECT_EQ(our_times, gpsd_times) << c.name;
  EXPECT_EQ(ours, our_times.size()) << "one fix per cycle";
}

NmeaParser parse_text(const std::string& text, std::vector<GpsFix>* fixes = nullptr) {
  NmeaParser p;
  p.feed(
      {reinterpret_cast<const std::uint8_t*>(text.data()), text.size()},
      [](NmeaEvent, const NmeaParser&) {},
      [&](const GpsFix& f) {
        if (fixes != nullptr)
          fixes->push_back(f);
      });
  p.finish();
  if (fixes != nullptr && p.fix_ready())
    fixes->push_back(p.fix());
  return p;
}

TEST(Nmea, FeedAllocatesNothing) {
  const Log log = load_log("nmea-rtk");
  const auto* data = reinterpret_cast<const std::uint8_t*>(log.bytes.data());
  NmeaParser parser;
  std::uint64_t fixes = 0;
  std::size_t accepted_chars = 0;
  const auto allocations = test::allocations_in_steady_state(1, 5, [&] {
    parser.feed(
        {data, log.bytes.size()},
        [&](NmeaEvent e, const NmeaParser& p) {
          if (e == NmeaEvent::kAccepted)
            accepted_chars += p.sentence().size();
        },
        [&](const GpsFix& f) { fixes += f.has_position ? 1 : 0; });
    parser.finish();
  });
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(fixes, 100u);
  EXPECT_GT(accepted_chars, 0u);
  EXPECT_EQ(parser.counters().accepted, 6u * 244u);
}

TEST(Nmea, ResynchronisesAfterBinaryPackets) {
  // bu303-moving is SiRF binary only (gpsd's .chk shows NMEA that gpsd made from it): we find no
  // sentence in it and do not crash. Spliced between triton400's lines, it changes nothing.
  const Log binary = load_log("bu303-moving");
  const LogRun alone = run_log(binary);
  EXPECT_TRUE(alone.accepted.empty());
  EXPECT_EQ(alone.counters.accepted, 0u);
  EXPECT_EQ(alone.counters.rejected_total(), 0u);  // stray '$' bytes in binary are not sentences
  EXPECT_GT(alone.counters.garbage_bytes, 4000u);

  const Log text = load_log("triton400");
  Log mixed = text;
  mixed.bytes.clear();
  std::istringstream lines(text.bytes);
  std::string line;
  std::size_t at = 0;
  while (std::getline(lines, line)) {
    mixed.bytes += line + "\n";
    mixed.bytes += binary.bytes.substr(at % 4000, 97);
    mixed.bytes += "\r\n";
    at += 97;
  }
  const LogRun a = run_log(text);
  const LogRun b = run_log(mixed);
  EXPECT_EQ(b.accepted, a.accepted);
  ASSERT_EQ(b.fixes.size(), a.fixes.size());
  for (std::size_t i = 0; i < a.fixes.size(); ++i) {
    EXPECT_EQ(b.fixes[i].time_ms, a.fixes[i].time_ms);
    EXPECT_EQ(b.fixes[i].lat_deg, a.fixes[i].lat_deg);
  }
}

TEST(Nmea, RejectsOverLongSentencesAndRecovers) {
  const std::string good = "$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47\r\n";
  const std::string longer = "$GPTXT," + std::string(150, 'A') + "*00\r\n";
  NmeaParser p = parse_text(longer + good);
  EXPECT_EQ(p.counters().rejected[static_cast<std::size_t>(NmeaReject::kTooLong)], 1u);
  EXPECT_EQ(p.counters().accepted, 1u);
  // 120 characters is the limit, '$' to the last checksum digit.
  std::string body = "GPTXT," + std::string(kNmeaMaxSentence - 10, 'B');
  unsigned sum = 0;
  for (const char ch : body)
    sum ^= static_cast<unsigned char>(ch);
  char star[8];
  std::snprintf(star, sizeof star, "*%02X\r\n", sum);
  const std::string at_limit = "$" + body + star;
  ASSERT_EQ(at_limit.size(), kNmeaMaxSentence + 2);
  EXPECT_EQ(parse_text(at_limit).counters().accepted, 1u);
  EXPECT_EQ(parse_text("$" + body + "C" + star).counters().rejected_total(), 1u);
}

TEST(Nmea, RejectionReasons) {
  NmeaParser p = parse_text(
      "$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*48\r\n"  // checksum
      "$GPGGA,123519,4807.038,N\r\n"                                           // none
      "$GPGGA,123519,4807.0$GPVTG,054.7,T,034.4,M,005.5,N,010.2,K*48\r\n"      // cut by '$'
      "$GPGGA,1235\x01\x02\r\n"                                                // binary
      "$GPZDA,201530.00,04,07,2002,00,00*6\r\n"                                // one digit
      "$GPZDA,201530.00,04,07,2002,00,00*60\r\n"
      "$GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W*6A");  // cut at end
  const auto& r = p.counters().rejected;
  EXPECT_EQ(r[static_cast<std::size_t>(NmeaReject::kBadChecksum)], 1u);
  EXPECT_EQ(r[static_cast<std::size_t>(NmeaReject::kNoChecksum)], 1u);
  EXPECT_EQ(r[static_cast<std::size_t>(NmeaReject::kTruncated)], 3u);
  EXPECT_EQ(r[static_cast<std::size_t>(NmeaReject::kMalformed)], 1u);
  EXPECT_EQ(p.counters().accepted, 2u);
  EXPECT_STREQ(to_string(NmeaReject::kTooLong), "too_long");
}

// "$" + body + "*hh\r\n" with the right checksum, so only the values can be wrong.
std::string sentence(const std::string& body) {
  unsigned sum = 0;
  for (const char ch : body)
    sum ^= static_cast<unsigned char>(ch);
  char star[8];
  std::snprintf(star, sizeof star, "*%02X\r\n", sum);
  return "$" + body + star;
}

TEST(Nmea, ValidChecksumsWithAbsurdValuesAreRefusedAndCounted) {
  const std::size_t out_of_range = static_cast<std::size_t>(NmeaReject::kOutOfRange);
  // 100000 knots is 51,444 m/s; course 999.9 degrees; each refused whole, by its own reason.
  const char* const kAbsurd[] = {
      "GPRMC,123519,A,4807.038,N,01131.000,E,100000.0,084.4,230394,003.1,W",  // speed
      "GPRMC,123519,A,4807.038,N,01131.000,E,022.4,999.9,230394,003.1,W",     // course
      "GPRMC,123519,A,4807.038,N,01131.000,E,022.4,-0.5,230394,003.1,W",      // course < 0
      "GPVTG,054.7,T,034.4,M,005.5,N,95000.0,K",                              // km/h
      "GPVTG,361.0,T,034.4,M,005.5,N,010.2,K",                                // course
      "GPGGA,123519,4807.038,N,01131.000,E,1,08,250.0,545.4,M,46.9,M,,",      // HDOP
      "GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,99999.0,M,46.9,M,,",      // altitude
      "GPGSA,A,3,04,05,,09,12,,,24,,,,,2.5,-1.3,2.1",                         // HDOP < 0
      "GPGST,172814.0,0.006,0.023,0.020,273.6,-0.023,0.020,0.031",            // sigma < 0
  };
  for (const char* body : kAbsurd) {
    std::vector<GpsFix> fixes;
    NmeaParser p = parse_text(sentence(body), &fixes);
    EXPECT_EQ(p.counters().accepted, 0u) << body;
    EXPECT_EQ(p.counters().rejected[out_of_range], 1u) << body;
    EXPECT_EQ(p.counters().rejected_total(), 1u) << body;
    for (const GpsFix& f : fixes)
      EXPECT_FALSE(f.has_speed || f.has_course || f.has_position) << body;
  }
  EXPECT_STREQ(to_string(NmeaReject::kOutOfRange), "out_of_range");
  // The bounds themselves pass: 1000 knots (the COCOM limit), course 0 and 360, HDOP 99.99.
  NmeaParser p =
      parse_text(sentence("GPRMC,123519,A,4807.038,N,01131.000,E,1000.0,360.0,230394,003.1,W") +
                 sentence("GPVTG,0.0,T,034.4,M,005.5,N,010.2,K") +
                 sentence("GPGGA,123520,4807.038,N,01131.000,E,1,08,99.99,545.4,M,46.9,M,,"));
  EXPECT_EQ(p.counters().accepted, 3u);
  EXPECT_EQ(p.counters().rejected_total(), 0u);
}

TEST(Nmea, DecodesEveryTalkerAndTheFields) {
  std::vector<GpsFix> fixes;
  // Galileo GGA, BeiDou RMC and GSA, a GNSS GST, then a GLONASS ZDA: all one cycle, 08:00:01.
  parse_text(
      "$GAGGA,080001.25,3723.2475,S,12158.3416,W,4,14,0.8,17.5,M,-25.7,M,1.0,0000*4B\r\n"
      "$BDRMC,080001.25,A,3723.2475,S,12158.3416,W,1.0,275.3,050324,,,R*51\r\n"
      "$BDGSA,A,2,01,02,03,,,,,,,,,,1.9,0.9,1.6*24\r\n"
      "$GNGST,080001.25,1.2,0.5,0.4,12.0,0.015,0.012,0.031*73\r\n"
      "$GLZDA,080001.25,05,03,2024,00,00*76\r\n"
      "$PUBX,00,080001.25*3F\r\n",
      &fixes);
  ASSERT_EQ(fixes.size(), 1u);
  const GpsFix& f = fixes[0];
  EXPECT_EQ(f.time_ms, iso_to_ms("2024-03-05T08:00:01.250Z"));
  EXPECT_NEAR(f.lat_deg, -(37.0 + 23.2475 / 60.0), 1e-12);
  EXPECT_NEAR(f.lon_deg, -(121.0 + 58.3416 / 60.0), 1e-12);
  EXPECT_EQ(f.quality, 4);  // RTK fixed
  EXPECT_EQ(f.sats, 14);
  EXPECT_DOUBLE_EQ(f.hdop, 0.8);
  EXPECT_DOUBLE_EQ(f.alt_msl_m, 17.5);
  EXPECT_EQ(f.mode, 2);  // the explicit GSA mode wins over GGA's altitude
  EXPECT_NEAR(f.speed_mps, 1852.0 / 3600.0, 1e-12);
  EXPECT_DOUBLE_EQ(f.course_deg, 275.3);
  ASSERT_TRUE(f.has_error);
  EXPECT_DOUBLE_EQ(f.lat_sigma_m, 0.015);
  EXPECT_DOUBLE_EQ(f.alt_sigma_m, 0.031);
}

TEST(Nmea, EmptyFieldsMeanNoFix) {
  std::vector<GpsFix> fixes;
  parse_text("$GPGGA,,,,,,0,,,,M,,M,,*66\r\n$GPVTG,,T,,M,,N,,K,N*2C\r\n", &fixes);
  ASSERT_EQ(fixes.size(), 1u);
  EXPECT_FALSE(fixes[0].has_time_of_day);
  EXPECT_FALSE(fixes[0].has_position);
  EXPECT_FALSE(fixes[0].has_speed);
  EXPECT_FALSE(fixes[0].has_alt_msl);
  EXPECT_EQ(fixes[0].mode, 1);
  EXPECT_EQ(fixes[0].quality, 0);
}

TEST(Nmea, CallerDateRollsOverAtMidnight) {
  NmeaParser p;
  p.set_date(2011, 12, 31);
  std::vector<GpsFix> fixes;
  const std::string text =
      "$GPGGA,235959.50,3854.5087,N,07726.4523,W,1,10,2.0,268.8,M,-33.9,M,,*5D\r\n"
      "$GPGGA,000000.50,3854.5087,N,07726.4523,W,1,10,2.0,268.8,M,-33.9,M,,*5C\r\n";
  p.feed(
      {reinterpret_cast<const std::uint8_t*>(text.data()), text.size()},
      [](NmeaEvent, const NmeaParser&) {}, [&](const GpsFix& f) { fixes.push_back(f); });
  p.finish();
  fixes.push_back(p.fix());
  ASSERT_EQ(fixes.size(), 2u);
  EXPECT_EQ(fixes[0].time_ms, iso_to_ms("2011-12-31T23:59:59.500Z"));
  EXPECT_EQ(fixes[1].time_ms, iso_to_ms("2012-01-01T00:00:00.500Z"));
}

TEST(Nmea, DaysFromCivil) {
  EXPECT_EQ(days_from_civil(1970, 1, 1), 0);
  EXPECT_EQ(days_from_civil(2000, 3, 1), 11017);
  EXPECT_EQ(days_from_civil(2038, 1, 20), 24856);  // the day after 32-bit time_t ends
}

TEST(Nmea, Neo8mLastCycleThatGpsdNeverReported) {
  const LogRun r = run_log(load_log("neo-m8n"));
  ASSERT_EQ(r.flushed.size(), 1u);
  const GpsFix& f = r.flushed[0];
  // $GNRMC/$GNGGA,171948.00,4404.13902,N,12118.85371,W on 2015-03-18 (RMC date 180315).
  EXPECT_EQ(f.time_ms, iso_to_ms("2015-03-18T17:19:48.000Z"));
  EXPECT_NEAR(f.lat_deg, 44.0 + 4.13902 / 60.0, 1e-12);
  EXPECT_NEAR(f.lon_deg, -(121.0 + 18.85371 / 60.0), 1e-12);
  EXPECT_DOUBLE_EQ(f.alt_msl_m, 1139.4);
  EXPECT_EQ(f.sats, 12);
}

INSTANTIATE_TEST_SUITE_P(Fixtures, GpsdLog,
                         ::testing::Values(Case{"GPSmap-76S", 0, 0, 0},
                                           Case{"firefly-II", 23, 0, 0}, Case{"hemi", 0, 0, 0},
                                           Case{"holux-gm-210", 0, 1, 0},
                                           Case{"neo-m8n", 0, 0, 0, 1024, true},
                                           Case{"nmea-rtk", 0, 0, 0}, Case{"triton400", 0, 0, 1}),
                         [](const ::testing::TestParamInfo<Case>& param_info) {
                           std::string n = param_info.param.name;
                           for (char& ch : n)
                             if (ch == '-')
                               ch = '_';
                           return n;
                         });

}  // namespace
}  // namespace traverse::drivers::gps
