// UTM conversion: answers match GeoConvert (an independent program; tests/fixtures/utm) to 1 mm
// in several zones, both hemispheres, at the equator and across zone boundaries; forward and
// reverse round-trip to 1e-9 degrees; bad input gives an error value; nothing allocates.
#include "mapping/pose_estimation/utm.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/alloc_guard.hpp"

namespace traverse::mapping {
namespace {

struct Reference {
  Geodetic g;
  bool fixed = false;  // a fixed zone was asked for
  int fixed_zone = 0;
  bool fixed_north = true;
  int zone = 0;
  bool north = true;
  double easting = 0.0;
  double northing = 0.0;
  std::string line;
};

// "18n" -> 18, true.
bool parse_zone(const std::string& text, int& zone, bool& north) {
  if (text.size() < 2)
    return false;
  const char h = text.back();
  if (h != 'n' && h != 's')
    return false;
  zone = std::stoi(text.substr(0, text.size() - 1));
  north = h == 'n';
  return true;
}

std::vector<Reference> load_references() {
  std::ifstream in(std::string(TRAVERSE_SOURCE_DIR) + "/tests/fixtures/utm/geoconvert.txt");
  std::vector<Reference> out;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    Reference r;
    std::string fixed, zone;
    fields >> r.g.lat_deg >> r.g.lon_deg >> fixed >> zone >> r.easting >> r.northing;
    EXPECT_TRUE(fields && parse_zone(zone, r.zone, r.north)) << line;
    r.fixed = fixed != "-";
    if (r.fixed) {
      EXPECT_TRUE(parse_zone(fixed, r.fixed_zone, r.fixed_north)) << line;
    }
    r.line = line;
    out.push_back(r);
  }
  return out;
}

UtmError forward(const Reference& r, UtmPoint& p) {
  return r.fixed ? geodetic_to_utm_in_zone(r.g, r.fixed_zone, r.fixed_north, p)
                 : geodetic_to_utm(r.g, p);
}

TEST(Utm, MatchesGeoConvertToOneMillimetre) {
  const std::vector<Reference> refs = load_references();
  ASSERT_EQ(refs.size(), 20u);
  for (const Reference& r : refs) {
    UtmPoint p;
    ASSERT_EQ(forward(r, p), UtmError::kNone) << r.line;
    EXPECT_EQ(p.zone, r.zone) << r.line;
    EXPECT_EQ(p.north, r.north) << r.line;
    // GeoConvert printed millimetres: half a millimetre of rounding plus GeographicLib's own
    // nanometre accuracy.
    EXPECT_NEAR(p.easting, r.easting, 0.5e-3 + 1e-6) << r.line;
    EXPECT_NEAR(p.northing, r.northing, 0.5e-3 + 1e-6) << r.line;
  }
}

TEST(Utm, CentralMeridianAtTheEquatorIsTheFalseOrigin) {
  // By definition of UTM: (0, 3) is on zone 31's central meridian, at the equator.
  UtmPoint p;
  ASSERT_EQ(geodetic_to_utm({0.0, 3.0}, p), UtmError::kNone);
  EXPECT_EQ(p.zone, 31);
  EXPECT_TRUE(p.north);
  EXPECT_NEAR(p.easting, 500000.0, 1e-6);
  EXPECT_NEAR(p.northing, 0.0, 1e-6);
  EXPECT_NEAR(p.convergence_deg, 0.0, 1e-12);
  // Just south: the southern false northing.
  ASSERT_EQ(geodetic_to_utm({-1e-9, 3.0}, p), UtmError::kNone);
  EXPECT_FALSE(p.north);
  EXPECT_NEAR(p.northing, 10'000'000.0, 1e-3);
}

TEST(Utm, FixedZoneKeepsTheGridContinuousAcrossABoundary) {
  // A run started in zone 30 driving east across 0 degrees longitude stays in zone 30: 10 m
  // steps stay about 10 m apart in the grid, while the standard zone jumps by ~400 km.
  UtmPoint a, b, standard;
  const double lat = 51.4779;
  ASSERT_EQ(geodetic_to_utm_in_zone({lat, -0.0001}, 30, true, a), UtmError::kNone);
  ASSERT_EQ(geodetic_to_utm_in_zone({lat, 0.0001}, 30, true, b), UtmError::kNone);
  ASSERT_EQ(geodetic_to_utm({lat, 0.0001}, standard), UtmError::kNone);
  EXPECT_EQ(standard.zone, 31);
  const double metres_per_degree = 111'320.0 * std::cos(lat * M_PI / 180.0);
  EXPECT_NEAR(std::hypot(b.easting - a.easting, b.northing - a.northing),
              0.0002 * metres_per_degree, 0.05);
  EXPECT_GT(std::fabs(standard.easting - b.easting), 300'000.0);
}

TEST(Utm, RoundTripsToOneNanodegree) {
  for (const Reference& r : load_references()) {
    UtmPoint p;
    ASSERT_EQ(forward(r, p), UtmError::kNone) << r.line;
    Geodetic back;
    ASSERT_EQ(utm_to_geodetic(p, back), UtmError::kNone) << r.line;
    EXPECT_NEAR(back.lat_deg, r.g.lat_deg, 1e-9) << r.line;
    EXPECT_NEAR(back.lon_deg, r.g.lon_deg, 1e-9) << r.line;
  }
}

TEST(Utm, OutOfRangeInputGivesErrorValues) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  UtmPoint p{7, false, 1.0, 2.0};
  EXPECT_EQ(geodetic_to_utm({nan, 0.0}, p), UtmError::kNotFinite);
  EXPECT_EQ(geodetic_to_utm({0.0, inf}, p), UtmError::kNotFinite);
  EXPECT_EQ(geodetic_to_utm({84.0001, 0.0}, p), UtmError::kLatitudeOutOfRange);
  EXPECT_EQ(geodetic_to_utm({-80.0001, 0.0}, p), UtmError::kLatitudeOutOfRange);
  EXPECT_EQ(geodetic_to_utm({89.0, 0.0}, p), UtmError::kLatitudeOutOfRange);
  EXPECT_EQ(geodetic_to_utm({10.0, 180.5}, p), UtmError::kLongitudeOutOfRange);
  EXPECT_EQ(geodetic_to_utm({10.0, -181.0}, p), UtmError::kLongitudeOutOfRange);
  EXPECT_EQ(geodetic_to_utm_in_zone({10.0, 3.0}, 0, true, p), UtmError::kZoneOutOfRange);
  EXPECT_EQ(geodetic_to_utm_in_zone({10.0, 3.0}, 61, true, p), UtmError::kZoneOutOfRange);
  // Zone 31 spans 0..6 degrees; 1 degree of overlap is allowed on each side.
  EXPECT_EQ(geodetic_to_utm_in_zone({10.0, 7.01}, 31, true, p), UtmError::kLongitudeOutOfRange);
  EXPECT_EQ(geodetic_to_utm_in_zone({10.0, -1.01}, 31, true, p), UtmError::kLongitudeOutOfRange);
  EXPECT_EQ(geodetic_to_utm_in_zone({10.0, 120.0}, 31, true, p), UtmError::kLongitudeOutOfRange);
  // Zone 1 and zone 60 meet at 180 degrees.
  EXPECT_EQ(geodetic_to_utm_in_zone({10.0, 179.5}, 1, true, p), UtmError::kNone);
  // The output is untouched on error.
  UtmPoint q{7, false, 1.0, 2.0};
  EXPECT_EQ(geodetic_to_utm({nan, 0.0}, q), UtmError::kNotFinite);
  EXPECT_EQ(q.zone, 7);
  EXPECT_EQ(q.easting, 1.0);
  // The limits themselves are inside.
  EXPECT_EQ(geodetic_to_utm({84.0, 10.0}, p), UtmError::kNone);
  EXPECT_EQ(geodetic_to_utm({-80.0, 10.0}, p), UtmError::kNone);

  Geodetic g;
  EXPECT_EQ(utm_to_geodetic({31, true, nan, 0.0}, g), UtmError::kNotFinite);
  EXPECT_EQ(utm_to_geodetic({0, true, 500000.0, 0.0}, g), UtmError::kZoneOutOfRange);
  EXPECT_EQ(utm_to_geodetic({31, true, -1.0, 0.0}, g), UtmError::kEastingOutOfRange);
  EXPECT_EQ(utm_to_geodetic({31, true, 1'000'001.0, 0.0}, g), UtmError::kEastingOutOfRange);
  EXPECT_EQ(utm_to_geodetic({31, true, 500000.0, 9'600'001.0}, g), UtmError::kNorthingOutOfRange);
  EXPECT_EQ(utm_to_geodetic({31, true, 500000.0, -100'001.0}, g), UtmError::kNorthingOutOfRange);
  EXPECT_EQ(utm_to_geodetic({31, false, 500000.0, 899'999.0}, g), UtmError::kNorthingOutOfRange);
  EXPECT_EQ(utm_to_geodetic({31, false, 500000.0, 10'100'001.0}, g), UtmError::kNorthingOutOfRange);
  EXPECT_STREQ(to_string(UtmError::kLatitudeOutOfRange), "latitude outside -80..84 degrees");
}

TEST(Utm, ConversionsAllocateNothing) {
  double lat = 39.1338;
  const auto allocations = test::allocations_in_steady_state(5, 200, [&] {
    UtmPoint p;
    Geodetic g;
    lat += 1e-6;
    EXPECT_EQ(geodetic_to_utm({lat, -77.2164}, p), UtmError::kNone);
    EXPECT_EQ(geodetic_to_utm_in_zone({lat, -72.01}, 18, true, p), UtmError::kNone);
    EXPECT_EQ(utm_to_geodetic(p, g), UtmError::kNone);
    EXPECT_EQ(geodetic_to_utm({95.0, 0.0}, p), UtmError::kLatitudeOutOfRange);
  });
  EXPECT_EQ(allocations, 0u);
}

}  // namespace
}  // namespace traverse::mapping
