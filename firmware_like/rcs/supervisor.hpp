// The supervisor skeleton (BG2 supervisor's kernel part, paper sections 5 and 6; DESIGN.md
// section 1): starts and stops its subordinates by command, watches their heartbeats, and
// publishes the hierarchy with each node's state and health for the operator and diagnostics.
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware_like/rcs/channel.hpp"
#include "firmware_like/rcs/kernel_messages.hpp"
#include "firmware_like/rcs/node.hpp"
#include "firmware_like/rcs/time.hpp"

namespace traverse::rcs {

struct HeartbeatLimits {
  Nanos warn_after = 500 * kNanosPerMilli;  // no heartbeat progress for this long: late
  Nanos fatal_after = 2 * kNanosPerSecond;  // ... and for this long: dead
};

class Supervisor : public Node {
 public:
  // Entry 0 of the published hierarchy is the supervisor itself.
  static constexpr std::size_t kMaxSubordinates = kMaxHierarchyNodes - 1;

  Supervisor(const char* name, HeartbeatLimits limits);

  // Start-up. False when the table is full.
  bool add_subordinate(const char* name, ChannelWriter<NodeCommand> command_out,
                       ChannelReader<NodeStatus> status_in);
  void bind_hierarchy(ChannelWriter<HierarchyStatus> hierarchy_out) {
    hierarchy_out_ = hierarchy_out;
  }

  // Sends a command with the next serial number.
  void command(std::size_t subordinate, CommandVerb verb);
  void command_all(CommandVerb verb);

  std::size_t subordinate_count() const { return count_; }
  const HierarchyStatus& hierarchy() const { return hierarchy_; }
  // True once any subordinate has been dead or in error: the caller stops the vehicle.
  bool fatal_fault() const { return fatal_fault_; }

 protected:
  NodeState on_command(const NodeCommand& command) override;
  NodeState execute(const CycleContext& context) override;
  void always(const CycleContext& context) override;

 private:
  struct Subordinate {
    ChannelWriter<NodeCommand> command_out;
    ChannelReader<NodeStatus> status_in;
    NodeStatus last;
    bool watched = false;  // looked at in at least one cycle
    bool seen = false;     // a status has arrived
    Nanos last_progress = 0;
  };

  void watch(Subordinate& sub, HierarchyEntry& entry, Nanos now);

  HeartbeatLimits limits_;
  Subordinate subordinates_[kMaxSubordinates];
  std::size_t count_ = 0;
  std::uint32_t next_serial_ = 1;
  bool fatal_fault_ = false;
  HierarchyStatus hierarchy_;
  ChannelWriter<HierarchyStatus> hierarchy_out_;
};

}  // namespace traverse::rcs
