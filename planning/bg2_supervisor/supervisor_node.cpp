#include "planning/bg2_supervisor/supervisor_node.hpp"

#include <cstring>

#include "firmware_like/msg/command_verbs.hpp"
#include "planning/mission/goal_file.hpp"

namespace traverse::planning::nodes {

using supervisor::CommandType;
using supervisor::Health;
using supervisor::ModuleId;

namespace {

constexpr std::size_t idx(ModuleId id) {
  return static_cast<std::size_t>(id);
}

// ERROR is fatal; executing with an error code is the module's own "degraded" (e.g. BG0 without
// vehicle status keeps executing and reports code 1).
Health health_of(const rcs::NodeStatus& s) {
  if (s.state == rcs::NodeState::kError)
    return Health::kFatal;
  if (s.state == rcs::NodeState::kExec && s.error_code != 0)
    return Health::kDegraded;
  return Health::kOk;
}

}  // namespace

SupervisorNode::SupervisorNode(const supervisor::MissionGoal& goal,
                               const SupervisorNodeConfig& config)
    : Node("supervisor"),
      config_(config),
      mission_(goal, config.supervisor),
      modules_("supervisor", rcs::HeartbeatLimits{}) {
  for (std::size_t i = 0; i < supervisor::kModuleCount; ++i)
    modules_.add(supervisor::to_string(static_cast<ModuleId>(i)));
}

ModuleLink SupervisorNode::link(ModuleId id) const {
  const std::size_t i = idx(id);
  ModuleLink link;
  link.bound = modules_.status_bound(i) || modules_.command_bound(i);
  link.status = module_status_[i];
  link.state = modules_.status(i).state;
  link.heartbeat = modules_.status(i).heartbeat;
  link.seen = modules_.seen(i);
  link.sent_serial = modules_.sent_serial(i);
  link.sent_verb = modules_.sent_verb(i);
  link.echo_serial = modules_.status(i).echo_serial;
  link.commands_sent = modules_.commands_sent(i);
  return link;
}

bool SupervisorNode::load_goal(const std::string& path, rcs::ConfigError& error) {
  supervisor::MissionGoal goal = mission_.goal();
  if (!supervisor::load_goal_file(path, goal, error))
    return false;
  mission_ = supervisor::MissionSupervisor(goal, config_.supervisor);
  return true;
}

void SupervisorNode::bind_module(ModuleId id, rcs::ChannelReader<rcs::NodeStatus> status,
                                 rcs::ChannelWriter<rcs::NodeCommand> command) {
  modules_.bind(idx(id), command, status);
}

rcs::NodeState SupervisorNode::on_command(const rcs::NodeCommand& command) {
  if (command.verb == rcs::CommandVerb::kStart) {
    start_requested_ = true;
    return rcs::NodeState::kExec;
  }
  if (command.verb == rcs::CommandVerb::kStop) {
    stop_requested_ = true;
    return rcs::NodeState::kDone;
  }
  if (command.verb == msg::kSetGoal) {
    // The operator's new goal (checked by the operator gate): the mission takes it and sends it
    // to the planner; the supervisor's own state does not change.
    const msg::GoalArgs goal = msg::goal_of(command);
    if (!mission_.set_goal(goal.easting_m, goal.northing_m, goal.utm_zone, goal.north))
      return rcs::NodeState::kError;
    return state();
  }
  return Node::on_command(command);
}

bool SupervisorNode::read_modules(rcs::Nanos now) {
  bool changed = false;
  if (!clock_seen_) {
    // A module not heard from yet has been silent only since this node first ran: on the
    // vehicle's monotonic clock "since 0" would be hours, and every module stale at once.
    clock_seen_ = true;
    for (supervisor::ModuleStatus& status : module_status_)
      status.updated_at = now;
  }
  for (std::size_t i = 0; i < supervisor::kModuleCount; ++i) {
    supervisor::ModuleStatus& status = module_status_[i];
    if (!modules_.status_bound(i)) {
      // Not part of this configuration: never stale, never a fault.
      status = supervisor::ModuleStatus{Health::kOk, now};
      continue;
    }
    const bool was_seen = modules_.seen(i);
    const rcs::NodeState was_state = modules_.status(i).state;
    if (!modules_.poll(i, now))
      continue;
    const rcs::NodeStatus& s = modules_.status(i);
    status.updated_at = modules_.heartbeat_at(i);
    const Health health = health_of(s);
    if (!was_seen || health != status.health || s.state != was_state)
      changed = true;
    status.health = health;
  }
  return changed;
}

void SupervisorNode::send(ModuleId id, const rcs::NodeCommand& command) {
  if (modules_.send(idx(id), command))
    ++commands_sent_;
}

void SupervisorNode::dispatch(const supervisor::SupervisorCommand& c) {
  rcs::NodeCommand command;
  command.serial = c.serial;
  // The combined planner node is bound as kWaypoints; a separate A* node as kPlanner would get
  // the same commands, but never twice on one channel.
  const auto to_planners = [&](const rcs::NodeCommand& cmd) {
    send(ModuleId::kWaypoints, cmd);
    if (modules_.command_out(idx(ModuleId::kPlanner)).core() !=
        modules_.command_out(idx(ModuleId::kWaypoints)).core())
      send(ModuleId::kPlanner, cmd);
  };
  switch (c.type) {
    case CommandType::kStart:
      command.verb = rcs::CommandVerb::kStart;
      for (std::size_t i = 0; i < supervisor::kModuleCount; ++i)
        send(static_cast<ModuleId>(i), command);
      break;
    case CommandType::kSendGoal: {
      const supervisor::MissionGoal& g = mission_.goal();
      to_planners(msg::make_goal_command(
          c.serial, msg::GoalArgs{g.easting_m, g.northing_m, g.utm_zone, g.north}));
      break;
    }
    case CommandType::kClearMaps:
      command.verb = msg::kClearMap;
      send(ModuleId::kWm1, command);
      send(ModuleId::kWm2, command);
      send(ModuleId::kSp2, command);
      break;
    case CommandType::kSaveMaps:
    case CommandType::kSaveWorldMap:
      command.verb = msg::kSaveMap;
      send(ModuleId::kWm2, command);
      if (c.type == CommandType::kSaveMaps) {  // a failed run's way is no route to keep
        command.verb = msg::kSaveRoute;
        to_planners(command);
      }
      break;
    case CommandType::kStopVehicle:
      command.verb = rcs::CommandVerb::kStop;
      send(ModuleId::kFollower, command);
      send(ModuleId::kComms, command);
      break;
    case CommandType::kUseLocalPose:
    case CommandType::kUseGlobalPose:
      command.verb =
          c.type == CommandType::kUseLocalPose ? msg::kUseLocalPose : msg::kUseGlobalPose;
      to_planners(command);
      break;
  }
}

void SupervisorNode::always(const rcs::CycleContext& context) {
  const rcs::Nanos now = context.now;
  const bool changed = read_modules(now);
  if (modules_.hierarchy_bound())
    modules_.publish(*this, now);
  msg::GlobalPose pose;
  if (pose_in_.read(pose).is_new() && pose.valid != 0) {
    inputs_.has_global_pose = true;
    inputs_.global_position = {pose.easting_m, pose.northing_m};
    inputs_.utm_zone = pose.utm_zone;
    inputs_.north = pose.north != 0;
    inputs_.gps_fix_at = pose.last_fix_ns > 0 ? pose.last_fix_ns : -1;
  }
  bool event = changed;
  if (start_requested_) {
    start_requested_ = false;
    if (mission_.start(now)) {
      started_at_ = now;
      next_mission_cycle_ = now;
      event = true;
    }
  }
  if (stop_requested_) {
    stop_requested_ = false;
    event = mission_.request_stop() || event;
  }
  if (mission_.state() == supervisor::MissionState::kIdle || finished())
    return;
  // The 1 Hz schedule is counted from the start; events add cycles without moving it.
  const bool periodic = now >= next_mission_cycle_;
  if (!event && !periodic)
    return;
  while (config_.period > 0 && next_mission_cycle_ <= now)
    next_mission_cycle_ += config_.period;
  ++mission_cycles_;
  inputs_.now = now;
  for (std::size_t i = 0; i < supervisor::kModuleCount; ++i)
    inputs_.modules[i] = module_status_[i];
  last_output_ = mission_.cycle(inputs_);
  for (const supervisor::SupervisorCommand& c : last_output_.commands)
    dispatch(c);
  if (finished())
    finished_at_ = now;
}

rcs::NodeState SupervisorNode::execute(const rcs::CycleContext&) {
  const supervisor::MissionState s = mission_.state();
  if (!supervisor::is_final(s))
    return rcs::NodeState::kExec;
  if (s == supervisor::MissionState::kSucceeded)
    return rcs::NodeState::kDone;
  set_error_code(static_cast<std::uint32_t>(s));
  return rcs::NodeState::kError;
}

std::uint8_t SupervisorNode::degraded() const {
  // The follower's stop reason is read from its latest status at every cycle, not only at the
  // mission's 1 Hz cycles: the report follows the follower's own rule at once.
  const std::size_t follower = idx(ModuleId::kFollower);
  const bool no_perception = modules_.status_bound(follower) && modules_.seen(follower) &&
                             modules_.status(follower).module[3] == kFollowerStopNoPerception;
  return static_cast<std::uint8_t>(last_output_.degraded |
                                   (no_perception ? kDegradedPerception : 0u));
}

void SupervisorNode::fill_module_status(std::uint8_t (&bytes)[rcs::kModuleStatusBytes]) {
  // Layout: mission state, fault reason, fault module, degraded bits, then little-endian as in
  // memory: distance to goal (f32 at 4, -1 before a global pose), elapsed s (f32 at 8), commands
  // sent (u32 at 12).
  std::memset(bytes, 0, sizeof bytes);
  bytes[0] = static_cast<std::uint8_t>(mission_.state());
  bytes[1] = static_cast<std::uint8_t>(last_output_.fault);
  bytes[2] = static_cast<std::uint8_t>(last_output_.fault_module);
  bytes[3] = degraded();
  const float values[2] = {static_cast<float>(last_output_.distance_to_goal_m),
                           static_cast<float>(last_output_.elapsed_s)};
  std::memcpy(bytes + 4, values, sizeof values);
  std::memcpy(bytes + 12, &commands_sent_, sizeof commands_sent_);
}

}  // namespace traverse::planning::nodes
