// A ShortcutCheck for route cleaning (route_clean.hpp) that asks the remembered WM2 map whether a
// shortcut the vehicle never drove crosses an obstacle (paper sections 4 and 5; DESIGN.md
// sections 6 and 7): a detour around a tree must not be "shortened" through it.
#pragma once

#include "mapping/cost/cost.hpp"
#include "mapping/memory/map_memory.hpp"
#include "planning/route/route.hpp"

namespace traverse::planning::route {

struct MapShortcutCheck {
  const mapping::memory::MapMemory* memory = nullptr;
  // Refuse a shortcut through a cell costlier than this (lethal is always refused).
  mapping::Cost max_cost = 200;
  // Cells never seen (or outside the memory): the vehicle drove next to them, so by default
  // they do not block a shortcut of a few metres.
  bool allow_unknown = true;
};

// `context` is a const MapShortcutCheck*. Samples the segment every half cell, ends included.
bool shortcut_clear_in_map(const void* context, Point2d from, Point2d to);

}  // namespace traverse::planning::route
