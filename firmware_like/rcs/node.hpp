// A node: one module bound to its command input and status output, run by the executive on a
// rate (paper section 5: sleep until the cycle starts, read inputs, compute, write outputs, post
// status). It implements the RCS handshake: a new command serial is accepted once, the status
// echoes it with EXEC, DONE or ERROR, and carries a heartbeat and the cycle-time statistics.
#pragma once

#include <cstdint>

#include "firmware_like/rcs/channel.hpp"
#include "firmware_like/rcs/kernel_messages.hpp"
#include "firmware_like/rcs/periodic.hpp"

namespace traverse::rcs {

class Node : public Periodic {
 public:
  explicit Node(const char* name);

  const char* name() const override { return status_.name; }

  // Start-up: where commands come from and status goes. Either may be left unbound.
  void bind_command(ChannelReader<NodeCommand> command_in) { command_in_ = command_in; }
  void bind_status(ChannelWriter<NodeStatus> status_out) { status_out_ = status_out; }

  // Reads a new command if any, runs one cycle of the module while it is executing, posts status.
  void run_cycle(const CycleContext& context) final;

  NodeState state() const { return status_.state; }
  const NodeStatus& last_status() const { return status_; }

 protected:
  // A new command arrived. The default handles the kernel verbs: kInit and kStop finish at once
  // (DONE), kStart begins executing (EXEC); anything else is refused (ERROR).
  virtual NodeState on_command(const NodeCommand& command);

  // Called every cycle while the state is EXEC: the module's work. Returns the state after the
  // cycle (EXEC to go on, DONE when finished, ERROR on failure with set_error_code()).
  virtual NodeState execute(const CycleContext& context) = 0;

  // Called every cycle whatever the state, e.g. to keep reading inputs while idle.
  virtual void always(const CycleContext&) {}

  // Fills module-specific status bytes before the status is posted.
  virtual void fill_module_status(std::uint8_t (&)[kModuleStatusBytes]) {}

  void set_error_code(std::uint32_t code) { status_.error_code = code; }

 private:
  void accept_new_command();
  void publish_status();

  ChannelReader<NodeCommand> command_in_;
  ChannelWriter<NodeStatus> status_out_;
  NodeStatus status_;
};

// The kernel verbs of a node that keeps up its work (a map, a model) while idle between module
// verbs, which complete at once: kStart sets `running` (EXEC), kStop and kInit clear it (DONE).
// True, with the state to return, when `command` was one of them.
bool running_verb(const NodeCommand& command, bool& running, NodeState& state);

}  // namespace traverse::rcs
