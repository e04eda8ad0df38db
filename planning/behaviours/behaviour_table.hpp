// BG1 custom behaviours from a state table (paper section 5; DESIGN.md section 7): NORMAL,
// AGGRESSIVE, HILL_CLIMB, NARROW_CORRIDOR, SLIPPING and REVERSE_FROM_BUMPER, each with entry and
// exit conditions from config/behaviours.toml, and the drive command each one asks for.
// Plain class in virtual time: the inputs carry `now`; step() is a cycle path (no allocation,
// no exceptions).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "firmware_like/msg/vehicle_messages.hpp"
#include "firmware_like/rcs/time.hpp"
#include "planning/behaviours/fixed_seed_random.hpp"
#include "planning/follower/follower.hpp"

namespace traverse::planning::behaviours {

// In priority order, lowest first: a behaviour can only be pre-empted by one further down.
enum class Behaviour : std::uint8_t {
  kNormal = 0,
  kNarrowCorridor = 1,
  kAggressive = 2,
  kHillClimb = 3,
  kSlipping = 4,
  kReverseFromBumper = 5,
};
constexpr std::size_t kBehaviourCount = 6;
const char* to_string(Behaviour b);

enum class TransitionReason : std::uint8_t {
  kStart = 0,
  kBumperHit,
  kReversedEnough,
  kReverseTimedOut,
  kSlipDetected,
  kSlipRecovered,
  kSlipSequenceDone,
  kHillDetected,
  kHillEnded,
  kNoProgress,
  kBurstDone,
  kCorridorEntered,
  kCorridorLeft,
  kOperatorOverride,  // the operator's behaviour_override (docs/security.md)
};
const char* to_string(TransitionReason r);

struct ReverseConfig {
  double speed_mps = 0.4;   // backing up
  double distance_m = 0.6;  // far enough to turn away from what was hit
  double timeout_s = 3.0;   // give up backing when the ground speed says it is not moving
  // Wedged (an obstacle behind or beside as well): the wheels still this long, the next escape
  // move is tried: straight back, back with the nose swinging away from the hit side, back with
  // it swinging the other way, turning on the spot away, then the other way. 0: straight only.
  double wedged_s = 0.8;
  double escape_turn_rad_s = 0.6;
};
inline constexpr int kEscapeMoves = 5;

struct SlipConfig {
  double mismatch_mps = 0.3;   // |mean wheel speed| - |ground speed| above this is slip...
  double min_wheel_mps = 0.2;  // ...when the wheels turn at least this fast
  double current_a = 12.0;     // or mean motor current above this while not pitched up
  double detect_s = 0.5;       // how long it must last
  double reverse_s = 1.0;      // first: back up this long
  double reverse_speed_mps = 0.4;
  int random_steps = 4;           // then this many random commands
  double step_s = 0.8;            // each held this long
  double random_speed_mps = 0.6;  // |speed| up to this, either direction
  double random_turn_rad_s = 1.0;
  double clear_s = 0.5;  // no slip for this long in the random phase: recovered
  std::uint64_t seed = 20070901;
};

struct HillConfig {
  double current_a = 8.0;        // mean motor current at least this...
  double pitch_rad = 0.15;       // ...and nose up at least this: a hill
  double exit_pitch_rad = 0.08;  // hysteresis: level below this ends the climb
  double min_speed_mps = 0.5;  // keep at least this speed, also when the follower sees an obstacle
};

struct AggressiveConfig {
  double no_progress_s = 10.0;  // no progress toward the goal for this long...
  double progress_m = 0.5;      // ("progress": the distance to goal fell by this much)
  double noisy_fraction = 0.5;  // ...while the follower rejects at least this fraction of arcs
  double burst_s = 3.0;         // each burst lasts this long
  double speed_mps = 0.8;
  double turn_gain = 1.0;  // turn rate per rad of bearing to the goal
  double max_turn_rad_s = 1.0;
};

struct CorridorConfig {
  double enter_m = 0.5;  // obstacles nearer than this on both sides...
  double exit_m = 0.8;   // ...and either side wider than this leaves
  double max_speed_mps = 0.5;
};

struct BehaviourConfig {
  ReverseConfig reverse;
  SlipConfig slip;
  HillConfig hill;
  AggressiveConfig aggressive;
  CorridorConfig corridor;
};

// One cycle's inputs; the vehicle fields as VehicleStatus carries them (set_vehicle_status).
struct BehaviourInputs {
  rcs::Nanos now = 0;
  std::uint8_t bumper_bits = 0;  // msg::kBumper* bits
  double motor_current_left_a = 0.0;
  double motor_current_right_a = 0.0;
  double wheel_speed_left_mps = 0.0;
  double wheel_speed_right_mps = 0.0;
  double pitch_rad = 0.0;           // nose up positive (from the IMU via POSE)
  double ground_speed_mps = 0.0;    // along the heading, from the pose estimate
  double distance_to_goal_m = 0.0;  // to the final goal
  double goal_bearing_rad = 0.0;    // final goal relative to the heading, left positive
  double clearance_left_m = 1e9;    // follower::side_clearance on WM1
  double clearance_right_m = 1e9;
  // This cycle's follower result (computed in the mode the previous output asked for).
  bool follower_blocked = true;
  double follower_speed_mps = 0.0;
  double follower_turn_rate_rad_s = 0.0;
  double follower_rejected_fraction = 0.0;
  // The operator's behaviour_override: -1 automatic, else the behaviour held whatever the
  // conditions say (checked against kBehaviourCount by the operator gate).
  int operator_behaviour = -1;
};

void set_vehicle_status(const msg::VehicleStatus& status, BehaviourInputs& in);
void set_follower_result(const follower::FollowerResult& result, BehaviourInputs& in);

struct BehaviourOutput {
  Behaviour behaviour = Behaviour::kNormal;
  follower::FollowerMode follower_mode = follower::FollowerMode::kNormal;  // for the next cycle
  bool overridden = false;  // true: the drive below is the behaviour's, not the follower's
  double speed_mps = 0.0;
  double turn_rate_rad_s = 0.0;
  msg::DriveMode mode = msg::DriveMode::kStop;
};

msg::DriveCommand to_drive_command(const BehaviourOutput& out, std::int64_t stamp_ns,
                                   std::uint64_t sequence);

struct BehaviourStatus {
  Behaviour current = Behaviour::kNormal;
  Behaviour previous = Behaviour::kNormal;
  std::array<std::uint32_t, kBehaviourCount> entries{};  // entries into each behaviour
  std::uint32_t transitions = 0;
  rcs::Nanos entered_at = 0;
  TransitionReason reason = TransitionReason::kStart;
};

class BehaviourTable {
 public:
  explicit BehaviourTable(const BehaviourConfig& config = {});

