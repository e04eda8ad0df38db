#include "firmware_like/rcs/node.hpp"

#include <cstring>

namespace traverse::rcs {

Node::Node(const char* name) {
  std::strncpy(status_.name, name, kNodeNameLength - 1);
  status_.name[kNodeNameLength - 1] = '\0';
}

void Node::run_cycle(const CycleContext& context) {
  accept_new_command();
  always(context);
  if (status_.state == NodeState::kExec) {
    status_.state = execute(context);
  }
  publish_status();
}

NodeState Node::on_command(const NodeCommand& command) {
  switch (command.verb) {
    case CommandVerb::kInit:
    case CommandVerb::kStop:
      return NodeState::kDone;
    case CommandVerb::kStart:
      return NodeState::kExec;
    default:
      return NodeState::kError;
  }
}

bool running_verb(const NodeCommand& command, bool& running, NodeState& state) {
  switch (command.verb) {
    case CommandVerb::kStart:
      running = true;
      state = NodeState::kExec;
      return true;
    case CommandVerb::kStop:
    case CommandVerb::kInit:
      running = false;
      state = NodeState::kDone;
      return true;
    default:
      return false;
  }
}

void Node::accept_new_command() {
  if (!command_in_.valid())
    return;
  NodeCommand command;
  if (!command_in_.read(command).is_new())
    return;
  // A repeated serial is the same command seen again (latest-value channel): act on it once.
  if (command.serial == 0 || command.serial == status_.echo_serial)
    return;
  status_.echo_serial = command.serial;
  status_.echo_verb = command.verb;
  status_.error_code = 0;
  status_.state = on_command(command);
}

void Node::publish_status() {
  ++status_.heartbeat;
  const CycleStats& timing = stats();
  status_.cycle_min_ns = timing.min_or_zero();
  status_.cycle_mean_ns = timing.mean();
  status_.cycle_max_ns = timing.max;
  status_.deadline_misses = timing.deadline_misses;
  fill_module_status(status_.module);
  if (status_out_.valid())
    status_out_.write(status_);
}

}  // namespace traverse::rcs
