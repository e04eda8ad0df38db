// BG2 supervisor logic (paper section 5: "responsible for starting and shutting down the system
// ... sends commands to the SP and WM modules telling them when to save and clear their maps";
// DESIGN.md sections 1 and 5): the mission state machine IDLE -> RUNNING -> SUCCEEDED /
// FAILED_TIMEOUT / FAILED_STUCK / FAILED_FAULT, module health watching (fatal: stop; stale GPS:
// degrade to local pose), and the commands to send, as values. A node sends them later.
// cycle() is a cycle path: fixed-size output, no allocation, no exceptions.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "firmware_like/rcs/static_vector.hpp"
#include "firmware_like/rcs/time.hpp"
#include "mapping/pose_estimation/frame_transform.hpp"
#include "planning/mission/goal_file.hpp"

namespace traverse::planning::supervisor {

enum class MissionState : std::uint8_t {
  kIdle = 0,
  kRunning = 1,
  kSucceeded = 2,
  kFailedTimeout = 3,
  kFailedStuck = 4,
  kFailedFault = 5,
  kStopped = 6,  // the operator stopped the mission (the vehicle image's stop command, a signal)
};
const char* to_string(MissionState s);
constexpr bool is_final(MissionState s) {
  return s != MissionState::kIdle && s != MissionState::kRunning;
}

// The modules whose status the supervisor watches (DESIGN.md section 1).
enum class ModuleId : std::uint8_t {
  kSp1Left = 0,
  kSp1Right,
  kSp2,
  kSpContact,
  kPose,
  kGps,
  kWm1,
  kWm2,
  kPlanner,
  kWaypoints,
  kFollower,
  kComms,
};
constexpr std::size_t kModuleCount = 12;
const char* to_string(ModuleId m);

// Without these the vehicle cannot drive safely: a fatal or silent one fails the mission.
// The others degrade it (no stereo: colour and model classification only; DESIGN.md section 5).
constexpr std::array<bool, kModuleCount> kCriticalModules = {
    false, false, false, false, true, false, true, false, false, true, true, true};

enum class Health : std::uint8_t { kOk = 0, kDegraded = 1, kFatal = 2 };

struct ModuleStatus {
  Health health = Health::kOk;
  rcs::Nanos updated_at = 0;  // last status message; a module silent for too long is stale
};

enum class CommandType : std::uint8_t {
  kStart = 0,          // all modules: begin executing
  kSendGoal = 1,       // waypoint generator: the final goal
  kClearMaps = 2,      // WM1, WM2, SP2: forget learned maps (only when configured at start)
  kSaveMaps = 3,       // WM2 map and BG2 route: save for the next run
  kStopVehicle = 4,    // BG1 and BG0: stop driving
  kUseLocalPose = 5,   // waypoint generator: GPS is stale, hold the last transform
  kUseGlobalPose = 6,  // GPS is back
  kSaveWorldMap = 7,   // WM2 map only: what a failed run saw is worth keeping, the way it
                       // drove (to where it got stuck, or out of time) is no route to follow
};
const char* to_string(CommandType c);

struct SupervisorCommand {
  CommandType type = CommandType::kStart;
  std::uint32_t serial = 0;  // RCS command serial, increasing (DESIGN.md section 1)
  rcs::Nanos stamp = 0;
};

struct SupervisorConfig {
  double stuck_window_s = 60.0;       // no progress over this long is stuck...
  double stuck_min_progress_m = 2.0;  // ...progress meaning the distance to goal fell this much
  // ...or (when > 0) the vehicle moved this far from where the window began: backing out of a
  // cul-de-sac takes the vehicle away from the goal for a while, and that is not being stuck.
  double stuck_min_travel_m = 0.0;
  double gps_stale_s = 2.0;           // no GPS fix for longer: degrade to local pose
  double module_stale_s = 2.0;        // no module status for longer: stale
  bool clear_maps_at_start = false;   // false: start from the remembered maps
  bool save_maps_on_failure = false;  // true: a failed run's WM2 map is saved too (not its route)
};

struct SupervisorInputs {
  rcs::Nanos now = 0;
  std::array<ModuleStatus, kModuleCount> modules{};
  bool has_global_pose = false;      // POSE's global estimate (UTM), also while GPS is stale
  mapping::Point2d global_position;  // easting, northing
  int utm_zone = 0;
  bool north = true;
  rcs::Nanos gps_fix_at = -1;  // last GPS fix; -1: none yet
};

// Bits of SupervisorOutput::degraded.
constexpr std::uint32_t kDegradedGps = 1u << 0;     // on local pose
constexpr std::uint32_t kDegradedModule = 1u << 1;  // a non-critical module degraded or stale

enum class FaultReason : std::uint8_t {
  kNone = 0,
  kModuleFatal = 1,   // `fault_module` reported fatal
  kModuleStale = 2,   // a critical module went silent
  kZoneMismatch = 3,  // the vehicle is not in the goal's UTM zone and hemisphere
};

struct SupervisorOutput {
  MissionState state = MissionState::kIdle;
  rcs::StaticVector<SupervisorCommand, 8> commands;  // new this cycle, in sending order
  std::uint32_t degraded = 0;
  FaultReason fault = FaultReason::kNone;
  ModuleId fault_module = ModuleId::kSp1Left;  // valid when fault is module related
  double distance_to_goal_m = -1.0;            // -1 before the first global pose
  double elapsed_s = 0.0;
};

class MissionSupervisor {
 public:
  MissionSupervisor(const MissionGoal& goal, const SupervisorConfig& config = {})
      : goal_(goal), config_(config) {}

  // IDLE -> RUNNING; the start commands come out of the next cycle(). False when not IDLE.
  bool start(rcs::Nanos now);
  // RUNNING -> STOPPED at the next cycle(): the vehicle is stopped and the world map saved (as
  // after a failed run; the way so far is no route to keep). False when not RUNNING.
  bool request_stop();
  // A new goal from the operator (paper section 6): replaces the goal's position (tolerance and
  // time limit stay); while RUNNING the next cycle() sends it to the waypoint generator and the
  // stuck check starts over. False (nothing changed) once the mission has ended.
  bool set_goal(double easting_m, double northing_m, int utm_zone, bool north);
  SupervisorOutput cycle(const SupervisorInputs& in);

  MissionState state() const { return state_; }
  const MissionGoal& goal() const { return goal_; }

 private:
  void emit(CommandType type, rcs::Nanos now, SupervisorOutput& out);
  void finish(MissionState state, rcs::Nanos now, SupervisorOutput& out);

  MissionGoal goal_;
  SupervisorConfig config_;
  MissionState state_ = MissionState::kIdle;
  bool start_pending_ = false;
  bool stop_pending_ = false;
  bool goal_pending_ = false;  // set_goal while running: sent at the next cycle
  rcs::Nanos started_at_ = 0;
  std::uint32_t next_serial_ = 1;
  bool on_local_pose_ = false;
  bool have_anchor_ = false;
  double anchor_distance_ = 0.0;
  mapping::Point2d anchor_position_;
  rcs::Nanos anchor_at_ = 0;
  FaultReason fault_ = FaultReason::kNone;
  ModuleId fault_module_ = ModuleId::kSp1Left;
};

}  // namespace traverse::planning::supervisor