  BehaviourOutput step(const BehaviourInputs& in);

  const BehaviourStatus& status() const { return status_; }
  const BehaviourConfig& config() const { return config_; }

 private:
  struct Conditions {
    bool bumper = false;
    bool slip = false;
    bool hill = false;
    bool no_progress = false;
    bool corridor = false;
  };
  Conditions detect(const BehaviourInputs& in);
  bool exit_reason(const BehaviourInputs& in, TransitionReason& reason);
  bool entry(const Conditions& c, Behaviour above, Behaviour& next, TransitionReason& reason) const;
  void enter(Behaviour next, TransitionReason reason, const BehaviourInputs& in);
  BehaviourOutput drive(const BehaviourInputs& in);
  // In REVERSE_FROM_BUMPER: wheels still for wedged_s moves on to the next escape move.
  void track_wedge(const BehaviourInputs& in);

  BehaviourConfig config_;
  BehaviourStatus status_;
  FixedSeedRandom random_;
  bool started_ = false;
  rcs::Nanos last_now_ = 0;
  rcs::Nanos slip_since_ = -1;  // slip condition true since (-1: not now)
  // REVERSE_FROM_BUMPER: the escape move (kept over re-entries while wedged), the turn that
  // swings the nose away from what was hit (+1 left), since when the wheels are still, and when
  // the last reverse ended.
  int escape_move_ = 0;
  double away_turn_ = 1.0;
  rcs::Nanos wheels_still_since_ = -1;
  rcs::Nanos reverse_left_at_ = -(rcs::Nanos{1} << 62);
  rcs::Nanos clear_since_ = -1;  // in SLIPPING: no slip since
  double progress_anchor_m_ = 0.0;
  rcs::Nanos progress_anchor_at_ = 0;
  double reversed_m_ = 0.0;
  int slip_step_ = -1;  // -1: backing up; 0..: random step
  double random_speed_ = 0.0;
  double random_turn_ = 0.0;
};

}  // namespace traverse::planning::behaviours
