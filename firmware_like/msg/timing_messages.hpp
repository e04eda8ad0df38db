// The executive's timing as a message (DESIGN.md section 3: bounded time, measured; paper
// section 6: the operator sees every module's cycle time): per rate group the wake-up lateness
// and per node the compute time per cycle, from the executive's histograms, with the deadline
// misses and the allocations since start. The vehicle image publishes it on `executive.timing`
// with every progress line, for the operator station and recordings. Fixed layout.
#pragma once

#include <cstdint>

#include "firmware_like/msg/capacities.hpp"
#include "firmware_like/msg/field_info.hpp"

namespace traverse::msg {

struct GroupTiming {
  static constexpr const char* kTypeName = "GroupTiming";
  char name[16] = {};
  std::int64_t wake_p50_ns = 0;  // release to the group's thread running
  std::int64_t wake_p99_ns = 0;
  std::int64_t wake_p999_ns = 0;
  std::int64_t wake_max_ns = 0;
  std::uint64_t cycles = 0;
  std::uint64_t slips = 0;  // releases skipped because a cycle ran past them
};
static_assert(sizeof(GroupTiming) == 64);

template <>
struct MessageFields<GroupTiming> {
  static constexpr const char* kName = GroupTiming::kTypeName;
  static constexpr FieldInfo kFields[] = {
      TRAVERSE_MSG_FIELD(GroupTiming, name, "", "the rate group (its thread's name)"),
      TRAVERSE_MSG_FIELD(GroupTiming, wake_p50_ns, "ns", "wake-up lateness, median"),
      TRAVERSE_MSG_FIELD(GroupTiming, wake_p99_ns, "ns", "wake-up lateness, 99th percentile"),
      TRAVERSE_MSG_FIELD(GroupTiming, wake_p999_ns, "ns", "wake-up lateness, 99.9th percentile"),
      TRAVERSE_MSG_FIELD(GroupTiming, wake_max_ns, "ns", "wake-up lateness, largest"),
      TRAVERSE_MSG_FIELD(GroupTiming, cycles, "", "cycles run"),
      TRAVERSE_MSG_FIELD(GroupTiming, slips, "", "releases skipped: a cycle ran past them"),
  };
};
static_assert(layout_complete<GroupTiming>());

struct NodeTiming {
  static constexpr const char* kTypeName = "NodeTiming";
  char name[24] = {};
  std::int64_t compute_p50_ns = 0;  // per cycle
  std::int64_t compute_p99_ns = 0;
  std::int64_t compute_max_ns = 0;
  std::uint32_t deadline_misses = 0;
  std::uint32_t group = 0;  // index into ExecutiveTiming::groups
};
static_assert(sizeof(NodeTiming) == 56);

template <>
struct MessageFields<NodeTiming> {
  static constexpr const char* kName = NodeTiming::kTypeName;
  static constexpr FieldInfo kFields[] = {
      TRAVERSE_MSG_FIELD(NodeTiming, name, "", "the node"),
      TRAVERSE_MSG_FIELD(NodeTiming, compute_p50_ns, "ns", "compute per cycle, median"),
      TRAVERSE_MSG_FIELD(NodeTiming, compute_p99_ns, "ns", "compute per cycle, 99th percentile"),
      TRAVERSE_MSG_FIELD(NodeTiming, compute_max_ns, "ns", "compute per cycle, largest"),
      TRAVERSE_MSG_FIELD(NodeTiming, deadline_misses, "",
                         "cycles that finished more than a period after their release"),
      TRAVERSE_MSG_FIELD(NodeTiming, group, "", "its rate group: an index into groups"),
  };
};
static_assert(layout_complete<NodeTiming>());

struct ExecutiveTiming {
  static constexpr std::uint16_t kTypeId = 160;
  static constexpr const char* kTypeName = "ExecutiveTiming";
  std::int64_t stamp_ns = 0;
  std::uint64_t allocations_after_start = 0;
  std::uint32_t deadline_misses = 0;  // over every node
  std::uint32_t group_count = 0;      // groups[0 .. group_count) are in use
  std::uint32_t node_count = 0;       // nodes[0 .. node_count)
  std::uint32_t reserved = 0;
  GroupTiming groups[kTimingGroups];
  NodeTiming nodes[kTimingNodes];
};
static_assert(sizeof(ExecutiveTiming) == 32 + 64 * kTimingGroups + 56 * kTimingNodes);

template <>
struct MessageFields<ExecutiveTiming> {
  static constexpr const char* kName = ExecutiveTiming::kTypeName;
  static constexpr FieldInfo kFields[] = {
      TRAVERSE_MSG_FIELD(ExecutiveTiming, stamp_ns, "ns", "when the figures were taken"),
      TRAVERSE_MSG_FIELD(ExecutiveTiming, allocations_after_start, "",
                         "heap allocations since the executive started (0 expected)"),
      TRAVERSE_MSG_FIELD(ExecutiveTiming, deadline_misses, "", "over every node"),
      TRAVERSE_MSG_FIELD(ExecutiveTiming, group_count, "", "rate groups in use"),
      TRAVERSE_MSG_FIELD(ExecutiveTiming, node_count, "", "nodes in use"),
      TRAVERSE_MSG_FIELD(ExecutiveTiming, reserved, "", "zero"),
      TRAVERSE_MSG_FIELD(ExecutiveTiming, groups, "", "per rate group, group_count in use"),
      TRAVERSE_MSG_FIELD(ExecutiveTiming, nodes, "", "per node, node_count in use"),
  };
};
static_assert(layout_complete<ExecutiveTiming>());

}  // namespace traverse::msg
