#include "sim/world/grid.hpp"

#include <algorithm>
#include <cmath>

namespace traverse::sim {

std::size_t GridGeometry::nearest(double x, double y) const {
  const double fc = std::round((x - x_min) / cell);
  const double fr = std::round((y - y_min) / cell);
  const double c = std::clamp(fc, 0.0, static_cast<double>(cols - 1));
  const double r = std::clamp(fr, 0.0, static_cast<double>(rows - 1));
  return index(static_cast<std::size_t>(c), static_cast<std::size_t>(r));
}

}  // namespace traverse::sim
