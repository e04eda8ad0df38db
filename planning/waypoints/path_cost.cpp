#include "planning/waypoints/path_cost.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace traverse::planning::waypoints {

PathCost path_cost(const mapping::CostGridView& grid, std::span<const mapping::Point2d> path,
                   const PathCostParams& params) {
  PathCost out;
  const double step = std::max(1e-3, params.step_fraction * grid.cell_size_m);
  for (std::size_t i = 1; i < path.size(); ++i) {
    const mapping::Point2d a = path[i - 1];
    const mapping::Point2d b = path[i];
    const double length = std::hypot(b.x - a.x, b.y - a.y);
    if (length <= 0.0)
      continue;
    // Capped so a corrupt far-away point cannot stall the cycle.
    const int pieces = static_cast<int>(std::min(1e6, std::ceil(length / step)));
    const double ds = length / pieces;
    for (int k = 0; k < pieces; ++k) {
      const double t = (k + 0.5) / pieces;
      const mapping::Cost c = grid.at_point(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y));
      double price = static_cast<double>(c);
      if (c == mapping::kCostLethal) {
        ++out.lethal_samples;
        continue;
      }
      if (!mapping::is_traversable(c)) {
        ++out.unknown_samples;
        price = params.unknown_cost;
      }
      out.cost += (params.length_weight + price) * ds;
    }
    out.length_m += length;
  }
  return out;
}

double distance_to_polyline(mapping::Point2d p, std::span<const mapping::Point2d> path) {
  if (path.empty())
    return std::numeric_limits<double>::max();
  double best = std::hypot(p.x - path[0].x, p.y - path[0].y);
  for (std::size_t i = 1; i < path.size(); ++i) {
    const mapping::Point2d a = path[i - 1];
    const mapping::Point2d b = path[i];
    const double dx = b.x - a.x, dy = b.y - a.y;
    const double len2 = dx * dx + dy * dy;
    double t = len2 > 0.0 ? ((p.x - a.x) * dx + (p.y - a.y) * dy) / len2 : 0.0;
    t = std::clamp(t, 0.0, 1.0);
    best = std::min(best, std::hypot(p.x - (a.x + t * dx), p.y - (a.y + t * dy)));
  }
  return best;
}

}  // namespace traverse::planning::waypoints
