// Messages of behaviour generation (DESIGN.md sections 1 and 7; paper section 5): the waypoint
// list BG2 gives BG1 in local coordinates, and the mission state the supervisor reports.
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware_like/msg/capacities.hpp"
#include "firmware_like/msg/field_info.hpp"

namespace traverse::msg {

struct Waypoint {
  float x_m = 0.0f;  // local (odometry) frame
  float y_m = 0.0f;
};

template <>
struct MessageFields<Waypoint> {
  static constexpr const char* kName = "Waypoint";
  static constexpr FieldInfo kFields[] = {
      TRAVERSE_MSG_FIELD(Waypoint, x_m, "m", "local (odometry) frame"),
      TRAVERSE_MSG_FIELD(Waypoint, y_m, "m", "local (odometry) frame"),
  };
};
static_assert(layout_complete<Waypoint>());

enum class PathSource : std::uint8_t { kNone = 0, kPlanner = 1, kRoute = 2 };

struct WaypointList {
  static constexpr std::uint16_t kTypeId = 140;
  static constexpr const char* kTypeName = "WaypointList";
  std::int64_t stamp_ns = 0;
  std::uint64_t generation = 0;  // increments with every new plan
  float goal_x_m = 0.0f;         // the mission goal in the local frame
  float goal_y_m = 0.0f;
  float path_cost = 0.0f;
  std::uint16_t count = 0;
  PathSource source = PathSource::kNone;
  std::uint8_t reserved = 0;
  Waypoint points[kWaypointCapacity] = {};
};
static_assert(sizeof(WaypointList) == 32 + 8 * kWaypointCapacity);

template <>
struct MessageFields<WaypointList> {
  static constexpr const char* kName = WaypointList::kTypeName;
  static constexpr FieldInfo kFields[] = {
      TRAVERSE_MSG_FIELD(WaypointList, stamp_ns, "ns", "when the plan was made"),
      TRAVERSE_MSG_FIELD(WaypointList, generation, "", "increments with every new plan"),
      TRAVERSE_MSG_FIELD(WaypointList, goal_x_m, "m", "mission goal in the local frame"),
      TRAVERSE_MSG_FIELD(WaypointList, goal_y_m, "m", "mission goal in the local frame"),
      TRAVERSE_MSG_FIELD(WaypointList, path_cost, "", "cost of the chosen path"),
      TRAVERSE_MSG_FIELD(WaypointList, count, "count", "waypoints in use at the front of points"),
      TRAVERSE_MSG_FIELD(WaypointList, source, "",
                         "PathSource: 0 none, 1 planner, 2 remembered route"),
      TRAVERSE_MSG_FIELD(WaypointList, reserved, "", "zero"),
      TRAVERSE_MSG_FIELD(WaypointList, points, "", "waypoints about 0.6 m apart, nearest first"),
  };
};
static_assert(layout_complete<WaypointList>());

}  // namespace traverse::msg
