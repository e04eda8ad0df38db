// The supervisor's kernel (paper sections 5 and 6; DESIGN.md section 1): the one mechanism a
// supervisor node is built on. It holds a fixed table of subordinates, each reached by a command
// channel and watched through its status channel; sends commands with the RCS serial numbers;
// tells a fresh status from a republished copy by its heartbeat; judges each subordinate's health
// against heartbeat time limits (late, dead, in error); and publishes the hierarchy with every
// node's state and health for the operator and diagnostics. It decides nothing: the BG2
// supervisor (planning/bg2_supervisor/supervisor_node.hpp) and the demo board's supervisor
// (firmware_like/boards/demo/demo_nodes.hpp) decide what to command. No allocation after add().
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

class SubordinateTable {
 public:
  // Entry 0 of the published hierarchy is the supervisor itself.
  static constexpr std::size_t kCapacity = kMaxHierarchyNodes - 1;

  SubordinateTable(const char* supervisor_name, HeartbeatLimits limits);

  // Start-up. False when the table is full. A channel left unbound is never read or written.
  bool add(const char* name, ChannelWriter<NodeCommand> command_out = {},
           ChannelReader<NodeStatus> status_in = {});
  void bind(std::size_t subordinate, ChannelWriter<NodeCommand> command_out,
            ChannelReader<NodeStatus> status_in);
  void bind_hierarchy(ChannelWriter<HierarchyStatus> hierarchy_out) {
    hierarchy_out_ = hierarchy_out;
  }

  // Sends `command` as it is (the caller numbered it). False when no command channel is bound.
  bool send(std::size_t subordinate, const NodeCommand& command);
  // Sends `verb` with the table's next serial number.
  void command(std::size_t subordinate, CommandVerb verb);
  void command_all(CommandVerb verb);

  // Reads the subordinate's status channel: true when a new status arrived. Its heartbeat tells
  // a sign of life (heartbeat_at() moves) from a republished copy (it does not).
  bool poll(std::size_t subordinate, Nanos now);
  void poll_all(Nanos now);
  // Judges every subordinate's health by the time since its heartbeat last moved (silence counts
  // from the first poll, so one that never reports goes dead too), fills the hierarchy with
  // `self` as entry 0 and writes it when a hierarchy channel is bound. Call it from the
  // supervisor node's always(), after polling.
  void publish(const Node& self, Nanos now);

  std::size_t count() const { return count_; }
  bool status_bound(std::size_t i) const { return subordinates_[i].status_in.valid(); }
  bool command_bound(std::size_t i) const { return subordinates_[i].command_out.valid(); }
  const ChannelWriter<NodeCommand>& command_out(std::size_t i) const {
    return subordinates_[i].command_out;
  }
  const NodeStatus& status(std::size_t i) const { return subordinates_[i].last; }
  bool seen(std::size_t i) const { return subordinates_[i].seen; }
  Nanos heartbeat_at(std::size_t i) const { return subordinates_[i].heartbeat_at; }
  std::uint32_t sent_serial(std::size_t i) const { return subordinates_[i].sent_serial; }
  CommandVerb sent_verb(std::size_t i) const { return subordinates_[i].sent_verb; }
  std::uint32_t commands_sent(std::size_t i) const { return subordinates_[i].commands_sent; }
  const HierarchyStatus& hierarchy() const { return hierarchy_; }
  bool hierarchy_bound() const { return hierarchy_out_.valid(); }
  // True once any subordinate has been dead or in error: the caller stops the vehicle.
  bool fatal_fault() const { return fatal_fault_; }

 private:
  struct Subordinate {
    ChannelWriter<NodeCommand> command_out;
    ChannelReader<NodeStatus> status_in;
    NodeStatus last;
    bool seen = false;       // a status has arrived
    Nanos polled_from = -1;  // first poll: silence counts from here until a status arrives
    Nanos heartbeat_at = 0;  // when the heartbeat last moved (valid once seen)
    std::uint32_t sent_serial = 0;
    CommandVerb sent_verb = CommandVerb::kNone;
    std::uint32_t commands_sent = 0;
  };

  NodeHealth judge(const Subordinate& sub, Nanos now) const;

  HeartbeatLimits limits_;
  Subordinate subordinates_[kCapacity];
  std::size_t count_ = 0;
  std::uint32_t next_serial_ = 1;
  bool fatal_fault_ = false;
  HierarchyStatus hierarchy_;
  ChannelWriter<HierarchyStatus> hierarchy_out_;
};

}  // namespace traverse::rcs
