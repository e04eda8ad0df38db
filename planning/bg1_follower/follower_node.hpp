// The BG1 waypoint follower node with the custom behaviours (paper section 5; DESIGN.md sections 1
// and 7: 10 Hz, reads the waypoints, the WM1 grid and the vehicle status, writes the drive
// command). Each cycle: the goal point from the waypoint list, the follower on WM1 in the mode the
// behaviours asked for last cycle, then the behaviour table, then a DriveCommand. It stops (mode
// kStop) when it is not executing, has no waypoints, or the pose or grid is not fresh.
// See docs/bg-nodes.md. Start-up may allocate; run_cycle does not.
#pragma once

#include <array>
#include <cstdint>

#include "firmware_like/msg/map_messages.hpp"
#include "firmware_like/msg/operator_messages.hpp"
#include "firmware_like/msg/plan_messages.hpp"
#include "firmware_like/msg/pose_messages.hpp"
#include "firmware_like/msg/vehicle_messages.hpp"
#include "firmware_like/rcs/channel.hpp"
#include "firmware_like/rcs/node.hpp"
#include "firmware_like/rcs/static_vector.hpp"
#include "planning/behaviours/behaviour_table.hpp"
#include "planning/follower/follower.hpp"
#include "planning/follower/goal_point.hpp"
#include "planning/follower/side_clearance.hpp"

namespace traverse::planning::nodes {

struct FollowerNodeConfig {
  follower::FollowerConfig follower;
  behaviours::BehaviourConfig behaviours;
  // An input is fresh while its last new message arrived (on this node's clock) within these.
  rcs::Nanos pose_timeout = 300 * rcs::kNanosPerMilli;
  rcs::Nanos grid_timeout = 1000 * rcs::kNanosPerMilli;
  rcs::Nanos status_timeout = 300 * rcs::kNanosPerMilli;  // stale: no bumper/current/wheel input
  double clearance_range_m = 2.0;                         // side clearance scan range
};

// Why the node sent kStop instead of its behaviours' command.
enum class StopReason : std::uint8_t {
  kNone = 0,  // driving (or a behaviour's own stop)
  kNotExecuting = 1,
  kNoWaypoints = 2,
  kStalePose = 3,
  kStaleGrid = 4,
  kStaleStatus = 5,
  // No fresh stereo pair from either eye for longer than [perception] max_pair_age_s: WM1 holds
  // only what the eyes saw before, so the vehicle slows to a stop until pairs come again.
  kNoPerception = 6,
};
const char* to_string(StopReason reason);

// Bits of module status byte 2.
constexpr std::uint8_t kFollowerBlocked = 1u << 0;
constexpr std::uint8_t kFollowerOverridden = 1u << 1;  // the behaviour's drive, not the follower's
constexpr std::uint8_t kFollowerTurningPoint = 1u << 2;  // the goal is a major turning point

class FollowerNode : public rcs::Node {
 public:
  explicit FollowerNode(const FollowerNodeConfig& config = {});

  bool ok() const { return follower_.ok(); }

  void bind(rcs::ChannelReader<msg::WaypointList> waypoints,
            rcs::ChannelReader<msg::LocalCostGrid> grid, rcs::ChannelReader<msg::LocalPose> pose,
            rcs::ChannelReader<msg::VehicleStatus> vehicle,
            rcs::ChannelWriter<msg::DriveCommand> drive) {
    waypoints_in_ = waypoints;
    grid_in_ = grid;
    pose_in_ = pose;
    vehicle_in_ = vehicle;
    drive_out_ = drive;
  }

  // Optional: the two SP1 eyes' status (`sp1_left.status`, `sp1_right.status`); each status's
  // frame count (module bytes 0..3, pairs processed into cells) tells a fresh pair. Unbound (no
  // eyes on this vehicle): the perception rule is off.
  void bind_perception(rcs::ChannelReader<rcs::NodeStatus> left,
                       rcs::ChannelReader<rcs::NodeStatus> right) {
    eyes_in_[0] = left;
    eyes_in_[1] = right;
  }

  // Optional (the vehicle image's operator link): the operator's behaviour override.
  void bind_operator(rcs::ChannelReader<msg::OperatorState> state) { operator_in_ = state; }

  const msg::DriveCommand& last_command() const { return command_; }
  StopReason stop_reason() const { return stop_reason_; }
  const follower::FollowerResult& last_follower() const { return result_; }
  const behaviours::BehaviourOutput& last_behaviour() const { return behaviour_out_; }
  const behaviours::BehaviourStatus& behaviour_status() const { return table_.status(); }
  const follower::GoalPoint& last_goal() const { return goal_; }
  std::uint64_t waypoint_generation() const { return waypoint_generation_; }

 protected:
  rcs::NodeState on_command(const rcs::NodeCommand& command) override;
  void always(const rcs::CycleContext& context) override;
  rcs::NodeState execute(const rcs::CycleContext&) override { return rcs::NodeState::kExec; }
  void fill_module_status(std::uint8_t (&bytes)[rcs::kModuleStatusBytes]) override;

 private:
  void read_inputs(rcs::Nanos now);
  StopReason stop_check(rcs::Nanos now) const;
  void drive(rcs::Nanos now);

  FollowerNodeConfig config_;
  follower::Follower follower_;
  behaviours::BehaviourTable table_;

  rcs::ChannelReader<msg::WaypointList> waypoints_in_;
  rcs::ChannelReader<msg::LocalCostGrid> grid_in_;
  rcs::ChannelReader<msg::LocalPose> pose_in_;
  rcs::ChannelReader<msg::VehicleStatus> vehicle_in_;
  rcs::ChannelWriter<msg::DriveCommand> drive_out_;
  rcs::ChannelReader<msg::OperatorState> operator_in_;
  msg::OperatorState operator_;
  std::array<rcs::ChannelReader<rcs::NodeStatus>, 2> eyes_in_;
  std::array<std::uint32_t, 2> eye_frames_{};

  bool running_ = false;
  msg::LocalCostGrid grid_;
  msg::LocalPose pose_;
  msg::VehicleStatus vehicle_;
  msg::WaypointList list_;
  rcs::StaticVector<mapping::Point2d, msg::kWaypointCapacity> waypoints_;
  mapping::Point2d final_goal_;
  std::uint64_t waypoint_generation_ = 0;
  rcs::Nanos grid_at_ = -1;  // arrival times; -1: never
  rcs::Nanos pose_at_ = -1;
  rcs::Nanos vehicle_at_ = -1;
  // The last fresh pair of either eye, or the start of driving when later: the age of what WM1
  // knows of the ground ahead.
  rcs::Nanos pair_at_ = -1;
  bool was_running_ = false;

  follower::GoalPoint goal_;
  follower::FollowerResult result_;
  behaviours::BehaviourOutput behaviour_out_;
  StopReason stop_reason_ = StopReason::kNotExecuting;
  msg::DriveCommand command_;
  std::uint64_t sequence_ = 0;
};

}  // namespace traverse::planning::nodes
