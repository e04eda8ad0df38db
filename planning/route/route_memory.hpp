// Saving and loading the cleaned BG2 route between runs (paper section 5; DESIGN.md sections 6
// and 7) through the saved-file format, with the UTM zone checked: a route from another zone
// would guide the planner to the wrong place. See docs/route-memory.md.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "firmware_like/rcs/saved_file.hpp"
#include "planning/route/route.hpp"

namespace traverse::planning::route {

constexpr std::uint16_t kRoutePayloadVersion = 1;
// Payload: this fixed block (zone, hemisphere, point count), then x and y of each point as
// little-endian IEEE 754 doubles; docs/route-memory.md has the table.
constexpr std::size_t kRouteMetaSize = 16;
constexpr std::size_t kRoutePointSize = 16;
constexpr std::size_t kRouteMaxPayload = kRouteMetaSize + kRouteCapacity * kRoutePointSize;

// The payload RouteMemory::save writes, into `out` (a background saver's buffer): its length, or
// 0 when the route has no UTM zone or `out` is too small. No allocation.
std::size_t encode_route(const Route& route, std::span<std::byte> out);

// Holds the encoding buffer (64 KiB), so that neither save nor load allocates.
class RouteMemory {
 public:
  // Refuses a route with no UTM zone (recorded before the first fix).
  rcs::SavedResult save(std::string_view path, const Route& route);
  // Refuses a file of another zone or hemisphere, or with a point count, size or coordinate that
  // does not make sense. On any refusal `out` is left empty: the run goes on without a route.
  rcs::SavedResult load(std::string_view path, int utm_zone, bool north, Route& out);

 private:
  std::array<std::byte, kRouteMaxPayload> buffer_{};
};

}  // namespace traverse::planning::route
