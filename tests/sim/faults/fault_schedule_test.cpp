// The fault schedule of traverse-sim's --fault options and the gps-jump's NMEA rewrite
// (docs/faults.md): windows active from START (inclusive) to START + DURATION (exclusive), bad
// specs refused with the reason and the schedule unchanged; a GPS cycle moved 20 m north parses
// back, through the driver's own parser, 20 m north within the NMEA resolution; fix-less
// sentences untouched; split input gives the same bytes; no allocation per step.
#include <gtest/gtest.h>

#include <span>
#include <string>
#include <vector>

#include "drivers/serial/nmea.hpp"
#include "sim/faults/fault_schedule.hpp"
#include "sim/faults/nmea_shift.hpp"
#include "sim/sensors/gps_sensor.hpp"
#include "tests/support/alloc_guard.hpp"

namespace traverse::sim {
namespace {

constexpr rcs::Nanos kSecond = rcs::kNanosPerSecond;
const UtmPoint kOrigin{18, true, 308000.0, 4333500.0};
// Half the NMEA resolution of 1e-5 arc minutes (1.85 cm of latitude), with rounding slack.
constexpr double kNmeaResolution = 0.011;

TEST(FaultSchedule, AWindowIsActiveFromItsStartUntilJustBeforeItsEnd) {
  FaultSchedule schedule;
  std::string error;
  ASSERT_TRUE(schedule.add("gps-silence@30:10", error)) << error;
  EXPECT_FALSE(schedule.active(FaultKind::kGpsSilence, 30 * kSecond - 1));
  EXPECT_TRUE(schedule.active(FaultKind::kGpsSilence, 30 * kSecond));
  EXPECT_TRUE(schedule.active(FaultKind::kGpsSilence, 40 * kSecond - 1));
  EXPECT_FALSE(schedule.active(FaultKind::kGpsSilence, 40 * kSecond));
  EXPECT_FALSE(schedule.active(FaultKind::kCanSilence, 35 * kSecond));
  EXPECT_TRUE(schedule.active(0).empty());
}

TEST(FaultSchedule, KindsAndOverlappingWindowsCombine) {
  FaultSchedule schedule;
  std::string error;
  ASSERT_TRUE(schedule.add("can-silence@1.5:0.25", error)) << error;
  ASSERT_TRUE(schedule.add("cameras-lost@0:2", error)) << error;
  ASSERT_TRUE(schedule.add("can-silence@1.6:1", error)) << error;
  EXPECT_EQ(schedule.size(), 3u);
  const FaultSet at_1_7 = schedule.active(1700 * rcs::kNanosPerMilli);
  EXPECT_TRUE(at_1_7.has(FaultKind::kCanSilence));
  EXPECT_TRUE(at_1_7.has(FaultKind::kCamerasLost));
  EXPECT_FALSE(at_1_7.has(FaultKind::kGpsJump));
  // The first can-silence ended at 1.75 s, the second holds it until 2.6 s.
  EXPECT_TRUE(schedule.active(FaultKind::kCanSilence, 2500 * rcs::kNanosPerMilli));
  EXPECT_FALSE(schedule.active(FaultKind::kCamerasLost, 2 * kSecond));
  EXPECT_FALSE(schedule.active(FaultKind::kCanSilence, 2600 * rcs::kNanosPerMilli));
  FaultSet expected;
  expected.add(FaultKind::kCanSilence);
  expected.add(FaultKind::kCamerasLost);
  EXPECT_EQ(schedule.scheduled(), expected);
}

TEST(FaultSchedule, EveryKindHasANameThatParsesBack) {
  for (std::size_t i = 0; i < kFaultKindCount; ++i) {
    const auto kind = static_cast<FaultKind>(i);
    FaultKind parsed{};
    ASSERT_TRUE(fault_kind_from_name(fault_name(kind), parsed)) << fault_name(kind);
    EXPECT_EQ(parsed, kind);
    EXPECT_FALSE(fault_meaning(kind).empty());
  }
  FaultKind kind{};
  EXPECT_TRUE(fault_kind_from_name("camera-frozen-left", kind));
  EXPECT_EQ(kind, FaultKind::kCameraFrozenLeft);
}

TEST(FaultSchedule, BadSpecsAreRefusedWithTheReasonAndChangeNothing) {
  const struct {
    const char* spec;
    const char* reason;
  } cases[] = {
      {"gps-silence", "not KIND@START:DURATION"},
      {"gps-silence@30", "not KIND@START:DURATION"},
      {"gps-silent@30:10", "unknown kind 'gps-silent' (one of can-silence, can-busoff"},
      {"@30:10", "unknown kind ''"},
      {"gps-silence@-1:10", "START is not a number"},
      {"gps-silence@nan:10", "START is not a number"},
      {"gps-silence@inf:10", "START is not a number"},
      {"gps-silence@1e3:10", "START is not a number"},  // fixed notation only
      {"gps-silence@30s:10", "START is not a number"},
      {"gps-silence@:10", "START is not a number"},
      {"gps-silence@30:0", "DURATION is not a number"},
      {"gps-silence@30:-5", "DURATION is not a number"},
      {"gps-silence@30:10:5", "DURATION is not a number"},
      {"gps-silence@30:86401", "DURATION is not a number"},
      {"gps-silence@30:0.0000000001", "DURATION rounds to zero"},
  };
  for (const auto& c : cases) {
    FaultSchedule schedule;
    std::string error;
    EXPECT_FALSE(schedule.add(c.spec, error)) << c.spec;
    EXPECT_NE(error.find(c.reason), std::string::npos) << c.spec << " -> " << error;
    EXPECT_NE(error.find(std::string("'") + c.spec + "'"), std::string::npos) << error;
    EXPECT_TRUE(schedule.empty()) << c.spec;
  }
}

TEST(FaultSchedule, ALongSpecIsQuotedShortAndTheCapacityIsKept) {
  FaultSchedule schedule;
  std::string error;
  EXPECT_FALSE(schedule.add(std::string(100000, 'x'), error));
  EXPECT_LT(error.size(), 400u);
  for (std::size_t i = 0; i < kMaxFaultWindows; ++i)
    ASSERT_TRUE(schedule.add("imu-garbage@" + std::to_string(i) + ":1", error)) << error;
  EXPECT_FALSE(schedule.add("imu-garbage@100:1", error));
  EXPECT_NE(error.find("more than 32 faults"), std::string::npos) << error;
  EXPECT_EQ(schedule.size(), kMaxFaultWindows);
}

std::vector<drivers::gps::GpsFix> parse_all(std::span<const char> bytes, int& refused) {
  drivers::gps::NmeaParser parser;
  std::vector<drivers::gps::GpsFix> fixes;
  parser.feed(
      std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(bytes.data()),
                                    bytes.size()),
      [&](drivers::gps::NmeaEvent event, const drivers::gps::NmeaParser&) {
        refused += event == drivers::gps::NmeaEvent::kAccepted ? 0 : 1;
      },
      [&](const drivers::gps::GpsFix& fix) { fixes.push_back(fix); });
  parser.finish();
  if (parser.fix_ready())
    fixes.push_back(parser.fix());
  return fixes;
}

// One noise-free GPS cycle of the simulated receiver at local (x, y).
std::vector<char> gps_cycle(const GeoFrame& frame, double x, double y, bool fix) {
  GpsSpec spec;
  spec.noise_m = 0.0;
  spec.bias_m = 0.0;
  spec.altitude_noise_m = 0.0;
  if (!fix) {
    spec.dropout_start_s = 0.0;
    spec.dropout_length_s = 10.0;
  }
  GpsSensor gps;
  gps.configure(spec, frame, 1'780'000'000'000);
  VehicleState truth;
  truth.x = x;
  truth.y = y;
  truth.speed_mps = 1.0;
  std::vector<char> bytes(kGpsCycleBytes);
  bytes.resize(gps.step(0.0, truth, bytes));
  return bytes;
}

TEST(NmeaPositionShifter, AJumpOf20MetresNorthParsesBack20MetresNorth) {
  const GeoFrame frame(kOrigin);
  const std::vector<char> cycle = gps_cycle(frame, 12.3, -4.5, true);
  ASSERT_FALSE(cycle.empty());
  NmeaPositionShifter shifter(frame);
  shifter.set_offset(0.0, kGpsJumpNorthM);
  std::vector<char> out(cycle.size() + kNmeaShiftLine);
  out.resize(shifter.feed(cycle, out));
  EXPECT_EQ(shifter.moved(), 2u);  // RMC and GGA; VTG and GSA carry no position
  int refused = 0;
  const auto fixes = parse_all(out, refused);
  EXPECT_EQ(refused, 0);  // every checksum right
  ASSERT_EQ(fixes.size(), 1u);
  ASSERT_TRUE(fixes[0].has_position);
  double x = 0.0;
  double y = 0.0;
  frame.lat_lon_to_local(fixes[0].lat_deg, fixes[0].lon_deg, x, y);
  EXPECT_NEAR(x, 12.3, 2 * kNmeaResolution);
  EXPECT_NEAR(y, -4.5 + 20.0, 2 * kNmeaResolution);
  EXPECT_EQ(fixes[0].quality, 1);
  EXPECT_NEAR(fixes[0].speed_mps, 1.0, 0.03);
}

TEST(NmeaPositionShifter, SouthWestAndAWholeDegreeCarryAreWrittenRight) {
  // A course south of the equator and west of Greenwich: hemisphere letters S and W.
  const GeoFrame frame(UtmPoint{19, false, 500000.0, 6000000.0});
  const std::vector<char> cycle = gps_cycle(frame, -3.0, 7.0, true);
  NmeaPositionShifter shifter(frame);
  shifter.set_offset(-15.0, kGpsJumpNorthM);
  std::vector<char> out(cycle.size() + kNmeaShiftLine);
  out.resize(shifter.feed(cycle, out));
  int refused = 0;
  const auto fixes = parse_all(out, refused);
  EXPECT_EQ(refused, 0);
  ASSERT_EQ(fixes.size(), 1u);
  EXPECT_LT(fixes[0].lat_deg, 0.0);
  EXPECT_LT(fixes[0].lon_deg, 0.0);
  double x = 0.0;
  double y = 0.0;
  frame.lat_lon_to_local(fixes[0].lat_deg, fixes[0].lon_deg, x, y);
  EXPECT_NEAR(x, -18.0, 2 * kNmeaResolution);
  EXPECT_NEAR(y, 27.0, 2 * kNmeaResolution);
  // 59.99999 minutes moved 12 mm north rounds, at 5 decimals, into the next degree: written
  // as 4500.00000, never as 4460.00000.
  const GeoFrame north(kOrigin);
  const char rmc[] = "$GPRMC,120000.00,A,4459.99999,N,07500.00000,W,0.0,,160626,,,A*00";
  std::array<char, kNmeaShiftLine> moved{};
  const std::size_t n =
      shift_nmea_sentence(std::span<const char>(rmc, sizeof rmc - 1), north, 0.0, 0.012, moved);
  ASSERT_GT(n, 0u);
  const std::string text(moved.data(), n);
  EXPECT_NE(text.find(",A,4500.00000,N,07500.00000,W,"), std::string::npos) << text;
}

TEST(NmeaPositionShifter, FixlessSentencesPassUnchangedAndSplitInputGivesTheSameBytes) {
  const GeoFrame frame(kOrigin);
  const std::vector<char> no_fix = gps_cycle(frame, 0.0, 0.0, false);
  NmeaPositionShifter shifter(frame);
  shifter.set_offset(0.0, kGpsJumpNorthM);
  std::vector<char> out(no_fix.size() + kNmeaShiftLine);
  out.resize(shifter.feed(no_fix, out));
  EXPECT_EQ(out, no_fix);
  EXPECT_EQ(shifter.moved(), 0u);

  const std::vector<char> cycle = gps_cycle(frame, 5.0, 5.0, true);
  NmeaPositionShifter whole(frame);
  NmeaPositionShifter split(frame);
  whole.set_offset(0.0, kGpsJumpNorthM);
  split.set_offset(0.0, kGpsJumpNorthM);
  std::vector<char> a(cycle.size() + kNmeaShiftLine);
  a.resize(whole.feed(cycle, a));
  std::vector<char> b(2 * (cycle.size() + kNmeaShiftLine));
  std::size_t n = 0;
  for (std::size_t at = 0; at < cycle.size(); at += 7) {
    const std::size_t len = std::min<std::size_t>(7, cycle.size() - at);
    n += split.feed(std::span<const char>(cycle.data() + at, len),
                    std::span<char>(b.data() + n, b.size() - n));
  }
  b.resize(n);
  EXPECT_EQ(a, b);
}

TEST(NmeaPositionShifter, AGarbageLineTooLongForNmeaPassesThroughRaw) {
  const GeoFrame frame(kOrigin);
  NmeaPositionShifter shifter(frame);
  shifter.set_offset(0.0, kGpsJumpNorthM);
  std::string line(300, 'z');
  line += "\r\n";
  std::vector<char> out(line.size() + kNmeaShiftLine);
  out.resize(shifter.feed(std::span<const char>(line.data(), line.size()), out));
  EXPECT_EQ(std::string(out.begin(), out.end()), line);
}

TEST(FaultSchedule, TheStepPathsAllocateNothing) {
  FaultSchedule schedule;
  std::string error;
  ASSERT_TRUE(schedule.add("gps-jump@0:100", error));
  const GeoFrame frame(kOrigin);
  const std::vector<char> cycle = gps_cycle(frame, 1.0, 2.0, true);
  NmeaPositionShifter shifter(frame);
  std::vector<char> out(cycle.size() + kNmeaShiftLine);
  rcs::Nanos now = 0;
  const std::uint64_t n = test::allocations_in_steady_state(3, 200, [&] {
    now += 10 * rcs::kNanosPerMilli;
    if (schedule.active(FaultKind::kGpsJump, now))
      shifter.set_offset(0.0, kGpsJumpNorthM);
    shifter.feed(cycle, out);
  });
  EXPECT_EQ(n, 0u);
}

}  // namespace
}  // namespace traverse::sim
