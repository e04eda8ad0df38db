#include "sim/course/geo_frame.hpp"

#include <GeographicLib/UTMUPS.hpp>

namespace traverse::sim {

void GeoFrame::local_to_lat_lon(double x, double y, double& lat_deg, double& lon_deg) const {
  GeographicLib::UTMUPS::Reverse(origin_.zone, origin_.north, origin_.easting + x,
                                 origin_.northing + y, lat_deg, lon_deg);
}

void GeoFrame::lat_lon_to_local(double lat_deg, double lon_deg, double& x, double& y) const {
  int zone = 0;
  bool north = true;
  double easting = 0.0;
  double northing = 0.0;
  GeographicLib::UTMUPS::Forward(lat_deg, lon_deg, zone, north, easting, northing, origin_.zone);
  x = easting - origin_.easting;
  y = northing - origin_.northing;
}

}  // namespace traverse::sim
