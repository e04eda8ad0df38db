// The kernel's own messages: the RCS command/status handshake between a node and its superior,
// and the supervisor's view of the whole hierarchy (paper sections 2 and 6, DESIGN.md section 1).
// A command carries a serial number; the status echoes the serial it is executing and says
// EXEC, DONE or ERROR.
#pragma once

#include <cstddef>
#include <cstdint>

namespace traverse::rcs {

constexpr std::size_t kNodeNameLength = 24;  // including the terminating zero
constexpr std::size_t kModuleStatusBytes = 64;
constexpr std::size_t kMaxHierarchyNodes = 32;

enum class CommandVerb : std::uint16_t {
  kNone = 0,
  kInit = 1,               // reset to a known state; completes at once (DONE)
  kStart = 2,              // begin executing (EXEC until the module finishes or is stopped)
  kStop = 3,               // stop executing; completes at once (DONE)
  kFirstModuleVerb = 100,  // module-specific commands start here
};

enum class NodeState : std::uint8_t { kDone = 0, kExec = 1, kError = 2 };

struct NodeCommand {
  static constexpr std::uint16_t kTypeId = 1;
  static constexpr const char* kTypeName = "NodeCommand";
  std::uint32_t serial = 0;  // 0 means "no command yet"
  CommandVerb verb = CommandVerb::kNone;
  std::uint16_t reserved = 0;
  std::int32_t args[4] = {};
};

struct NodeStatus {
  static constexpr std::uint16_t kTypeId = 2;
  static constexpr const char* kTypeName = "NodeStatus";
  std::uint32_t echo_serial = 0;
  CommandVerb echo_verb = CommandVerb::kNone;
  NodeState state = NodeState::kDone;
  std::uint8_t reserved = 0;
  std::uint64_t heartbeat = 0;  // increments every cycle the node runs
  std::int64_t cycle_min_ns = 0;
  std::int64_t cycle_mean_ns = 0;
  std::int64_t cycle_max_ns = 0;
  std::uint32_t deadline_misses = 0;
  std::uint32_t error_code = 0;  // module-defined; 0 when state is not ERROR
  char name[kNodeNameLength] = {};
  std::uint8_t module[kModuleStatusBytes] = {};  // module-specific fields
};

// How the supervisor judges a subordinate, as the diagnostics tool colours it (paper section 6).
enum class NodeHealth : std::uint8_t {
  kNotConnected = 0,  // no status seen yet
  kOk = 1,
  kLate = 2,   // heartbeat has not advanced for the warn limit
  kDead = 3,   // heartbeat has not advanced for the fatal limit
  kError = 4,  // the node reports ERROR
};

struct HierarchyEntry {
  char name[kNodeNameLength] = {};
  NodeState state = NodeState::kDone;
  NodeHealth health = NodeHealth::kNotConnected;
  CommandVerb echo_verb = CommandVerb::kNone;
  std::uint32_t echo_serial = 0;
  std::uint32_t sent_serial = 0;
  std::uint32_t warn_count = 0;   // times the node went late
  std::uint32_t fatal_count = 0;  // times the node went dead
  std::uint32_t deadline_misses = 0;
  std::uint64_t heartbeat = 0;
  std::int64_t cycle_mean_ns = 0;
  std::int64_t cycle_max_ns = 0;
};

struct HierarchyStatus {
  static constexpr std::uint16_t kTypeId = 3;
  static constexpr const char* kTypeName = "HierarchyStatus";
  std::uint32_t count = 0;
  std::uint32_t reserved = 0;
  HierarchyEntry entries[kMaxHierarchyNodes] = {};
};

// Fixed layouts: these cross shared memory and the wire, so every target must agree.
static_assert(sizeof(NodeCommand) == 24);
static_assert(sizeof(NodeStatus) == 136);
static_assert(sizeof(HierarchyEntry) == 72);
static_assert(sizeof(HierarchyStatus) == 8 + kMaxHierarchyNodes * sizeof(HierarchyEntry));

const char* to_string(NodeState state);
const char* to_string(NodeHealth health);
const char* to_string(CommandVerb verb);

}  // namespace traverse::rcs
