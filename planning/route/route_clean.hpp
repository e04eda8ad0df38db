// Cleaning the driven route at the goal before it is saved (paper section 5: "loops and
// excursions are removed since they are the result of exploring unfruitful areas"; DESIGN.md
// section 7). Both passes work in place, only ever drop points or replace a run of points by
// one, and allocate nothing. docs/route-memory.md shows the rules with figures.
#pragma once

#include <cstddef>

#include "planning/route/route.hpp"

namespace traverse::planning::route {

struct CleanParams {
  // Loops: the route comes back within loop_tolerance_m of an earlier point after at least
  // min_loop_length_m of driving, or crosses an earlier segment.
  double loop_tolerance_m = 1.0;
  double min_loop_length_m = 4.0;  // more than 2 x tolerance, so a straight line never matches
  // Excursions: a stretch of at most excursion_max_length_m whose length is at least
  // excursion_ratio times the straight connection of its ends and saves excursion_min_saving_m.
  double excursion_max_length_m = 20.0;
  double excursion_ratio = 2.0;
  double excursion_min_saving_m = 1.0;
};

// Positive tolerances, min loop length over twice the tolerance, ratio above 1.
bool valid(const CleanParams& params);

// Asked before an excursion is replaced by its shortcut, e.g. to refuse one that crosses an
// obstacle in the map memory (the detour may have been around it). nullptr accepts all.
using ShortcutCheck = bool (*)(const void* context, Point2d from, Point2d to);

struct CleanStats {
  bool ok = false;  // false when the params are invalid; the route is then unchanged
  std::size_t loops_removed = 0;
  std::size_t excursions_removed = 0;
  std::size_t points_before = 0;
  std::size_t points_after = 0;
};

// Walks the route from the start. At each kept point c, looks ahead for the farthest place where
// the route returns near c (cut to that later visit, which replaces c) or crosses the segment
// leaving c (cut to the crossing point); repeats until no loop starts at c. Returns loops cut.
// `check` is asked before a return cut joins c to the later visit (a hairpin around a thin fence
// comes back within the tolerance too); crossings are cut at the crossing, which was driven.
std::size_t remove_loops(RoutePoints& points, const CleanParams& params,
                         ShortcutCheck check = nullptr, const void* context = nullptr);

// At each kept point c, looks ahead up to excursion_max_length_m of route for the farthest point
// p whose stretch from c is an excursion, and drops the points between (c connects straight to
// p). Returns excursions cut.
std::size_t remove_excursions(RoutePoints& points, const CleanParams& params,
                              ShortcutCheck check = nullptr, const void* context = nullptr);

// Loops first (an excursion test on a loop would see a tiny shortcut), then excursions.
CleanStats clean_route(RoutePoints& points, const CleanParams& params = {},
                       ShortcutCheck check = nullptr, const void* context = nullptr);

}  // namespace traverse::planning::route
