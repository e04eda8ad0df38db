// Where the course's local frame lies on Earth (DESIGN.md sections 6 and 8): local x/y are metres
// east/north along the UTM grid of the origin's zone, so a GPS fix converted back to UTM and
// offset by the origin gives world x/y again. Conversions through GeographicLib; they allocate
// nothing and may run on the simulator's step path.
#pragma once

namespace traverse::sim {

struct UtmPoint {
  int zone = 18;  // 1..60
  bool north = true;
  double easting = 0.0;
  double northing = 0.0;
};

class GeoFrame {
 public:
  GeoFrame() = default;
  explicit GeoFrame(const UtmPoint& origin) : origin_(origin) {}

  const UtmPoint& origin() const { return origin_; }

  void local_to_lat_lon(double x, double y, double& lat_deg, double& lon_deg) const;
  // Uses the origin's zone even when the point lies in a neighbouring one.
  void lat_lon_to_local(double lat_deg, double lon_deg, double& x, double& y) const;
  // Local coordinates of a UTM point of the same zone and hemisphere.
  void utm_to_local(const UtmPoint& p, double& x, double& y) const {
    x = p.easting - origin_.easting;
    y = p.northing - origin_.northing;
  }

 private:
  UtmPoint origin_;
};

}  // namespace traverse::sim
