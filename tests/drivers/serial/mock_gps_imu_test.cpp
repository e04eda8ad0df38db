// The GPS and IMU drivers against mock peers on pseudo-terminals (DESIGN.md section 5): the NMEA
// encoders' known answers, then SerialPort + NmeaParser / ImuFrameParser reading scripted tracks
// in 10 ms simulated steps, with a bad checksum, garbage and a GPS hang-up with reconnect.
#include <gtest/gtest.h>
#include <poll.h>

#include <array>
#include <cmath>
#include <fstream>
#include <memory>
#include <numbers>
#include <span>
#include <string>
#include <string_view>

#include "drivers/imu/imu_frame.hpp"
#include "drivers/serial/nmea.hpp"
#include "drivers/serial/nmea_writer.hpp"
#include "drivers/serial/serial_port.hpp"
#include "tests/drivers/serial/mock_peers.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/support/pty_pair.hpp"

namespace traverse::test {
namespace {

using drivers::gps::GpsFix;
using drivers::gps::NmeaEvent;
using drivers::gps::NmeaFixData;
using drivers::gps::NmeaParser;
using drivers::gps::NmeaReject;
using drivers::imu::ImuFrameParser;
using drivers::imu::ImuSample;
using drivers::serial::ReadStatus;
using drivers::serial::SerialError;
using drivers::serial::SerialPort;

constexpr rcs::Nanos kStep = 10 * rcs::kNanosPerMilli;
constexpr std::int64_t kMsPerDay = 86'400'000;

// 2015-03-18 17:19:26.000 UTC, the neo-m8n fixture's cycle.
constexpr std::int64_t kNeoTimeMs = 16'512 * kMsPerDay + (17 * 3600 + 19 * 60 + 26) * 1000;

std::string_view text(std::span<const char> s, std::size_t n) {
  return {s.data(), n};
}

// The fix the NEO-M8N log reports at 17:19:26 (tests/fixtures/nmea/neo-m8n.log, lines 10-13).
NmeaFixData neo_m8n_fix() {
  NmeaFixData f;
  f.talker = {'G', 'N'};
  f.time_ms = kNeoTimeMs;
  f.lat_deg = 44.0 + 4.14063 / 60.0;
  f.lon_deg = -(121.0 + 18.85478 / 60.0);
  f.alt_msl_m = 1147.2;
  f.geoid_separation_m = -21.3;
  f.quality = 1;
  f.sats = 12;
  f.hdop = 0.91;
  f.pdop = 1.56;
  f.vdop = 1.27;
  f.speed_mps = 0.2164 / 3.6;  // the receiver's 0.117 kn and 0.216 km/h
  f.has_course = false;        // stationary: the receiver left course empty
  f.fix_mode = 3;
  f.prns = {1, 11, 31, 14, 22, 32, 4, 25, 3};
  f.prn_count = 9;
  return f;
}

bool fixture_has_line(const std::string& line) {
  std::ifstream in(std::string(TRAVERSE_SOURCE_DIR) + "/tests/fixtures/nmea/neo-m8n.log");
  std::string l;
  while (std::getline(in, l))
    if (l == line || l == line + "\r")  // the log has CR LF line ends
      return true;
  return false;
}

TEST(NmeaWriter, ReproducesTheNeoM8nSentencesByteForByte) {
  const NmeaFixData fix = neo_m8n_fix();
  std::array<char, drivers::gps::kNmeaMaxEncoded> out{};
  const char* expected[] = {
      "$GNRMC,171926.00,A,4404.14063,N,12118.85478,W,0.117,,180315,,,A*76",
      "$GNVTG,,T,,M,0.117,N,0.216,K,A*3F",
      "$GNGGA,171926.00,4404.14063,N,12118.85478,W,1,12,0.91,1147.2,M,-21.3,M,,*44",
      "$GNGSA,A,3,01,11,31,14,22,32,04,25,03,,,,1.56,0.91,1.27*15",
  };
  decltype(&drivers::gps::encode_gga) encoders[] = {
      drivers::gps::encode_rmc, drivers::gps::encode_vtg, drivers::gps::encode_gga,
      drivers::gps::encode_gsa};
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(fixture_has_line(expected[i])) << expected[i];
    const std::size_t n = encoders[i](fix, out);
    EXPECT_EQ(text(out, n), std::string(expected[i]) + "\r\n");
  }
}

GpsFix parse_cycle(const NmeaFixData& fix, NmeaParser& parser) {
  std::array<char, 4 * drivers::gps::kNmeaMaxEncoded> out{};
  const std::size_t n = drivers::gps::encode_nmea_cycle(fix, out);
  EXPECT_GT(n, 0u);
  GpsFix got;
  int fixes = 0;
  for (std::size_t i = 0; i < n; ++i) {
    parser.push(static_cast<std::uint8_t>(out[i]));
    if (parser.fix_ready()) {
      got = parser.fix();
      ++fixes;
    }
  }
  parser.finish();
  if (parser.fix_ready()) {
    got = parser.fix();
    ++fixes;
  }
  EXPECT_EQ(fixes, 1);
  return got;
}

TEST(NmeaWriter, RoundTripsThroughTheParser) {
  struct Case {
    double lat, lon, alt, speed, course;
    std::uint8_t quality;
  };
  const Case cases[] = {
      {44.06901050, -121.31424633, 1147.2, 0.06, 0.0, 1},
      {-33.86881234, 151.20929876, -12.5, 13.2, 271.25, 2},
      {0.0, 0.0, 0.0, 0.0, 0.0, 4},
      {12.99999999, -0.99999999, 5.0, 1.0, 359.99, 5},  // minutes round up into the degrees
      {89.5, 179.99, 100.0, 250.0, 90.0, 1},
  };
  for (const Case& c : cases) {
    NmeaFixData fix = neo_m8n_fix();
    fix.time_ms = kNeoTimeMs + 1400;
    fix.lat_deg = c.lat;
    fix.lon_deg = c.lon;
    fix.alt_msl_m = c.alt;
    fix.speed_mps = c.speed;
    fix.has_course = true;
    fix.course_deg = c.course;
    fix.quality = c.quality;
    NmeaParser parser;
    const GpsFix got = parse_cycle(fix, parser);
    EXPECT_EQ(parser.counters().rejected_total(), 0u);
    EXPECT_EQ(parser.counters().decoded, 4u);
    ASSERT_TRUE(got.has_time && got.has_position && got.has_alt_msl);
    EXPECT_EQ(got.time_ms, fix.time_ms);
    EXPECT_NEAR(got.lat_deg, c.lat, 1e-7);
    EXPECT_NEAR(got.lon_deg, c.lon, 1e-7);
    EXPECT_NEAR(got.alt_msl_m, c.alt, 0.05 + 1e-9);
    EXPECT_EQ(got.quality, c.quality);
    EXPECT_EQ(got.sats, 12);
    EXPECT_EQ(got.mode, 3);
    EXPECT_NEAR(got.hdop, 0.91, 1e-9);
    EXPECT_NEAR(got.speed_mps, c.speed, 0.0005 * 1852.0 / 3600.0 + 1e-9);
    ASSERT_TRUE(got.has_course);
    EXPECT_NEAR(got.course_deg, c.course, 0.005 + 1e-9);
  }
}

TEST(NmeaWriter, NoFixFourDecimalsAndLimits) {
  NmeaFixData fix = neo_m8n_fix();
  fix.quality = 0;
  fix.sats = 0;
  fix.hdop = 99.99;
  NmeaParser parser;
  const GpsFix none = parse_cycle(fix, parser);
  EXPECT_EQ(parser.counters().rejected_total(), 0u);
  EXPECT_FALSE(none.has_position);
  EXPECT_FALSE(none.has_alt_msl);
  EXPECT_EQ(none.mode, 1);

  std::array<char, drivers::gps::kNmeaMaxEncoded> out{};
  fix = neo_m8n_fix();
  fix.talker = {'G', 'P'};
  fix.minute_decimals = 4;
  fix.lat_deg = -(26.0 + 38.1726 / 60.0);  // triton400's position, mirrored south and east
  fix.lon_deg = 80.0 + 11.3892 / 60.0;
  const std::size_t n = drivers::gps::encode_gga(fix, out);
  EXPECT_EQ(text(out, n).substr(0, 46), "$GPGGA,171926.00,2638.1726,S,08011.3892,E,1,12");

  EXPECT_EQ(drivers::gps::encode_gga(fix, std::span<char>(out).first(40)), 0u);  // too small
  fix.lat_deg = std::nan("");
  EXPECT_EQ(drivers::gps::encode_gga(fix, out), 0u);
  fix = neo_m8n_fix();
  fix.time_ms = -1;
  EXPECT_EQ(drivers::gps::encode_rmc(fix, out), 0u);
}

TEST(NmeaWriter, EncodesWithoutAllocating) {
  NmeaFixData fix = neo_m8n_fix();
  std::array<char, 4 * drivers::gps::kNmeaMaxEncoded> out{};
  std::size_t total = 0;
  const auto allocations = allocations_in_steady_state(2, 200, [&] {
    fix.time_ms += 200;
    total += drivers::gps::encode_nmea_cycle(fix, out);
  });
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(total, 0u);
}

// --- the drivers against the mocks ---------------------------------------------------------

// Reads until the port has taken `expected` bytes in all. A pty delivers through a kernel work
// queue, so a write on the master may not be readable at once: wait in poll(2), bounded (a
// missing byte fails the test through the count, never through a clock).
template <class Sink>
ReadStatus drain(SerialPort& port, std::uint64_t expected, rcs::Nanos now,
                 std::span<std::uint8_t> buffer, Sink&& sink) {
  for (int waits = 0; port.counters().bytes_read < expected && waits < 500;) {
    const drivers::serial::ReadResult r = port.read(buffer, now);
    if (r.status == ReadStatus::kBytes) {
      sink(std::span<const std::uint8_t>(buffer.data(), r.bytes));
      continue;
    }
    if (r.status == ReadStatus::kClosed)
      return ReadStatus::kClosed;
    pollfd p{port.fd(), POLLIN, 0};
    ::poll(&p, 1, 20);
    ++waits;
  }
  return port.counters().bytes_read >= expected ? ReadStatus::kBytes : ReadStatus::kNone;
}

// The GPS side of a run: port, parser and the fixes it produced, in fixed storage.
struct GpsReceiver {
  static constexpr std::size_t kMaxFixes = 64;
  SerialPort port;
  NmeaParser parser;
  std::array<GpsFix, kMaxFixes> fixes{};
  std::size_t fix_count = 0;
  std::array<std::uint8_t, 128> buffer{};

