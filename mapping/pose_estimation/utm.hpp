// Geodetic (WGS84 latitude, longitude) to UTM and back, for the global pose (paper section 4;
// DESIGN.md section 6), through GeographicLib. A run keeps the zone and hemisphere of its course
// origin even when the vehicle crosses a zone boundary or the equator, so the global frame stays
// one flat grid. Cycle-path safe: inputs are validated first, so GeographicLib never throws here.
#pragma once

#include <cstdint>

namespace traverse::mapping {

enum class UtmError : std::uint8_t {
  kNone,
  kNotFinite,
  kLatitudeOutOfRange,   // UTM covers -80..84 degrees
  kLongitudeOutOfRange,  // -180..180, or too far from a fixed zone's central meridian
  kZoneOutOfRange,       // 1..60
  kEastingOutOfRange,
  kNorthingOutOfRange,
};

const char* to_string(UtmError error);

struct Geodetic {
  double lat_deg = 0.0;
  double lon_deg = 0.0;
};

struct UtmPoint {
  int zone = 0;  // 1..60
  bool north = true;
  double easting = 0.0;   // metres, false easting 500 km
  double northing = 0.0;  // metres, false northing 10000 km in the south
  // Meridian convergence from geodetic_to_utm*: grid north's bearing clockwise from true north,
  // so a grid azimuth is the true azimuth (a GPS course) minus this.
  double convergence_deg = 0.0;
};

// A fixed zone accepts points up to this far beyond its edge (3 degrees from the central
// meridian), about 110 km at the equator: plenty for a course near a boundary, and well inside the
// easting range GeographicLib accepts.
constexpr double kFixedZoneOverlapDeg = 1.0;

// The point's standard zone (with GeographicLib's Norway and Svalbard exceptions).
UtmError geodetic_to_utm(Geodetic g, UtmPoint& out) noexcept;
// In `zone` and hemisphere `north` whatever the point's own: a southern point in a northern frame
// gets a negative northing, as GeoConvert -z 32n gives.
UtmError geodetic_to_utm_in_zone(Geodetic g, int zone, bool north, UtmPoint& out) noexcept;
UtmError utm_to_geodetic(const UtmPoint& p, Geodetic& out) noexcept;

}  // namespace traverse::mapping
