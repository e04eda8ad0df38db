#include "sim/world/sky.hpp"

#include <cmath>
#include <numbers>

namespace traverse::sim {

std::array<double, 3> SkyLighting::sun_direction() const {
  const double az = sun_azimuth_deg * std::numbers::pi / 180.0;
  const double el = sun_elevation_deg * std::numbers::pi / 180.0;
  return {std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), std::sin(el)};
}

double SkyLighting::illumination(double t_s) const {
  if (change_period_s <= 0.0)
    return 1.0;
  return 1.0 -
         change_amplitude * 0.5 * (1.0 - std::cos(2.0 * std::numbers::pi * t_s / change_period_s));
}

}  // namespace traverse::sim
