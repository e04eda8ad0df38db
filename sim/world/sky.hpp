// Sky and lighting of a course, stored with the world for the stereo renderer (DESIGN.md
// section 8): sun direction, ambient and direct light, and an optional slow change of
// illumination (a passing cloud cover) that the colour models must cope with (paper section 3.1).
#pragma once

#include <array>

#include "sim/world/material.hpp"

namespace traverse::sim {

struct SkyLighting {
  double sun_azimuth_deg = 135.0;  // clockwise from north (south-east)
  double sun_elevation_deg = 45.0;
  Rgb sky_colour{135, 180, 230};
  double ambient = 0.35;          // fraction of full light from the sky alone
  double sun_intensity = 0.65;    // fraction added by direct sun on a surface facing it
  double change_period_s = 0.0;   // 0: constant light
  double change_amplitude = 0.0;  // relative change of the direct light, 0..1

  // Unit vector towards the sun in the world frame (x east, y north, z up).
  std::array<double, 3> sun_direction() const;
  // Multiplier of the direct light at time t (1 when constant).
  double illumination(double t_s) const;
};

}  // namespace traverse::sim
