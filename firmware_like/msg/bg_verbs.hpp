// The behaviour-generation nodes' module verbs and how a goal travels in a command (paper section
// 5: the supervisor "reads the final goal and sends this in a command to the waypoint generator";
// DESIGN.md sections 1 and 7). They follow the world-model verbs
// (firmware_like/msg/wm_commands.hpp, kFirstModuleVerb + 0 and + 1), so one command channel can
// never confuse the two.
#pragma once

#include <cmath>
#include <cstdint>

#include "firmware_like/rcs/kernel_messages.hpp"

namespace traverse::planning::nodes {

constexpr std::uint16_t kFirstBgVerb =
    static_cast<std::uint16_t>(rcs::CommandVerb::kFirstModuleVerb) + 10;
// Planner: the mission goal. args: easting and northing in centimetres, UTM zone, 1 north / 0
// south.
constexpr rcs::CommandVerb kSetGoal = static_cast<rcs::CommandVerb>(kFirstBgVerb + 0);
// Planner: clean the driven route of loops and excursions and save it (atomic replace).
constexpr rcs::CommandVerb kSaveRoute = static_cast<rcs::CommandVerb>(kFirstBgVerb + 1);
// Planner: GPS is stale, keep the last local-to-global transform / GPS is back.
constexpr rcs::CommandVerb kUseLocalPose = static_cast<rcs::CommandVerb>(kFirstBgVerb + 2);
constexpr rcs::CommandVerb kUseGlobalPose = static_cast<rcs::CommandVerb>(kFirstBgVerb + 3);

// NodeStatus::error_code of the planner's refused or failed verbs.
enum class PlannerError : std::uint32_t {
  kNone = 0,
  kBadGoal = 1,        // zone outside 1..60
  kNoRouteFile = 2,    // kSaveRoute with no route file configured
  kNothingToSave = 3,  // kSaveRoute before two route points were recorded
  kRouteFull = 4,      // the recorder overflowed: not a route to the goal
  kSaveFailed = 5,     // the file could not be written (PlannerNode::last_save())
  kNotSupported = 6,
};

struct GoalArgs {
  double easting_m = 0.0;
  double northing_m = 0.0;
  int utm_zone = 0;
  bool north = true;
};

// Centimetres in 32 bits reach 21 474 km: every UTM easting and northing.
inline rcs::NodeCommand make_goal_command(std::uint32_t serial, const GoalArgs& goal) {
  rcs::NodeCommand c;
  c.serial = serial;
  c.verb = kSetGoal;
  c.args[0] = static_cast<std::int32_t>(std::llround(goal.easting_m * 100.0));
  c.args[1] = static_cast<std::int32_t>(std::llround(goal.northing_m * 100.0));
  c.args[2] = goal.utm_zone;
  c.args[3] = goal.north ? 1 : 0;
  return c;
}

inline GoalArgs goal_of(const rcs::NodeCommand& c) {
  return GoalArgs{c.args[0] / 100.0, c.args[1] / 100.0, c.args[2], c.args[3] != 0};
}

}  // namespace traverse::planning::nodes
