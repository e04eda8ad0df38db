// Every module verb of the hierarchy, with the error codes the modules answer them with and how a
// goal travels in a command (paper section 2: commands go down with the RCS serial handshake;
// section 5: the supervisor "reads the final goal and sends this in a command to the waypoint
// generator"; DESIGN.md section 1: "save maps, clear maps"). One list after
// rcs::CommandVerb::kFirstModuleVerb, so two modules cannot pick the same number by accident:
// a verb that several modules obey (kClearMap: WM1, WM2 and SP2) is one entry they all use.
// The numbers are on the wire and in traces: never renumber an entry.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "firmware_like/rcs/kernel_messages.hpp"

namespace traverse::msg {

constexpr rcs::CommandVerb module_verb(std::uint16_t offset) {
  return static_cast<rcs::CommandVerb>(
      static_cast<std::uint16_t>(rcs::CommandVerb::kFirstModuleVerb) + offset);
}

// World models, 100..109. A map verb completes at once (DONE or ERROR) and does not stop the map
// upkeep of a started node: only kStop does that.
// WM2: write the remembered map to the configured file (atomic replace). WM1 refuses it.
constexpr rcs::CommandVerb kSaveMap = module_verb(0);
// WM1, WM2 and SP2: forget the map (WM2 also empties its remembered map, not the file; SP2 keeps
// its terrain models).
constexpr rcs::CommandVerb kClearMap = module_verb(1);

// Behaviour generation, 110..119.
// Planner: the mission goal. args: easting and northing in centimetres, UTM zone, 1 north / 0
// south (make_goal_command, goal_of).
constexpr rcs::CommandVerb kSetGoal = module_verb(10);
// Planner: clean the driven route of loops and excursions and save it (atomic replace).
constexpr rcs::CommandVerb kSaveRoute = module_verb(11);
// Planner: GPS is stale, keep the last local-to-global transform / GPS is back.
constexpr rcs::CommandVerb kUseLocalPose = module_verb(12);
constexpr rcs::CommandVerb kUseGlobalPose = module_verb(13);

struct ModuleVerbInfo {
  rcs::CommandVerb verb;
  const char* name;       // as the operator station and traces show it
  const char* receivers;  // the modules that obey it
};

// The list of every module verb; a new verb gets a constant above and a row here.
inline constexpr ModuleVerbInfo kModuleVerbs[] = {
    {kSaveMap, "save_map", "WM2 (WM1 refuses)"},
    {kClearMap, "clear_map", "WM1, WM2, SP2"},
    {kSetGoal, "set_goal", "BG2 planner"},
    {kSaveRoute, "save_route", "BG2 planner"},
    {kUseLocalPose, "use_local_pose", "BG2 planner"},
    {kUseGlobalPose, "use_global_pose", "BG2 planner"},
};

constexpr bool module_verbs_unique_and_above_kernel() {
  constexpr std::size_t n = sizeof(kModuleVerbs) / sizeof(kModuleVerbs[0]);
  for (std::size_t i = 0; i < n; ++i) {
    if (kModuleVerbs[i].verb < rcs::CommandVerb::kFirstModuleVerb)
      return false;
    for (std::size_t j = i + 1; j < n; ++j) {
      if (kModuleVerbs[i].verb == kModuleVerbs[j].verb)
        return false;
    }
  }
  return true;
}
static_assert(module_verbs_unique_and_above_kernel(),
              "two module verbs share a number, or one is a kernel verb");

// The name of a module verb; nullptr for a number no module knows.
constexpr const char* module_verb_name(rcs::CommandVerb verb) {
  for (const ModuleVerbInfo& info : kModuleVerbs) {
    if (info.verb == verb)
      return info.name;
  }
  return nullptr;
}

// NodeStatus::error_code of a refused or failed map verb (WM1, WM2).
enum class WmError : std::uint32_t {
  kNone = 0,
  kNoMapFile = 1,   // kSaveMap without a configured map_file
  kNoPoseYet = 2,   // kSaveMap before the first valid global pose: no map to save
  kSaveFailed = 3,  // the file could not be written (see Wm2Node::last_save())
  kNotSupported = 4,
  kMapOfAnotherPlace = 5,  // kSaveMap withheld: the remembered map is of another place
};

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

}  // namespace traverse::msg
