// The cost scale shared by every map layer, the planner and the follower (DESIGN.md section 6;
// paper section 4.1): 0 is free, 250 the least traversable terrain a vehicle may still enter, and
// two values above that are reserved: unknown (no evidence yet) and lethal (never enter).
#pragma once

#include <cstdint>

namespace traverse::mapping {

using Cost = std::uint8_t;

inline constexpr Cost kCostFree = 0;
inline constexpr Cost kCostMaxTraversable = 250;
inline constexpr Cost kCostUnknown = 254;
inline constexpr Cost kCostLethal = 255;
// From half the traversable scale up a sensor's cost says "obstacle" rather than "rough ground".
inline constexpr Cost kObstacleClassCost = kCostMaxTraversable / 2;

constexpr bool is_traversable(Cost c) {
  return c <= kCostMaxTraversable;
}

}  // namespace traverse::mapping
