#include "mapping/pose_estimation/utm.hpp"

#include <GeographicLib/UTMUPS.hpp>

#include <cmath>

namespace traverse::mapping {

namespace {

using GeographicLib::UTMUPS;

constexpr double kMinLat = -80.0;
constexpr double kMaxLat = 84.0;
constexpr double kFalseNorthingSouth = 10'000'000.0;
// GeographicLib's UTM limits (MGRS limits plus its 100 km slop); beyond them it throws.
constexpr double kMinEasting = 0.0;
constexpr double kMaxEasting = 1'000'000.0;
constexpr double kMinNorthingNorth = -100'000.0;
constexpr double kMaxNorthingNorth = 9'600'000.0;
constexpr double kMinNorthingSouth = 900'000.0;
constexpr double kMaxNorthingSouth = 10'100'000.0;

UtmError check_geodetic(Geodetic g) {
  if (!std::isfinite(g.lat_deg) || !std::isfinite(g.lon_deg))
    return UtmError::kNotFinite;
  if (g.lat_deg < kMinLat || g.lat_deg > kMaxLat)
    return UtmError::kLatitudeOutOfRange;
  if (g.lon_deg < -180.0 || g.lon_deg > 180.0)
    return UtmError::kLongitudeOutOfRange;
  return UtmError::kNone;
}

bool valid_zone(int zone) {
  return zone >= UTMUPS::MINUTMZONE && zone <= UTMUPS::MAXUTMZONE;
}

// Longitude difference to the zone's central meridian, in -180..180.
double from_central_meridian(double lon_deg, int zone) {
  const double central = 6.0 * zone - 183.0;
  return std::remainder(lon_deg - central, 360.0);
}

}  // namespace

const char* to_string(UtmError error) {
  switch (error) {
    case UtmError::kNone:
      return "none";
    case UtmError::kNotFinite:
      return "not a finite number";
    case UtmError::kLatitudeOutOfRange:
      return "latitude outside -80..84 degrees";
    case UtmError::kLongitudeOutOfRange:
      return "longitude outside the zone";
    case UtmError::kZoneOutOfRange:
      return "zone outside 1..60";
    case UtmError::kEastingOutOfRange:
      return "easting outside 0..1000 km";
    case UtmError::kNorthingOutOfRange:
      return "northing outside the hemisphere's range";
  }
  return "unknown";
}

// No try/catch below: every input GeographicLib would reject has been refused above it, so
// Forward and Reverse cannot throw (and these functions are noexcept to make any mistake fatal in
// tests rather than silent).
UtmError geodetic_to_utm(Geodetic g, UtmPoint& out) noexcept {
  if (const UtmError e = check_geodetic(g); e != UtmError::kNone)
    return e;
  int zone = 0;
  bool north = true;
  double x = 0.0, y = 0.0, gamma = 0.0, k = 0.0;
  UTMUPS::Forward(g.lat_deg, g.lon_deg, zone, north, x, y, gamma, k, UTMUPS::STANDARD);
  out = {zone, north, x, y, gamma};
  return UtmError::kNone;
}

UtmError geodetic_to_utm_in_zone(Geodetic g, int zone, bool north, UtmPoint& out) noexcept {
  if (const UtmError e = check_geodetic(g); e != UtmError::kNone)
    return e;
  if (!valid_zone(zone))
    return UtmError::kZoneOutOfRange;
  if (std::fabs(from_central_meridian(g.lon_deg, zone)) > 3.0 + kFixedZoneOverlapDeg)
    return UtmError::kLongitudeOutOfRange;
  int zone_out = 0;
  bool north_out = true;
  double x = 0.0, y = 0.0, gamma = 0.0, k = 0.0;
  UTMUPS::Forward(g.lat_deg, g.lon_deg, zone_out, north_out, x, y, gamma, k, zone);
  // Forward picks the hemisphere from the latitude; move to the run's hemisphere.
  if (north_out && !north)
    y += kFalseNorthingSouth;
  else if (!north_out && north)
    y -= kFalseNorthingSouth;
  out = {zone, north, x, y, gamma};
  return UtmError::kNone;
}

UtmError utm_to_geodetic(const UtmPoint& p, Geodetic& out) noexcept {
  if (!std::isfinite(p.easting) || !std::isfinite(p.northing))
    return UtmError::kNotFinite;
  if (!valid_zone(p.zone))
    return UtmError::kZoneOutOfRange;
  if (p.easting < kMinEasting || p.easting > kMaxEasting)
    return UtmError::kEastingOutOfRange;
  const double min_n = p.north ? kMinNorthingNorth : kMinNorthingSouth;
  const double max_n = p.north ? kMaxNorthingNorth : kMaxNorthingSouth;
  if (p.northing < min_n || p.northing > max_n)
    return UtmError::kNorthingOutOfRange;
  double lat = 0.0, lon = 0.0, gamma = 0.0, k = 0.0;
  UTMUPS::Reverse(p.zone, p.north, p.easting, p.northing, lat, lon, gamma, k);
  out = {lat, lon};
  return UtmError::kNone;
}

}  // namespace traverse::mapping
