// Ray against an upright cylinder (trunks, canopies, bushes and rocks are modelled as such): the
// one intersection used by the world's ray queries and by the camera renderer (DESIGN.md
// section 8).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <utility>

namespace traverse::sim {

struct CylinderSpan {
  double t_in = 0.0;         // entry parameter along o + t d (negative when o is inside)
  double t_out = 0.0;        // exit parameter
  bool through_cap = false;  // entry through a flat end rather than the side
};

// Where the line o + t d is inside the vertical cylinder of radius r around (cx, cy) between z0
// and z1; false when it never is (for any t).
inline bool ray_cylinder(const std::array<double, 3>& o, const std::array<double, 3>& d, double cx,
                         double cy, double r, double z0, double z1, CylinderSpan& span) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  constexpr double kParallel = 1e-12;
  double side_in = -kInf;
  double side_out = kInf;
  const double a = d[0] * d[0] + d[1] * d[1];
  const double fx = o[0] - cx;
  const double fy = o[1] - cy;
  const double c = fx * fx + fy * fy - r * r;
  if (a < kParallel) {
    if (c > 0.0)
      return false;  // vertical ray outside the circle
  } else {
    const double b = fx * d[0] + fy * d[1];
    const double disc = b * b - a * c;
    if (disc < 0.0)
      return false;
    const double s = std::sqrt(disc);
    side_in = (-b - s) / a;
    side_out = (-b + s) / a;
  }
  double z_in = -kInf;
  double z_out = kInf;
  if (std::abs(d[2]) < kParallel) {
    if (o[2] < z0 || o[2] > z1)
      return false;  // level ray above or below the cylinder
  } else {
    z_in = (z0 - o[2]) / d[2];
    z_out = (z1 - o[2]) / d[2];
    if (z_in > z_out)
      std::swap(z_in, z_out);
  }
  span.t_in = std::max(side_in, z_in);
  span.t_out = std::min(side_out, z_out);
  span.through_cap = z_in > side_in;
  return span.t_in <= span.t_out;
}

}  // namespace traverse::sim
