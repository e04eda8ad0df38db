#include "planning/route/route_raster.hpp"

#include <algorithm>
#include <cmath>

namespace traverse::planning::route {

namespace {

double distance_to_segment(double px, double py, Point2d a, Point2d b) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double length2 = dx * dx + dy * dy;
  double t = length2 > 0 ? ((px - a.x) * dx + (py - a.y) * dy) / length2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(px - (a.x + t * dx), py - (a.y + t * dy));
}

// Cell range [lo, hi] covering coordinates [from, to] along one axis, clipped to [0, count).
bool cell_range(double from, double to, double origin, double cell, int count, int& lo, int& hi) {
  const double first = std::floor((from - origin) / cell);
  const double last = std::floor((to - origin) / cell);
  if (last < 0 || first >= count)
    return false;
  lo = first < 0 ? 0 : static_cast<int>(first);
  hi = last >= count ? count - 1 : static_cast<int>(last);
  return true;
}

}  // namespace

bool rasterise_route(std::span<const Point2d> route, const RouteGridWindow& window, double radius_m,
                     std::span<std::uint8_t> out) {
  if (window.cols <= 0 || window.rows <= 0 || !(window.cell_size_m > 0) ||
      !(radius_m > 0 && radius_m <= kRouteMaxRadius)) {
    return false;
  }
  const std::size_t cells =
      static_cast<std::size_t>(window.cols) * static_cast<std::size_t>(window.rows);
  if (out.size() < cells)
    return false;
  std::fill(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(cells), kRouteFar);
  // A single point is a segment of length zero.
  const std::size_t segments = route.size() > 1 ? route.size() - 1 : route.size();
  for (std::size_t s = 0; s < segments; ++s) {
    const Point2d a = route[s];
    const Point2d b = route.size() > 1 ? route[s + 1] : route[s];
    int c0 = 0, c1 = 0, r0 = 0, r1 = 0;
    if (!cell_range(std::min(a.x, b.x) - radius_m, std::max(a.x, b.x) + radius_m, window.origin_x,
                    window.cell_size_m, window.cols, c0, c1) ||
        !cell_range(std::min(a.y, b.y) - radius_m, std::max(a.y, b.y) + radius_m, window.origin_y,
                    window.cell_size_m, window.rows, r0, r1)) {
      continue;
    }
    for (int row = r0; row <= r1; ++row) {
      const double y = window.origin_y + (row + 0.5) * window.cell_size_m;
      std::uint8_t* line =
          out.data() + static_cast<std::size_t>(row) * static_cast<std::size_t>(window.cols);
      for (int col = c0; col <= c1; ++col) {
        const double x = window.origin_x + (col + 0.5) * window.cell_size_m;
        const double d = distance_to_segment(x, y, a, b);
        if (d > radius_m)
          continue;
        const auto units = static_cast<std::uint8_t>(std::lround(d / kRouteDistanceUnit));
        line[col] = std::min(line[col], units);
      }
    }
  }
  return true;
}

}  // namespace traverse::planning::route
