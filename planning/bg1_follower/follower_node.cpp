#include "planning/bg1_follower/follower_node.hpp"

#include <cmath>
#include <cstring>
#include <span>

#include "firmware_like/msg/module_status_layouts.hpp"

namespace traverse::planning::nodes {

const char* to_string(StopReason reason) {
  switch (reason) {
    case StopReason::kNone:
      return "none";
    case StopReason::kNotExecuting:
      return "not executing";
    case StopReason::kNoWaypoints:
      return "no waypoints";
    case StopReason::kStalePose:
      return "stale pose";
    case StopReason::kStaleGrid:
      return "stale grid";
    case StopReason::kStaleStatus:
      return "stale vehicle status";
    case StopReason::kNoPerception:
      return "no fresh stereo pair";
  }
  return "?";
}

FollowerNode::FollowerNode(const FollowerNodeConfig& config)
    : Node("follower"), config_(config), follower_(config.follower), table_(config.behaviours) {
  grid_.cell_size_m = 0.2;
}

rcs::NodeState FollowerNode::on_command(const rcs::NodeCommand& command) {
  switch (command.verb) {
    case rcs::CommandVerb::kStart:
      running_ = true;
      return rcs::NodeState::kExec;
    case rcs::CommandVerb::kStop:  // the supervisor's stop_vehicle
      running_ = false;
      return rcs::NodeState::kDone;
    case rcs::CommandVerb::kInit:
      return rcs::NodeState::kDone;
    default:
      return rcs::NodeState::kError;
  }
}

void FollowerNode::read_inputs(rcs::Nanos now) {
  operator_in_.read(operator_);  // latest value; unbound: stays automatic
  if (grid_in_.read(grid_).is_new())
    grid_at_ = now;
  msg::LocalPose pose;
  if (pose_in_.read(pose).is_new() && pose.valid != 0) {
    pose_ = pose;
    pose_at_ = now;
  }
  if (vehicle_in_.read(vehicle_).is_new())
    vehicle_at_ = now;
  // A pair counts from when the follower starts driving: an idle vehicle's eyes do not process.
  if (running_ && !was_running_)
    pair_at_ = now;
  was_running_ = running_;
  for (std::size_t eye = 0; eye < eyes_in_.size(); ++eye) {
    rcs::NodeStatus status;
    if (!eyes_in_[eye].valid() || !eyes_in_[eye].read(status).is_new())
      continue;
    const std::uint32_t frames = msg::status_u32(status.module, msg::sp1_status::kFrames);
    if (frames != eye_frames_[eye])
      pair_at_ = now;
    eye_frames_[eye] = frames;
  }
  if (waypoints_in_.read(list_).is_new()) {
    waypoint_generation_ = list_.generation;
    waypoints_.clear();
    const std::size_t n =
        list_.count < msg::kWaypointCapacity ? list_.count : msg::kWaypointCapacity;
    for (std::size_t i = 0; i < n; ++i)
      waypoints_.push_back({list_.points[i].x_m, list_.points[i].y_m});
    final_goal_ = {list_.goal_x_m, list_.goal_y_m};
  }
}

StopReason FollowerNode::stop_check(rcs::Nanos now) const {
  if (!running_)
    return StopReason::kNotExecuting;
  if (waypoints_.empty())
    return StopReason::kNoWaypoints;
  if (pose_at_ < 0 || now - pose_at_ > config_.pose_timeout)
    return StopReason::kStalePose;
  if (grid_at_ < 0 || now - grid_at_ > config_.grid_timeout)
    return StopReason::kStaleGrid;
  if (vehicle_in_.valid() && (vehicle_at_ < 0 || now - vehicle_at_ > config_.status_timeout))
    return StopReason::kStaleStatus;
  const double max_age_s = config_.follower.perception.max_pair_age_s;
  if ((eyes_in_[0].valid() || eyes_in_[1].valid()) && max_age_s > 0.0 &&
      rcs::to_seconds(now - pair_at_) > max_age_s)
    return StopReason::kNoPerception;
  return StopReason::kNone;
}

void FollowerNode::drive(rcs::Nanos now) {
  const mapping::CostGridView view{grid_.cells,       msg::kLocalGridSize, msg::kLocalGridSize,
                                   grid_.cell_size_m, grid_.origin_x_m,    grid_.origin_y_m};
  const mapping::Pose2d vehicle{pose_.x_m, pose_.y_m, pose_.yaw_rad};
  goal_ =
      follower::select_goal(std::span<const mapping::Point2d>(waypoints_.data(), waypoints_.size()),
                            {vehicle.x, vehicle.y}, config_.follower.goal);
  if (goal_.valid)
    result_ = follower_.select(view, vehicle, goal_.point, behaviour_out_.follower_mode);
  else
    result_ = follower::FollowerResult{};

  behaviours::BehaviourInputs in;
  in.now = now;
  behaviours::set_vehicle_status(vehicle_, in);
  in.pitch_rad = pose_.pitch_rad;
  in.ground_speed_mps = pose_.speed_mps;
  const double dx = final_goal_.x - vehicle.x, dy = final_goal_.y - vehicle.y;
  in.distance_to_goal_m = std::hypot(dx, dy);
  in.goal_bearing_rad = std::remainder(std::atan2(dy, dx) - vehicle.yaw, 2.0 * M_PI);
  const follower::SideClearance side =
      follower::side_clearance(view, vehicle, config_.follower.vehicle,
                               config_.follower.scoring.clearance_cost, config_.clearance_range_m);
  in.clearance_left_m = side.left_m;
  in.clearance_right_m = side.right_m;
  behaviours::set_follower_result(result_, in);
  in.operator_behaviour = operator_.behaviour_override;
  behaviour_out_ = table_.step(in);
}

void FollowerNode::always(const rcs::CycleContext& context) {
  const rcs::Nanos now = context.now;
  read_inputs(now);
  stop_reason_ = stop_check(now);
  // The table keeps its clocks while the inputs are merely missing; only a stopped node rests it.
  if (stop_reason_ == StopReason::kNone)
    drive(now);
  if (stop_reason_ == StopReason::kNone) {
    command_ = behaviours::to_drive_command(behaviour_out_, now, ++sequence_);
  } else {
    command_ = msg::DriveCommand{};
    command_.stamp_ns = now;
    command_.sequence = ++sequence_;
    command_.mode = msg::DriveMode::kStop;
  }
  drive_out_.write(command_);
}

void FollowerNode::fill_module_status(std::uint8_t (&bytes)[rcs::kModuleStatusBytes]) {
  // Layout: behaviour, follower mode, flags (kFollower* bits), stop reason, transition reason,
  // then little-endian as in memory: trajectory index (i16 at 6), transitions (u32 at 8),
  // waypoint generation (u64 at 16), speed and turn rate sent (f32 at 24 and 28).
  std::memset(bytes, 0, sizeof bytes);
  const behaviours::BehaviourStatus& s = table_.status();
  bytes[0] = static_cast<std::uint8_t>(s.current);
  bytes[1] = static_cast<std::uint8_t>(behaviour_out_.follower_mode);
  bytes[2] = static_cast<std::uint8_t>((result_.blocked ? kFollowerBlocked : 0) |
                                       (behaviour_out_.overridden ? kFollowerOverridden : 0) |
                                       (goal_.turning_point ? kFollowerTurningPoint : 0));
  bytes[3] = static_cast<std::uint8_t>(stop_reason_);
  bytes[4] = static_cast<std::uint8_t>(s.reason);
  const auto trajectory = static_cast<std::int16_t>(result_.trajectory);
  std::memcpy(bytes + 6, &trajectory, sizeof trajectory);
  std::memcpy(bytes + 8, &s.transitions, sizeof s.transitions);
  std::memcpy(bytes + 16, &waypoint_generation_, sizeof waypoint_generation_);
  const float drive[2] = {static_cast<float>(command_.speed_mps),
                          static_cast<float>(command_.turn_rate_rad_s)};
  std::memcpy(bytes + 24, drive, sizeof drive);
}

}  // namespace traverse::planning::nodes
