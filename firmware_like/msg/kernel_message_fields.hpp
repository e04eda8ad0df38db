// Field metadata (firmware_like/msg/field_info.hpp) of the kernel's own messages, the RCS
// command/status handshake and the supervisor's hierarchy view (paper sections 2 and 6), so the
// operator station and the recorder describe them like the catalog's. It lives here, not beside
// the structs in firmware_like/rcs/kernel_messages.hpp, because the kernel includes nothing of
// msg: msg already builds on the kernel's CommandVerb.
#pragma once

#include <cstddef>

#include "firmware_like/msg/field_info.hpp"
#include "firmware_like/rcs/kernel_messages.hpp"

namespace traverse::msg {

template <>
struct MessageFields<rcs::NodeCommand> {
  static constexpr const char* kName = rcs::NodeCommand::kTypeName;
  static constexpr FieldInfo kFields[] = {
      TRAVERSE_MSG_FIELD(rcs::NodeCommand, serial, "",
                         "command serial number, 0 before the first command"),
      TRAVERSE_MSG_FIELD(
          rcs::NodeCommand, verb, "",
          "CommandVerb: 1 init, 2 start, 3 stop, 100 and up module verbs (command_verbs.hpp)"),
      TRAVERSE_MSG_FIELD(rcs::NodeCommand, reserved, "", "zero"),
      TRAVERSE_MSG_FIELD(rcs::NodeCommand, args, "",
                         "verb arguments (kSetGoal: easting cm, northing cm, UTM zone, 1 north)"),
  };
};
static_assert(layout_complete<rcs::NodeCommand>());
template <>
struct MessageFields<rcs::NodeStatus> {
  static constexpr const char* kName = rcs::NodeStatus::kTypeName;
  static constexpr FieldInfo kFields[] = {
      TRAVERSE_MSG_FIELD(rcs::NodeStatus, echo_serial, "", "serial of the command being executed"),
      TRAVERSE_MSG_FIELD(rcs::NodeStatus, echo_verb, "", "verb of the command being executed"),
      TRAVERSE_MSG_FIELD(rcs::NodeStatus, state, "", "NodeState: 0 done, 1 exec, 2 error"),
      TRAVERSE_MSG_FIELD(rcs::NodeStatus, reserved, "", "zero"),
      TRAVERSE_MSG_FIELD(rcs::NodeStatus, heartbeat, "count",
                         "increments every cycle the node runs"),
      TRAVERSE_MSG_FIELD(rcs::NodeStatus, cycle_min_ns, "ns", "shortest cycle"),
      TRAVERSE_MSG_FIELD(rcs::NodeStatus, cycle_mean_ns, "ns", "mean cycle"),
      TRAVERSE_MSG_FIELD(rcs::NodeStatus, cycle_max_ns, "ns", "longest cycle"),
      TRAVERSE_MSG_FIELD(rcs::NodeStatus, deadline_misses, "count",
                         "cycles that overran their period"),
      TRAVERSE_MSG_FIELD(rcs::NodeStatus, error_code, "",
                         "module-defined (WmError, PlannerError); 0 unless state is error"),
      TRAVERSE_MSG_FIELD(rcs::NodeStatus, name, "", "node name"),
      TRAVERSE_MSG_FIELD(rcs::NodeStatus, module, "", "module-specific status fields"),
  };
};
static_assert(layout_complete<rcs::NodeStatus>());
template <>
struct MessageFields<rcs::HierarchyEntry> {
  static constexpr const char* kName = "HierarchyEntry";
  static constexpr FieldInfo kFields[] = {
      TRAVERSE_MSG_FIELD(rcs::HierarchyEntry, name, "", "node name"),
      TRAVERSE_MSG_FIELD(rcs::HierarchyEntry, state, "", "NodeState: 0 done, 1 exec, 2 error"),
      TRAVERSE_MSG_FIELD(rcs::HierarchyEntry, health, "",
                         "NodeHealth: 0 not connected, 1 ok, 2 late, 3 dead, 4 error"),
      TRAVERSE_MSG_FIELD(rcs::HierarchyEntry, echo_verb, "", "verb the node echoes"),
      TRAVERSE_MSG_FIELD(rcs::HierarchyEntry, echo_serial, "", "serial the node echoes"),
      TRAVERSE_MSG_FIELD(rcs::HierarchyEntry, sent_serial, "", "serial last sent to the node"),
      TRAVERSE_MSG_FIELD(rcs::HierarchyEntry, warn_count, "count", "times the node went late"),
      TRAVERSE_MSG_FIELD(rcs::HierarchyEntry, fatal_count, "count", "times the node went dead"),
      TRAVERSE_MSG_FIELD(rcs::HierarchyEntry, deadline_misses, "count", "cycles the node overran"),
      TRAVERSE_MSG_FIELD(rcs::HierarchyEntry, heartbeat, "count", "the node heartbeat"),
      TRAVERSE_MSG_FIELD(rcs::HierarchyEntry, cycle_mean_ns, "ns", "mean cycle"),
      TRAVERSE_MSG_FIELD(rcs::HierarchyEntry, cycle_max_ns, "ns", "longest cycle"),
  };
};
static_assert(layout_complete<rcs::HierarchyEntry>());
template <>
struct MessageFields<rcs::HierarchyStatus> {
  static constexpr const char* kName = rcs::HierarchyStatus::kTypeName;
  static constexpr FieldInfo kFields[] = {
      TRAVERSE_MSG_FIELD(rcs::HierarchyStatus, count, "count",
                         "entries in use at the front of entries"),
      TRAVERSE_MSG_FIELD(rcs::HierarchyStatus, reserved, "", "zero"),
      TRAVERSE_MSG_FIELD(rcs::HierarchyStatus, entries, "", "one per supervised node"),
  };
};
static_assert(layout_complete<rcs::HierarchyStatus>());
}  // namespace traverse::msg
