// The remembered route as a per-cell distance over a grid window, for the BG2 planner to lower
// costs near it (paper section 5: the saved path "will help avoid such exploration"; DESIGN.md
// section 7: guidance, not blind following). The window uses CostGridView's orientation
// (mapping/grid/grid_view.hpp): column 0 west, row 0 south, row-major.
#pragma once

#include <cstdint>
#include <span>

#include "planning/route/route.hpp"

namespace traverse::planning::route {

// Cells farther than the radius from every segment of the route (or with no route at all).
constexpr std::uint8_t kRouteFar = 255;
// Distances are written in this unit, so 0..254 covers 0..25.4 m.
constexpr double kRouteDistanceUnit = 0.1;
constexpr double kRouteMaxRadius = 25.4;

struct RouteGridWindow {
  int cols = 0;
  int rows = 0;
  double cell_size_m = 0.6;
  double origin_x = 0.0;  // x (easting) of the western edge of column 0
  double origin_y = 0.0;  // y (northing) of the southern edge of row 0
};

// Writes, for every cell of the window, the distance from its centre to the nearest point of the
// route's polyline in units of kRouteDistanceUnit (rounded), or kRouteFar beyond radius_m.
// False (and `out` untouched) when the window is empty, `out` is smaller than cols x rows, or
// the radius is not in (0, kRouteMaxRadius]. Segments outside the window cost almost nothing.
bool rasterise_route(std::span<const Point2d> route, const RouteGridWindow& window, double radius_m,
                     std::span<std::uint8_t> out);

}  // namespace traverse::planning::route
