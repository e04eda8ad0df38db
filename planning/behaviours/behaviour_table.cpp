#include "planning/behaviours/behaviour_table.hpp"

#include <algorithm>
#include <cmath>

namespace traverse::planning::behaviours {

namespace {

rcs::Nanos seconds(double s) {
  return static_cast<rcs::Nanos>(std::llround(s * 1e9));
}

// Wheels slower than this are still: pressed against an obstacle the simulator's and a real
// base's wheels stall.
constexpr double kStillWheelMps = 0.05;

}  // namespace

const char* to_string(Behaviour b) {
  switch (b) {
    case Behaviour::kNormal:
      return "NORMAL";
    case Behaviour::kNarrowCorridor:
      return "NARROW_CORRIDOR";
    case Behaviour::kAggressive:
      return "AGGRESSIVE";
    case Behaviour::kHillClimb:
      return "HILL_CLIMB";
    case Behaviour::kSlipping:
      return "SLIPPING";
    case Behaviour::kReverseFromBumper:
      return "REVERSE_FROM_BUMPER";
  }
  return "?";
}

const char* to_string(TransitionReason r) {
  switch (r) {
    case TransitionReason::kStart:
      return "start";
    case TransitionReason::kBumperHit:
      return "bumper_hit";
    case TransitionReason::kReversedEnough:
      return "reversed_enough";
    case TransitionReason::kReverseTimedOut:
      return "reverse_timed_out";
    case TransitionReason::kSlipDetected:
      return "slip_detected";
    case TransitionReason::kSlipRecovered:
      return "slip_recovered";
    case TransitionReason::kSlipSequenceDone:
      return "slip_sequence_done";
    case TransitionReason::kHillDetected:
      return "hill_detected";
    case TransitionReason::kHillEnded:
      return "hill_ended";
    case TransitionReason::kNoProgress:
      return "no_progress";
    case TransitionReason::kBurstDone:
      return "burst_done";
    case TransitionReason::kCorridorEntered:
      return "corridor_entered";
    case TransitionReason::kCorridorLeft:
      return "corridor_left";
    case TransitionReason::kOperatorOverride:
      return "operator_override";
  }
  return "?";
}

void set_vehicle_status(const msg::VehicleStatus& status, BehaviourInputs& in) {
  in.bumper_bits = status.bumper_bits;
  in.motor_current_left_a = status.motor_current_left_a;
  in.motor_current_right_a = status.motor_current_right_a;
  in.wheel_speed_left_mps = status.wheel_speed_left_mps;
  in.wheel_speed_right_mps = status.wheel_speed_right_mps;
}

void set_follower_result(const follower::FollowerResult& result, BehaviourInputs& in) {
  in.follower_blocked = result.blocked;
  in.follower_speed_mps = result.speed_mps;
  in.follower_turn_rate_rad_s = result.turn_rate_rad_s;
  in.follower_rejected_fraction = result.rejected_fraction();
}

msg::DriveCommand to_drive_command(const BehaviourOutput& out, std::int64_t stamp_ns,
                                   std::uint64_t sequence) {
  msg::DriveCommand cmd;
  cmd.stamp_ns = stamp_ns;
  cmd.sequence = sequence;
  cmd.mode = out.mode;
  if (out.mode == msg::DriveMode::kVelocity) {
    cmd.speed_mps = out.speed_mps;
    cmd.turn_rate_rad_s = out.turn_rate_rad_s;
  }
  return cmd;
}

BehaviourTable::BehaviourTable(const BehaviourConfig& config)
    : config_(config), random_(config.slip.seed) {}

BehaviourTable::Conditions BehaviourTable::detect(const BehaviourInputs& in) {
  Conditions c;
  const double wheel = 0.5 * (in.wheel_speed_left_mps + in.wheel_speed_right_mps);
  const double current = 0.5 * (in.motor_current_left_a + in.motor_current_right_a);
  const SlipConfig& s = config_.slip;
  c.bumper = in.bumper_bits != 0;
  c.hill = current >= config_.hill.current_a && in.pitch_rad >= config_.hill.pitch_rad;
  // High current on a hill is the hill's, not a slip.
  const bool slipping_now = (std::abs(wheel) >= s.min_wheel_mps &&
                             std::abs(wheel) - std::abs(in.ground_speed_mps) > s.mismatch_mps) ||
                            (current > s.current_a && in.pitch_rad < config_.hill.pitch_rad);
  if (!slipping_now)
    slip_since_ = -1;
  else if (slip_since_ < 0)
    slip_since_ = in.now;
  c.slip = slip_since_ >= 0 && in.now - slip_since_ >= seconds(s.detect_s);
  if (status_.current == Behaviour::kSlipping) {
    if (slipping_now || std::abs(in.ground_speed_mps) < s.min_wheel_mps)
      clear_since_ = -1;
    else if (clear_since_ < 0)
      clear_since_ = in.now;
  }

  const AggressiveConfig& a = config_.aggressive;
  if (in.distance_to_goal_m < progress_anchor_m_ - a.progress_m) {
    progress_anchor_m_ = in.distance_to_goal_m;
    progress_anchor_at_ = in.now;
  }
  c.no_progress = in.now - progress_anchor_at_ >= seconds(a.no_progress_s) &&
                  in.follower_rejected_fraction >= a.noisy_fraction;
  c.corridor = in.clearance_left_m < config_.corridor.enter_m &&
               in.clearance_right_m < config_.corridor.enter_m;
  return c;
}

bool BehaviourTable::exit_reason(const BehaviourInputs& in, TransitionReason& reason) {
  const rcs::Nanos elapsed = in.now - status_.entered_at;
  switch (status_.current) {
    case Behaviour::kNormal:
      return false;
    case Behaviour::kReverseFromBumper:
      if (reversed_m_ >= config_.reverse.distance_m - 1e-9) {
        reason = TransitionReason::kReversedEnough;
        return true;
      }
      if (elapsed >= seconds(config_.reverse.timeout_s)) {
        reason = TransitionReason::kReverseTimedOut;
        return true;
      }
      return false;
    case Behaviour::kSlipping: {
      const SlipConfig& s = config_.slip;
      // Moving without slip, whether backing up did it or a random command.
      if (clear_since_ >= 0 && in.now - clear_since_ >= seconds(s.clear_s)) {
        reason = TransitionReason::kSlipRecovered;
        return true;
      }
      const rcs::Nanos reverse = seconds(s.reverse_s);
      if (elapsed < reverse)
        return false;
      const rcs::Nanos step = std::max<rcs::Nanos>(1, seconds(s.step_s));
      const rcs::Nanos index = (elapsed - reverse) / step;
      if (index >= s.random_steps) {
        reason = TransitionReason::kSlipSequenceDone;
        return true;
      }
      if (index != slip_step_) {  // next random command
        slip_step_ = static_cast<int>(index);
        random_speed_ = random_.symmetric() * s.random_speed_mps;
        random_turn_ = random_.symmetric() * s.random_turn_rad_s;
      }
      return false;
    }
    case Behaviour::kHillClimb:
      if (in.pitch_rad < config_.hill.exit_pitch_rad) {
        reason = TransitionReason::kHillEnded;
        return true;
      }
      return false;
    case Behaviour::kAggressive:
      if (elapsed >= seconds(config_.aggressive.burst_s)) {
        reason = TransitionReason::kBurstDone;
        return true;
      }
      return false;
    case Behaviour::kNarrowCorridor:
      if (in.clearance_left_m > config_.corridor.exit_m ||
          in.clearance_right_m > config_.corridor.exit_m) {
        reason = TransitionReason::kCorridorLeft;
        return true;
      }
      return false;
  }
  return false;
}

// The highest-priority behaviour above `above` whose entry condition holds.
bool BehaviourTable::entry(const Conditions& c, Behaviour above, Behaviour& next,
                           TransitionReason& reason) const {
  struct Candidate {
    Behaviour behaviour;
    bool holds;
    TransitionReason reason;
  };
  const Candidate candidates[] = {
      {Behaviour::kReverseFromBumper, c.bumper, TransitionReason::kBumperHit},
      {Behaviour::kSlipping, c.slip, TransitionReason::kSlipDetected},
      {Behaviour::kHillClimb, c.hill, TransitionReason::kHillDetected},
      {Behaviour::kAggressive, c.no_progress, TransitionReason::kNoProgress},
      {Behaviour::kNarrowCorridor, c.corridor, TransitionReason::kCorridorEntered},
  };
  for (const Candidate& k : candidates) {
    if (static_cast<int>(k.behaviour) <= static_cast<int>(above))
      return false;
    if (k.holds) {
      next = k.behaviour;
      reason = k.reason;
      return true;
    }
  }
  return false;
}

void BehaviourTable::enter(Behaviour next, TransitionReason reason, const BehaviourInputs& in) {
  status_.previous = status_.current;
  status_.current = next;
  status_.entered_at = in.now;
  status_.reason = reason;
  ++status_.transitions;
  ++status_.entries[static_cast<std::size_t>(next)];
  if (status_.previous == Behaviour::kReverseFromBumper) {
    // Wedged (timed out), the next hit goes on with the next escape move; free, or hit again
    // only much later, it starts from straight back.
    escape_move_ = reason == TransitionReason::kReverseTimedOut && config_.reverse.wedged_s > 0.0
                       ? (escape_move_ + 1) % kEscapeMoves
                       : 0;
    reverse_left_at_ = in.now;
  }
  if (next == Behaviour::kReverseFromBumper) {
    if (in.now - reverse_left_at_ > seconds(config_.reverse.timeout_s))
      escape_move_ = 0;
    // Nose away from the hit: right after a left hit, left after a right one; a front hit
    // turns towards the goal.
    if ((in.bumper_bits & msg::kBumperLeft) != 0)
      away_turn_ = -1.0;
    else if ((in.bumper_bits & msg::kBumperRight) != 0)
      away_turn_ = 1.0;
    else
      away_turn_ = in.goal_bearing_rad < 0.0 ? -1.0 : 1.0;
    wheels_still_since_ = -1;
  }
  reversed_m_ = 0.0;
  slip_step_ = -1;
  clear_since_ = -1;
  // Leaving a recovery starts the detectors afresh, so that a condition that was only being
  // handled does not re-enter at once.
  if (status_.previous == Behaviour::kSlipping)
    slip_since_ = -1;
  if (status_.previous == Behaviour::kAggressive || next == Behaviour::kAggressive) {
    progress_anchor_m_ = in.distance_to_goal_m;
    progress_anchor_at_ = in.now;
  }
}

BehaviourOutput BehaviourTable::step(const BehaviourInputs& in) {
  if (!started_) {
    started_ = true;
    last_now_ = in.now;
    status_.entered_at = in.now;
    progress_anchor_m_ = in.distance_to_goal_m;
    progress_anchor_at_ = in.now;
  }
  const double dt = rcs::to_seconds(std::max<rcs::Nanos>(0, in.now - last_now_));
  last_now_ = in.now;
  if (status_.current == Behaviour::kReverseFromBumper) {
    reversed_m_ += std::abs(in.ground_speed_mps) * dt;
    track_wedge(in);
  }

  if (in.operator_behaviour >= 0 && in.operator_behaviour < static_cast<int>(kBehaviourCount)) {
    // The operator's choice holds until released: no condition moves the table meanwhile.
    const auto forced = static_cast<Behaviour>(in.operator_behaviour);
    if (status_.current != forced)
      enter(forced, TransitionReason::kOperatorOverride, in);
    return drive(in);
  }
  const Conditions c = detect(in);
  TransitionReason reason = TransitionReason::kStart;
  Behaviour next = status_.current;
  if (exit_reason(in, reason)) {
    // The same cycle: anything else that holds now, except coming straight back.
    Behaviour other = Behaviour::kNormal;
    TransitionReason why = reason;
    Conditions rest = c;
    if (status_.current == Behaviour::kReverseFromBumper)
      rest.bumper = false;
    if (status_.current == Behaviour::kSlipping)
      rest.slip = false;
    if (status_.current == Behaviour::kAggressive)
      rest.no_progress = false;
    if (entry(rest, Behaviour::kNormal, other, why)) {
      next = other;
      reason = why;
    } else {
      next = Behaviour::kNormal;
    }
    enter(next, reason, in);
  } else if (entry(c, status_.current, next, reason)) {
    enter(next, reason, in);
  }
  return drive(in);
}

void BehaviourTable::track_wedge(const BehaviourInputs& in) {
  const double wedged_s = config_.reverse.wedged_s;
  const bool still = std::abs(in.wheel_speed_left_mps) < kStillWheelMps &&
                     std::abs(in.wheel_speed_right_mps) < kStillWheelMps;
  if (wedged_s <= 0.0 || !still) {
    wheels_still_since_ = -1;
  } else if (wheels_still_since_ < 0) {
    wheels_still_since_ = in.now;
  } else if (in.now - wheels_still_since_ >= seconds(wedged_s)) {
    escape_move_ = (escape_move_ + 1) % kEscapeMoves;
    wheels_still_since_ = in.now;
  }
}

BehaviourOutput BehaviourTable::drive(const BehaviourInputs& in) {
  BehaviourOutput out;
  out.behaviour = status_.current;
  auto follow = [&](double cap) {
    out.overridden = false;
    if (in.follower_blocked) {
      out.mode = msg::DriveMode::kStop;
      return;
    }
    out.mode = msg::DriveMode::kVelocity;
    const double speed = std::min(in.follower_speed_mps, cap);
    // Slowing down keeps the curvature.
    out.speed_mps = speed;
    out.turn_rate_rad_s = in.follower_speed_mps > 0.0
                              ? in.follower_turn_rate_rad_s * speed / in.follower_speed_mps
                              : in.follower_turn_rate_rad_s;
  };
  auto command = [&](double speed, double turn) {
    out.overridden = true;
    out.mode = msg::DriveMode::kVelocity;
    out.speed_mps = speed;
    out.turn_rate_rad_s = turn;
  };
  switch (status_.current) {
    case Behaviour::kNormal:
      follow(1e9);
      break;
    case Behaviour::kNarrowCorridor:
      out.follower_mode = follower::FollowerMode::kCorridor;
      follow(config_.corridor.max_speed_mps);
      break;
    case Behaviour::kAggressive: {
      const AggressiveConfig& a = config_.aggressive;
      const double bearing = std::remainder(in.goal_bearing_rad, 2.0 * M_PI);
      // Straight at the goal; turning on the spot when it is behind.
      command(a.speed_mps * std::max(0.0, std::cos(bearing)),
              std::clamp(a.turn_gain * bearing, -a.max_turn_rad_s, a.max_turn_rad_s));
      break;
    }
    case Behaviour::kHillClimb:
      // Never stop on the hill: the slope itself reads as an obstacle.
      if (in.follower_blocked || in.follower_speed_mps < config_.hill.min_speed_mps) {
        command(config_.hill.min_speed_mps,
                in.follower_blocked ? 0.0 : in.follower_turn_rate_rad_s);
      } else {
        follow(1e9);
      }
      break;
    case Behaviour::kSlipping:
      if (slip_step_ < 0)
        command(-config_.slip.reverse_speed_mps, 0.0);
      else
        command(random_speed_, random_turn_);
      break;
    case Behaviour::kReverseFromBumper: {
      // The escape moves of ReverseConfig, in order.
      const double back = -config_.reverse.speed_mps;
      const double away = away_turn_ * config_.reverse.escape_turn_rad_s;
      const double moves[kEscapeMoves][2] = {
          {back, 0.0}, {back, away}, {back, -away}, {0.0, away}, {0.0, -away}};
      command(moves[escape_move_][0], moves[escape_move_][1]);
      break;
    }
  }
  return out;
}

}  // namespace traverse::planning::behaviours
