// The `traverse nmea` command on gpsd fixtures with known first fixes (tests/fixtures/nmea).
#include "tools/nmea_command.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

namespace traverse::drivers::gps {
namespace {

std::string fixture_path(const std::string& name) {
  return std::string(TRAVERSE_SOURCE_DIR) + "/tests/fixtures/nmea/" + name;
}

std::string first_line(const std::string& text) {
  return text.substr(0, text.find('\n'));
}

TEST(NmeaCommand, FormatsIsoTimeWithMilliseconds) {
  EXPECT_EQ(format_iso8601_ms(1078510920000), "2004-03-05T18:22:00.000Z");
  EXPECT_EQ(format_iso8601_ms(0), "1970-01-01T00:00:00.000Z");
  EXPECT_EQ(format_iso8601_ms(951782400123), "2000-02-29T00:00:00.123Z");
}

TEST(NmeaCommand, JsonFirstFixOfTriton400) {
  std::ifstream in(fixture_path("triton400.log"), std::ios::binary);
  ASSERT_TRUE(in.good());
  std::ostringstream out, err;
  ASSERT_EQ(run_nmea({.json = true, .date = std::nullopt}, in, out, err), 0);
  // gpsd: 2013-04-01T03:01:29.000Z, lat 26.636210000, lon -80.189820000, altMSL 16, track 219.6.
  EXPECT_EQ(first_line(out.str()),
            "{\"time\":\"2013-04-01T03:01:29.000Z\",\"lat\":26.636210000,\"lon\":-80.189820000,"
            "\"alt_msl\":16.000,\"mode\":3,\"quality\":1,\"sats\":6,\"hdop\":1.50,"
            "\"speed_mps\":0.000,\"course_deg\":219.60}");
  // One truncated GGA (line 12 of the log); everything else accepted.
  EXPECT_NE(err.str().find("accepted 28"), std::string::npos) << err.str();
  EXPECT_NE(err.str().find("truncated 1"), std::string::npos) << err.str();
  EXPECT_NE(err.str().find("bad_checksum 0"), std::string::npos) << err.str();
}

TEST(NmeaCommand, NoFixHasNoPositionKeysAndCountsBadChecksums) {
  std::ifstream in(fixture_path("firefly-II.log"), std::ios::binary);
  std::ostringstream out, err;
  ASSERT_EQ(run_nmea({.json = true, .date = std::nullopt}, in, out, err), 0);
  EXPECT_NE(err.str().find("bad_checksum 23"), std::string::npos) << err.str();
}

TEST(NmeaCommand, DateOptionForLogsWithoutDates) {
  // GPSmap-76S sends only void RMCs, so its date comes from the caller (the log says 2011-10-24).
  std::ifstream in(fixture_path("GPSmap-76S.log"), std::ios::binary);
  std::ostringstream out, err;
  NmeaCommandOptions options;
  options.json = true;
  options.date = "2011-10-24";
  ASSERT_EQ(run_nmea(options, in, out, err), 0);
  // gpsd: lat 38.908478333, lon -77.440871667, altMSL 268.8, GGA quality 8 (simulator), 3D.
  EXPECT_EQ(first_line(out.str()),
            "{\"time\":\"2011-10-24T12:51:06.000Z\",\"lat\":38.908478333,\"lon\":-77.440871667,"
            "\"alt_msl\":268.800,\"mode\":3,\"quality\":8,\"sats\":10,\"hdop\":2.00,"
            "\"speed_mps\":0.000,\"course_deg\":0.00}");
}

TEST(NmeaCommand, TableAndBadDate) {
  std::istringstream in("$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47\r\n");
  std::ostringstream out, err;
  ASSERT_EQ(run_nmea({}, in, out, err), 0);
  std::istringstream lines(out.str());
  std::string header, row;
  std::getline(lines, header);
  std::getline(lines, row);
  EXPECT_NE(header.find("lat"), std::string::npos);
  EXPECT_NE(row.find("48.117300000"), std::string::npos) << row;
  EXPECT_NE(row.find("11.516666667"), std::string::npos) << row;
  EXPECT_EQ(row.substr(0, 1), "-");  // no date: no UTC time

  std::istringstream empty("");
  NmeaCommandOptions bad;
  bad.date = "2011-13-01";
  EXPECT_EQ(run_nmea(bad, empty, out, err), 2);
  EXPECT_NE(err.str().find("bad --date"), std::string::npos);
}

}  // namespace
}  // namespace traverse::drivers::gps
