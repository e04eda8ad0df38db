// The BG2 supervisor node (paper section 5: the LAGR Supervisor starts and shuts down the system,
// reads the final goal and sends it to the waypoint generator, and tells SP and WM when to save
// and clear their maps; DESIGN.md section 1: 1 Hz and on events). It reads the other modules'
// NodeStatus and sends its commands (rcs::NodeCommand with the mission's serials) through the
// kernel's subordinate table (firmware_like/rcs/supervisor.hpp: serials, heartbeats, the
// hierarchy), one entry per module, reads POSE's global pose and runs MissionSupervisor. The
// mission's outcome and times are exposed for the caller (the closed-loop runner).
// See docs/bg-nodes.md. Start-up may allocate; run_cycle does not.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "firmware_like/msg/pose_messages.hpp"
#include "firmware_like/rcs/channel.hpp"
#include "firmware_like/rcs/config_file.hpp"
#include "firmware_like/rcs/node.hpp"
#include "firmware_like/rcs/supervisor.hpp"
#include "planning/mission/mission_supervisor.hpp"

namespace traverse::planning::nodes {

// A bit of supervisor.status byte 3 beside the mission's kDegradedGps and kDegradedModule, set by
// the node while the follower reports that it stopped for want of perception (its stop reason,
// follower status byte 3, is planning/bg1_follower's StopReason::kNoPerception): both cameras
// lost, the vehicle slowing to a stop or standing (docs/faults.md).
constexpr std::uint8_t kDegradedPerception = 1u << 2;
constexpr std::uint8_t kFollowerStopNoPerception = 6;

struct SupervisorNodeConfig {
  supervisor::SupervisorConfig supervisor;
  // The mission cycle runs at least this often (1 Hz), and also in any node cycle where a
  // module's state or health changed, or the mission was just started.
  rcs::Nanos period = rcs::kNanosPerSecond;
};

// One subordinate as the supervisor sees it (a view of its subordinate table entry).
struct ModuleLink {
  bool bound = false;
  supervisor::ModuleStatus status;  // as given to MissionSupervisor
  rcs::NodeState state = rcs::NodeState::kDone;
  std::uint64_t heartbeat = 0;
  bool seen = false;              // a status arrived at least once
  std::uint32_t sent_serial = 0;  // last command sent
  rcs::CommandVerb sent_verb = rcs::CommandVerb::kNone;
  std::uint32_t echo_serial = 0;  // as its status echoes it
  std::uint32_t commands_sent = 0;
  // The last command was acknowledged: echoed with DONE or ERROR (or EXEC for kStart).
  bool acknowledged() const { return sent_serial != 0 && echo_serial == sent_serial; }
};

class SupervisorNode : public rcs::Node {
 public:
  explicit SupervisorNode(const supervisor::MissionGoal& goal,
                          const SupervisorNodeConfig& config = {});

  // Start-up: reads the goal file (planning/mission/goal_file.hpp). False, with the file, line
  // and key in `error`, leaves the goal as it was.
  bool load_goal(const std::string& path, rcs::ConfigError& error);

  // Start-up. A module left unbound is not part of this configuration: it is reported to the
  // mission logic as healthy and receives no commands.
  void bind_module(supervisor::ModuleId id, rcs::ChannelReader<rcs::NodeStatus> status,
                   rcs::ChannelWriter<rcs::NodeCommand> command);
  void bind_pose(rcs::ChannelReader<msg::GlobalPose> pose) { pose_in_ = pose; }
  // Optional: the hierarchy (every module's state and heartbeat health) for the operator.
  void bind_hierarchy(rcs::ChannelWriter<rcs::HierarchyStatus> out) {
    modules_.bind_hierarchy(out);
  }

  supervisor::MissionState mission_state() const { return mission_.state(); }
  bool finished() const { return supervisor::is_final(mission_.state()); }
  rcs::Nanos started_at() const { return started_at_; }
  rcs::Nanos finished_at() const { return finished_at_; }  // -1 while not finished
  double elapsed_s() const { return last_output_.elapsed_s; }
  const supervisor::SupervisorOutput& last_output() const { return last_output_; }
  // The degraded bits as published (status byte 3): the mission's and kDegradedPerception.
  std::uint8_t degraded() const;
  const supervisor::MissionGoal& goal() const { return mission_.goal(); }
  ModuleLink link(supervisor::ModuleId id) const;
  const rcs::SubordinateTable& modules() const { return modules_; }
  std::uint32_t commands_sent() const { return commands_sent_; }
  std::uint64_t mission_cycles() const { return mission_cycles_; }

 protected:
  rcs::NodeState on_command(const rcs::NodeCommand& command) override;
  void always(const rcs::CycleContext& context) override;
  rcs::NodeState execute(const rcs::CycleContext& context) override;
  void fill_module_status(std::uint8_t (&bytes)[rcs::kModuleStatusBytes]) override;

 private:
  bool read_modules(rcs::Nanos now);  // true when a state or health changed
  void send(supervisor::ModuleId id, const rcs::NodeCommand& command);
  void dispatch(const supervisor::SupervisorCommand& command);

  SupervisorNodeConfig config_;
  supervisor::MissionSupervisor mission_;
  rcs::SubordinateTable modules_;  // entry i is ModuleId i
  std::array<supervisor::ModuleStatus, supervisor::kModuleCount> module_status_{};
  rcs::ChannelReader<msg::GlobalPose> pose_in_;

  bool start_requested_ = false;
  bool stop_requested_ = false;  // the operator's kStop
  bool clock_seen_ = false;      // read_modules has run once
  supervisor::SupervisorInputs inputs_;
  supervisor::SupervisorOutput last_output_;
  rcs::Nanos next_mission_cycle_ = 0;
  rcs::Nanos started_at_ = -1;
  rcs::Nanos finished_at_ = -1;
  std::uint32_t commands_sent_ = 0;
  std::uint64_t mission_cycles_ = 0;
};

}  // namespace traverse::planning::nodes