  void take(const GpsFix& fix) {
    if (fix_count < kMaxFixes)
      fixes[fix_count++] = fix;
  }
  ReadStatus read(std::uint64_t expected, rcs::Nanos now) {
    return drain(port, expected, now, buffer, [&](std::span<const std::uint8_t> bytes) {
      parser.feed(
          bytes, [](NmeaEvent, const NmeaParser&) {}, [&](const GpsFix& f) { take(f); });
    });
  }
  void finish() {
    parser.finish();
    if (parser.fix_ready())
      take(parser.fix());
  }
};

struct ImuReceiver {
  static constexpr std::size_t kMaxSamples = 1024;
  SerialPort port;
  ImuFrameParser parser;
  std::array<ImuSample, kMaxSamples> samples{};
  std::size_t sample_count = 0;
  std::array<std::uint8_t, 64> buffer{};  // smaller than two frames: frames arrive split

  ReadStatus read(std::uint64_t expected, rcs::Nanos now) {
    return drain(port, expected, now, buffer, [&](std::span<const std::uint8_t> bytes) {
      std::span<const std::byte> rest = std::as_bytes(bytes);
      while (!rest.empty()) {
        ImuSample s;
        const auto r = parser.feed(rest, s);
        rest = rest.subspan(r.consumed);
        if (r.frame && sample_count < kMaxSamples)
          samples[sample_count++] = s;
      }
    });
  }
};

// The script: 2 m/s north and 1 m/s east from the NEO-M8N's position and time.
GpsScript track() {
  GpsScript s;
  s.start = neo_m8n_fix();
  s.start.has_course = true;
  s.north_mps = 2.0;
  s.east_mps = 1.0;
  return s;
}

// Known answers for cycle k, from the script alone (not from the mock).
std::int64_t expected_time_ms(std::uint32_t k) {
  return kNeoTimeMs + 200 * static_cast<std::int64_t>(k);
}
double expected_lat(std::uint32_t k) {
  return 44.0690105 + 2.0 * 0.2 * k / (6'371'000.0 * std::numbers::pi / 180.0);
}
double expected_lon(std::uint32_t k) {
  return -121.3142463333 + 1.0 * 0.2 * k /
                               (6'371'000.0 * std::numbers::pi / 180.0 *
                                std::cos(44.0690105 * std::numbers::pi / 180.0));
}

void expect_fix_of_cycle(const GpsFix& fix, std::uint32_t k) {
  EXPECT_TRUE(fix.has_time && fix.has_position) << "cycle " << k;
  EXPECT_EQ(fix.time_ms, expected_time_ms(k)) << "cycle " << k;
  EXPECT_NEAR(fix.lat_deg, expected_lat(k), 1e-7) << "cycle " << k;
  EXPECT_NEAR(fix.lon_deg, expected_lon(k), 1e-7) << "cycle " << k;
  EXPECT_NEAR(fix.speed_mps, std::sqrt(5.0), 0.001) << "cycle " << k;
  EXPECT_NEAR(fix.course_deg, 26.565, 0.006) << "cycle " << k;
}

TEST(MockGpsImu, FixesAndSamplesArriveThroughPtysDespiteFaults) {
  PtyPair gps_pty;
  PtyPair imu_pty;
  ASSERT_TRUE(gps_pty.ok() && imu_pty.ok());
  GpsReceiver gps;
  ImuReceiver imu;
  ASSERT_EQ(gps.port.open(gps_pty.slave_path(), 115200), SerialError::kNone);
  ASSERT_EQ(imu.port.open(imu_pty.slave_path(), 115200), SerialError::kNone);
  MockGps mock_gps(gps_pty, track());
  ImuScript imu_script;
  imu_script.yaw_rate_rad_s = 0.25f;
  imu_script.start_sequence = 65'400;  // wraps during the run
  imu_script.start_timestamp_us = 4'294'000'000u;
  MockImu mock_imu(imu_pty, imu_script);

  // 5 s: 25 GPS cycles and 500 IMU frames. Faults: cycle 4's GGA checksum, 200 bytes of garbage
  // before GPS cycle 8, 100 bytes thick with sync pairs before IMU frame 251.
  int step = 0;
  bool writes_ok = true;
  bool reads_ok = true;
  const auto allocations = allocations_in_steady_state(20, 480, [&] {
    const rcs::Nanos now = step * kStep;
    if (step == 70)
      mock_gps.corrupt_next_checksum();
    if (step == 150)
      mock_gps.inject_garbage(200);
    if (step == 250)
      mock_imu.inject_garbage(100);
    writes_ok = mock_gps.step(now) && mock_imu.step(now) && writes_ok;
    reads_ok = gps.read(mock_gps.bytes_written(), now) == ReadStatus::kBytes &&
               imu.read(mock_imu.bytes_written(), now) == ReadStatus::kBytes && reads_ok;
    ++step;
  });
  EXPECT_EQ(allocations, 0u) << "read + parse (and the mocks' writes) must not allocate";
  EXPECT_TRUE(writes_ok);
  EXPECT_TRUE(reads_ok);
  gps.finish();

  // GPS: every cycle, in order, with the scripted time and position.
  EXPECT_EQ(mock_gps.cycles_sent(), 25u);
  ASSERT_EQ(gps.fix_count, 25u);
  for (std::uint32_t k = 0; k < 25; ++k) {
    const GpsFix& fix = gps.fixes[k];
    expect_fix_of_cycle(fix, k);
    EXPECT_EQ(fix.mode, 3);
    if (k == 4) {  // its GGA was refused: RMC still gave position, but no altitude or quality
      EXPECT_FALSE(fix.has_alt_msl);
      EXPECT_FALSE(fix.has_quality);
    } else {
      EXPECT_TRUE(fix.has_alt_msl) << k;
      EXPECT_NEAR(fix.alt_msl_m, 1147.2, 1e-9);
      EXPECT_EQ(fix.sats, 12);
    }
  }
  const auto& counters = gps.parser.counters();
  EXPECT_EQ(counters.rejected[static_cast<std::size_t>(NmeaReject::kBadChecksum)], 1u);
  EXPECT_EQ(counters.rejected_total(), 1u);
  EXPECT_EQ(counters.accepted, 25u * 4 - 1);
  // CR and LF among the noise end "lines" rather than count as garbage.
  EXPECT_GT(counters.garbage_bytes, 180u);

  // IMU: every frame in order with the scripted yaw rate, across the sequence and clock wraps.
  ASSERT_EQ(imu.sample_count, 500u);
  for (std::uint32_t i = 0; i < 500; ++i) {
    const ImuSample& s = imu.samples[i];
    EXPECT_EQ(s.sequence, static_cast<std::uint16_t>(65'400 + i)) << i;
    EXPECT_EQ(s.timestamp_us, static_cast<std::uint32_t>(4'294'000'000u + 10'000u * i)) << i;
    EXPECT_EQ(s.gyro_rad_s[2], 0.25f) << i;
    EXPECT_EQ(s.gyro_rad_s[0], 0.0f);
    EXPECT_EQ(s.accel_m_s2[2], 9.80665f);
  }
  EXPECT_EQ(imu.parser.frames(), 500u);
  EXPECT_GT(imu.parser.skipped_bytes() + imu.parser.rejected_total(), 0u);
  EXPECT_EQ(imu.parser.pending(), 0u);
}

TEST(MockGpsImu, GpsHangUpThenReconnectWithBackoffToANewPty) {
  PtyPair first;
  ASSERT_TRUE(first.ok());
  GpsReceiver gps;
  ASSERT_EQ(gps.port.open(first.slave_path(), 115200), SerialError::kNone);
  MockGps mock(first, track());

  rcs::Nanos now = 0;
  for (; now <= 1000 * rcs::kNanosPerMilli; now += kStep) {  // cycles 0..5
    ASSERT_TRUE(mock.step(now));
    ASSERT_EQ(gps.read(mock.bytes_written(), now), ReadStatus::kBytes);
  }
  const rcs::Nanos hung_up_at = now - kStep;
  mock.hang_up();
  ASSERT_EQ(gps.read(mock.bytes_written() + 1, hung_up_at), ReadStatus::kClosed);
  EXPECT_FALSE(gps.port.is_open());
  EXPECT_EQ(gps.port.counters().disconnects, 1u);
  EXPECT_EQ(gps.port.next_retry(), hung_up_at + drivers::serial::kReconnectInitial);

  // The first retry finds the old path gone; the device then reappears on a new pty (maybe under
  // a new name), and the next retry, one doubled backoff later, opens it.
  std::unique_ptr<PtyPair> second;
  rcs::Nanos reopened_at = -1;
  for (; now <= 3000 * rcs::kNanosPerMilli; now += kStep) {
    if (!gps.port.is_open()) {
      if (gps.port.poll(now)) {
        reopened_at = now;
        mock.attach(*second);
      } else if (gps.port.counters().open_failures == 1 && !second) {
        second = std::make_unique<PtyPair>();
        ASSERT_TRUE(second->ok());
        ASSERT_EQ(gps.port.set_path(second->slave_path()), SerialError::kNone);
      }
    }
    ASSERT_TRUE(mock.step(now) || !gps.port.is_open());
    if (gps.port.is_open()) {
      ASSERT_EQ(gps.read(mock.bytes_written(), now), ReadStatus::kBytes);
    }
  }
  gps.finish();
  EXPECT_EQ(gps.port.counters().open_failures, 1u);
  EXPECT_EQ(gps.port.counters().opens, 2u);
  EXPECT_EQ(reopened_at, hung_up_at + 3 * drivers::serial::kReconnectInitial);
  EXPECT_EQ(gps.port.backoff(), drivers::serial::kReconnectInitial);

  // Cycles 0..5 before, none while the device was off (cycle 6 at 1.2 s), 7..15 after.
  EXPECT_EQ(mock.cycles_sent(), 15u);
  ASSERT_EQ(gps.fix_count, 15u);
  for (std::size_t i = 0; i < gps.fix_count; ++i)
    expect_fix_of_cycle(gps.fixes[i], static_cast<std::uint32_t>(i < 6 ? i : i + 1));
  EXPECT_EQ(gps.parser.counters().rejected_total(), 0u);
}

}  // namespace
}  // namespace traverse::test
