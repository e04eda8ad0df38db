#include "firmware_like/rcs/supervisor.hpp"

#include <cstring>

namespace traverse::rcs {

namespace {
void copy_name(char (&to)[kNodeNameLength], const char* from) {
  std::strncpy(to, from, kNodeNameLength - 1);
  to[kNodeNameLength - 1] = '\0';
}
}  // namespace

Supervisor::Supervisor(const char* name, HeartbeatLimits limits) : Node(name), limits_(limits) {
  hierarchy_.count = 1;
  copy_name(hierarchy_.entries[0].name, name);
  hierarchy_.entries[0].health = NodeHealth::kOk;
}

bool Supervisor::add_subordinate(const char* name, ChannelWriter<NodeCommand> command_out,
                                 ChannelReader<NodeStatus> status_in) {
  if (count_ == kMaxSubordinates)
    return false;
  subordinates_[count_] = Subordinate{command_out, status_in, NodeStatus{}, false, false, 0};
  HierarchyEntry& entry = hierarchy_.entries[count_ + 1];
  entry = HierarchyEntry{};
  copy_name(entry.name, name);
  ++count_;
  hierarchy_.count = static_cast<std::uint32_t>(count_ + 1);
  return true;
}

void Supervisor::command(std::size_t subordinate, CommandVerb verb) {
  if (subordinate >= count_)
    return;
  NodeCommand command;
  command.serial = next_serial_++;
  if (next_serial_ == 0)
    next_serial_ = 1;  // 0 means "no command": never send it
  command.verb = verb;
  subordinates_[subordinate].command_out.write(command);
  hierarchy_.entries[subordinate + 1].sent_serial = command.serial;
}

void Supervisor::command_all(CommandVerb verb) {
  for (std::size_t i = 0; i < count_; ++i)
    command(i, verb);
}

NodeState Supervisor::on_command(const NodeCommand& command) {
  switch (command.verb) {
    case CommandVerb::kInit:
    case CommandVerb::kStop:
      command_all(command.verb);
      return NodeState::kDone;
    case CommandVerb::kStart:
      command_all(CommandVerb::kStart);
      return NodeState::kExec;
    default:
      return NodeState::kError;
  }
}

NodeState Supervisor::execute(const CycleContext&) {
  return NodeState::kExec;
}

void Supervisor::always(const CycleContext& context) {
  for (std::size_t i = 0; i < count_; ++i) {
    watch(subordinates_[i], hierarchy_.entries[i + 1], context.now);
  }
  HierarchyEntry& self = hierarchy_.entries[0];
  self.state = state();
  self.heartbeat = last_status().heartbeat + 1;  // the status about to be posted
  self.echo_serial = last_status().echo_serial;
  self.echo_verb = last_status().echo_verb;
  self.cycle_mean_ns = stats().mean();
  self.cycle_max_ns = stats().max;
  self.deadline_misses = stats().deadline_misses;
  if (hierarchy_out_.valid())
    hierarchy_out_.write(hierarchy_);
}

void Supervisor::watch(Subordinate& sub, HierarchyEntry& entry, Nanos now) {
  // Silence counts from the first look, so a node that never posts status is reported dead too.
  if (!sub.watched) {
    sub.watched = true;
    sub.last_progress = now;
  }
  NodeStatus status;
  if (sub.status_in.valid() && sub.status_in.read(status).is_new()) {
    if (!sub.seen || status.heartbeat != sub.last.heartbeat)
      sub.last_progress = now;
    sub.seen = true;
    sub.last = status;
  }

  const Nanos silent = now - sub.last_progress;
  NodeHealth health = NodeHealth::kOk;
  if (sub.seen && sub.last.state == NodeState::kError) {
    health = NodeHealth::kError;
  } else if (silent >= limits_.fatal_after) {
    health = NodeHealth::kDead;
  } else if (silent >= limits_.warn_after) {
    health = NodeHealth::kLate;
  } else if (!sub.seen) {
    health = NodeHealth::kNotConnected;
  }

  if (health != entry.health) {
    if (health == NodeHealth::kLate)
      ++entry.warn_count;
    if (health == NodeHealth::kDead)
      ++entry.fatal_count;
  }
  if (health == NodeHealth::kDead || health == NodeHealth::kError)
    fatal_fault_ = true;

  entry.health = health;
  entry.state = sub.last.state;
  entry.echo_serial = sub.last.echo_serial;
  entry.echo_verb = sub.last.echo_verb;
  entry.heartbeat = sub.last.heartbeat;
  entry.cycle_mean_ns = sub.last.cycle_mean_ns;
  entry.cycle_max_ns = sub.last.cycle_max_ns;
  entry.deadline_misses = sub.last.deadline_misses;
}

}  // namespace traverse::rcs
