#include "firmware_like/rcs/kernel_messages.hpp"

namespace traverse::rcs {

const char* to_string(NodeState state) {
  switch (state) {
    case NodeState::kDone:
      return "DONE";
    case NodeState::kExec:
      return "EXEC";
    case NodeState::kError:
      return "ERROR";
  }
  return "?";
}

const char* to_string(NodeHealth health) {
  switch (health) {
    case NodeHealth::kNotConnected:
      return "not connected";
    case NodeHealth::kOk:
      return "ok";
    case NodeHealth::kLate:
      return "late";
    case NodeHealth::kDead:
      return "dead";
    case NodeHealth::kError:
      return "error";
  }
  return "?";
}

const char* to_string(CommandVerb verb) {
  switch (verb) {
    case CommandVerb::kNone:
      return "none";
    case CommandVerb::kInit:
      return "init";
    case CommandVerb::kStart:
      return "start";
    case CommandVerb::kStop:
      return "stop";
    default:
      return static_cast<std::uint16_t>(verb) >= 100 ? "module" : "?";
  }
}

}  // namespace traverse::rcs
