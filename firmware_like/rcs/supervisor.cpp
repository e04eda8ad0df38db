#include "firmware_like/rcs/supervisor.hpp"

#include <cstring>

namespace traverse::rcs {

namespace {
void copy_name(char (&to)[kNodeNameLength], const char* from) {
  std::strncpy(to, from, kNodeNameLength - 1);
  to[kNodeNameLength - 1] = '\0';
}
}  // namespace

SubordinateTable::SubordinateTable(const char* supervisor_name, HeartbeatLimits limits)
    : limits_(limits) {
  hierarchy_.count = 1;
  copy_name(hierarchy_.entries[0].name, supervisor_name);
  hierarchy_.entries[0].health = NodeHealth::kOk;
}

bool SubordinateTable::add(const char* name, ChannelWriter<NodeCommand> command_out,
                           ChannelReader<NodeStatus> status_in) {
  if (count_ == kCapacity)
    return false;
  subordinates_[count_] = Subordinate{};
  subordinates_[count_].command_out = command_out;
  subordinates_[count_].status_in = status_in;
  HierarchyEntry& entry = hierarchy_.entries[count_ + 1];
  entry = HierarchyEntry{};
  copy_name(entry.name, name);
  ++count_;
  hierarchy_.count = static_cast<std::uint32_t>(count_ + 1);
  return true;
}

void SubordinateTable::bind(std::size_t i, ChannelWriter<NodeCommand> command_out,
                            ChannelReader<NodeStatus> status_in) {
  if (i >= count_)
    return;
  subordinates_[i].command_out = command_out;
  subordinates_[i].status_in = status_in;
}

bool SubordinateTable::send(std::size_t i, const NodeCommand& command) {
  if (i >= count_ || !subordinates_[i].command_out.valid())
    return false;
  Subordinate& sub = subordinates_[i];
  sub.command_out.write(command);
  sub.sent_serial = command.serial;
  sub.sent_verb = command.verb;
  ++sub.commands_sent;
  hierarchy_.entries[i + 1].sent_serial = command.serial;
  return true;
}

void SubordinateTable::command(std::size_t i, CommandVerb verb) {
  if (i >= count_)
    return;
  NodeCommand command;
  command.serial = next_serial_++;
  if (next_serial_ == 0)
    next_serial_ = 1;  // 0 means "no command": never send it
  command.verb = verb;
  send(i, command);
}

void SubordinateTable::command_all(CommandVerb verb) {
  for (std::size_t i = 0; i < count_; ++i)
    command(i, verb);
}

bool SubordinateTable::poll(std::size_t i, Nanos now) {
  Subordinate& sub = subordinates_[i];
  if (sub.polled_from < 0)
    sub.polled_from = now;
  NodeStatus status;
  if (!sub.status_in.valid() || !sub.status_in.read(status).is_new())
    return false;
  // A status whose heartbeat has not moved is a republished copy, not a sign of life.
  if (!sub.seen || status.heartbeat != sub.last.heartbeat)
    sub.heartbeat_at = now;
  sub.seen = true;
  sub.last = status;
  return true;
}

void SubordinateTable::poll_all(Nanos now) {
  for (std::size_t i = 0; i < count_; ++i)
    poll(i, now);
}

NodeHealth SubordinateTable::judge(const Subordinate& sub, Nanos now) const {
  const Nanos silent = now - (sub.seen ? sub.heartbeat_at : sub.polled_from);
  if (sub.seen && sub.last.state == NodeState::kError)
    return NodeHealth::kError;
  if (silent >= limits_.fatal_after)
    return NodeHealth::kDead;
  if (silent >= limits_.warn_after)
    return NodeHealth::kLate;
  if (!sub.seen)
    return NodeHealth::kNotConnected;
  return NodeHealth::kOk;
}

void SubordinateTable::publish(const Node& self, Nanos now) {
  for (std::size_t i = 0; i < count_; ++i) {
    const Subordinate& sub = subordinates_[i];
    HierarchyEntry& entry = hierarchy_.entries[i + 1];
    const NodeHealth health = sub.polled_from < 0 ? NodeHealth::kNotConnected : judge(sub, now);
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
  HierarchyEntry& entry = hierarchy_.entries[0];
  entry.state = self.state();
  entry.heartbeat = self.last_status().heartbeat + 1;  // the status about to be posted
  entry.echo_serial = self.last_status().echo_serial;
  entry.echo_verb = self.last_status().echo_verb;
  entry.cycle_mean_ns = self.stats().mean();
  entry.cycle_max_ns = self.stats().max;
  entry.deadline_misses = self.stats().deadline_misses;
  if (hierarchy_out_.valid())
    hierarchy_out_.write(hierarchy_);
}

}  // namespace traverse::rcs
