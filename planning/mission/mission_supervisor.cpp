#include "planning/mission/mission_supervisor.hpp"

#include <cmath>

namespace traverse::planning::supervisor {

namespace {

rcs::Nanos seconds(double s) {
  return static_cast<rcs::Nanos>(std::llround(s * 1e9));
}

}  // namespace

const char* to_string(MissionState s) {
  switch (s) {
    case MissionState::kIdle:
      return "IDLE";
    case MissionState::kRunning:
      return "RUNNING";
    case MissionState::kSucceeded:
      return "SUCCEEDED";
    case MissionState::kFailedTimeout:
      return "FAILED_TIMEOUT";
    case MissionState::kFailedStuck:
      return "FAILED_STUCK";
    case MissionState::kFailedFault:
      return "FAILED_FAULT";
    case MissionState::kStopped:
      return "STOPPED";
  }
  return "?";
}

const char* to_string(ModuleId m) {
  constexpr const char* kNames[kModuleCount] = {"sp1_left", "sp1_right", "sp2",      "sp_contact",
                                                "pose",     "gps",       "wm1",      "wm2",
                                                "planner",  "waypoints", "follower", "comms"};
  const auto i = static_cast<std::size_t>(m);
  return i < kModuleCount ? kNames[i] : "?";
}

const char* to_string(CommandType c) {
  switch (c) {
    case CommandType::kStart:
      return "start";
    case CommandType::kSendGoal:
      return "send_goal";
    case CommandType::kClearMaps:
      return "clear_maps";
    case CommandType::kSaveMaps:
      return "save_maps";
    case CommandType::kStopVehicle:
      return "stop_vehicle";
    case CommandType::kUseLocalPose:
      return "use_local_pose";
    case CommandType::kUseGlobalPose:
      return "use_global_pose";
    case CommandType::kSaveWorldMap:
      return "save_world_map";
  }
  return "?";
}

bool MissionSupervisor::start(rcs::Nanos now) {
  if (state_ != MissionState::kIdle)
    return false;
  state_ = MissionState::kRunning;
  start_pending_ = true;
  started_at_ = now;
  anchor_at_ = now;
  return true;
}

bool MissionSupervisor::request_stop() {
  if (state_ != MissionState::kRunning)
    return false;
  stop_pending_ = true;
  return true;
}

bool MissionSupervisor::set_goal(double easting_m, double northing_m, int utm_zone, bool north) {
  if (is_final(state_))
    return false;
  goal_.easting_m = easting_m;
  goal_.northing_m = northing_m;
  goal_.utm_zone = utm_zone;
  goal_.north = north;
  // Progress toward the old goal says nothing about the new one.
  have_anchor_ = false;
  goal_pending_ = state_ == MissionState::kRunning;
  return true;
}

void MissionSupervisor::emit(CommandType type, rcs::Nanos now, SupervisorOutput& out) {
  // Eight slots; a cycle emits at most six (clear, start, goal, pose mode, stop, save).
  out.commands.push_back({type, next_serial_++, now});
}

void MissionSupervisor::finish(MissionState state, rcs::Nanos now, SupervisorOutput& out) {
  state_ = state;
  emit(CommandType::kStopVehicle, now, out);
  if (state == MissionState::kSucceeded)
    emit(CommandType::kSaveMaps, now, out);
  else if (state == MissionState::kStopped ||
           (config_.save_maps_on_failure && state != MissionState::kFailedFault))
    emit(CommandType::kSaveWorldMap, now, out);
}

SupervisorOutput MissionSupervisor::cycle(const SupervisorInputs& in) {
  SupervisorOutput out;
  if (state_ == MissionState::kRunning) {
    if (start_pending_) {
      start_pending_ = false;
      if (config_.clear_maps_at_start)
        emit(CommandType::kClearMaps, in.now, out);
      emit(CommandType::kStart, in.now, out);
      emit(CommandType::kSendGoal, in.now, out);
      goal_pending_ = false;
    }
    if (goal_pending_) {
      goal_pending_ = false;
      emit(CommandType::kSendGoal, in.now, out);
    }

    // Health first: a fault stops the vehicle whatever else is true.
    const rcs::Nanos stale = seconds(config_.module_stale_s);
    for (std::size_t i = 0; i < kModuleCount && fault_ == FaultReason::kNone; ++i) {
      const ModuleStatus& m = in.modules[i];
      const bool silent = in.now - m.updated_at > stale;
      if (i == static_cast<std::size_t>(ModuleId::kGps))
        continue;  // GPS is judged by its fixes below: losing it degrades, never fails
      if (m.health == Health::kFatal) {
        fault_ = FaultReason::kModuleFatal;
        fault_module_ = static_cast<ModuleId>(i);
      } else if (silent && kCriticalModules[i]) {
        fault_ = FaultReason::kModuleStale;
        fault_module_ = static_cast<ModuleId>(i);
      } else if (silent || m.health == Health::kDegraded) {
        out.degraded |= kDegradedModule;
      }
    }
    if (fault_ == FaultReason::kNone && in.has_global_pose &&
        (in.utm_zone != goal_.utm_zone || in.north != goal_.north)) {
      fault_ = FaultReason::kZoneMismatch;
    }

    const bool gps_fresh =
        in.gps_fix_at >= 0 && in.now - in.gps_fix_at <= seconds(config_.gps_stale_s);
    if (!gps_fresh && !on_local_pose_) {
      on_local_pose_ = true;
      emit(CommandType::kUseLocalPose, in.now, out);
    } else if (gps_fresh && on_local_pose_) {
      on_local_pose_ = false;
      emit(CommandType::kUseGlobalPose, in.now, out);
    }

    if (in.has_global_pose) {
      out.distance_to_goal_m = std::hypot(in.global_position.x - goal_.easting_m,
                                          in.global_position.y - goal_.northing_m);
      const bool travelled =
          config_.stuck_min_travel_m > 0.0 &&
          std::hypot(in.global_position.x - anchor_position_.x,
                     in.global_position.y - anchor_position_.y) >= config_.stuck_min_travel_m;
      if (!have_anchor_) {
        have_anchor_ = true;
        anchor_distance_ = out.distance_to_goal_m;
        anchor_position_ = in.global_position;
      } else if (out.distance_to_goal_m <= anchor_distance_ - config_.stuck_min_progress_m ||
                 travelled) {
        anchor_distance_ = out.distance_to_goal_m;
        anchor_position_ = in.global_position;
        anchor_at_ = in.now;
      }
    }

    if (stop_pending_) {
      finish(MissionState::kStopped, in.now, out);
    } else if (fault_ != FaultReason::kNone) {
      finish(MissionState::kFailedFault, in.now, out);
    } else if (in.has_global_pose && out.distance_to_goal_m <= goal_.tolerance_m) {
      finish(MissionState::kSucceeded, in.now, out);
    } else if (in.now - started_at_ >= seconds(goal_.time_limit_s)) {
      finish(MissionState::kFailedTimeout, in.now, out);
    } else if (in.now - anchor_at_ >= seconds(config_.stuck_window_s)) {
      finish(MissionState::kFailedStuck, in.now, out);
    }
  }
  out.state = state_;
  out.fault = fault_;
  out.fault_module = fault_module_;
  if (on_local_pose_)
    out.degraded |= kDegradedGps;
  if (state_ != MissionState::kIdle)
    out.elapsed_s = rcs::to_seconds(in.now - started_at_);
  return out;
}

}  // namespace traverse::planning::supervisor
