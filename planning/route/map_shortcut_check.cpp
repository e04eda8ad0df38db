#include "planning/route/map_shortcut_check.hpp"

#include <cmath>

namespace traverse::planning::route {

bool shortcut_clear_in_map(const void* context, Point2d from, Point2d to) {
  const auto* check = static_cast<const MapShortcutCheck*>(context);
  if (check == nullptr || check->memory == nullptr)
    return true;
  const double cell = check->memory->origin().cell_size_m;
  const double length = std::hypot(to.x - from.x, to.y - from.y);
  // Half-cell steps cannot jump over a whole cell; a cut is at most a few tens of metres.
  const double steps_d = std::ceil(length / (0.5 * cell));
  const int steps = steps_d < 1.0 ? 1 : (steps_d > 100000.0 ? 100000 : static_cast<int>(steps_d));
  for (int i = 0; i <= steps; ++i) {
    const double t = static_cast<double>(i) / steps;
    const mapping::memory::RememberedCell c =
        check->memory->lookup(mapping::memory::world_cell(from.x + t * (to.x - from.x), cell),
                              mapping::memory::world_cell(from.y + t * (to.y - from.y), cell));
    if (c.cost == mapping::kCostUnknown) {
      if (!check->allow_unknown)
        return false;
      continue;
    }
    if (c.cost == mapping::kCostLethal || c.cost > check->max_cost)
      return false;
  }
  return true;
}

}  // namespace traverse::planning::route
