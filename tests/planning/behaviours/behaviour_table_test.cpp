// The behaviour table in lockstep at 10 Hz, driven by mock vehicle status sequences: each
// behaviour's entry and exit at exact times, the drive each asks for, priorities when two
// conditions hold, the transition record, and no allocations per step.
#include "planning/behaviours/behaviour_table.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/support/alloc_guard.hpp"

namespace traverse::planning::behaviours {
namespace {

constexpr rcs::Nanos kStep = 100 * rcs::kNanosPerMilli;
constexpr rcs::Nanos ms(std::int64_t v) {
  return v * rcs::kNanosPerMilli;
}

// A mock vehicle: by default it drives at the commanded speed with matching wheels, toward a
// goal 100 m away, on open ground; tests change fields per step.
class Lockstep : public ::testing::Test {
 protected:
  Lockstep() {
    in_.wheel_speed_left_mps = in_.wheel_speed_right_mps = 1.0;
    in_.ground_speed_mps = 1.0;
    in_.motor_current_left_a = in_.motor_current_right_a = 3.0;
    in_.distance_to_goal_m = 100.0;
    in_.clearance_left_m = in_.clearance_right_m = 5.0;
    in_.follower_blocked = false;
    in_.follower_speed_mps = 1.0;
    in_.follower_turn_rate_rad_s = 0.2;
  }
  BehaviourOutput tick() {
    in_.now = now_;
    out_ = table_.step(in_);
    now_ += kStep;
    if (progressing_)
      in_.distance_to_goal_m -= 0.1;
    return out_;
  }
  // Steps until `now_` reaches t (exclusive); returns the time of the first step whose behaviour
  // differs from `from`, or -1.
  rcs::Nanos run_until(rcs::Nanos t, Behaviour from) {
    rcs::Nanos changed = -1;
    while (now_ < t) {
      const rcs::Nanos at = now_;
      if (tick().behaviour != from && changed < 0)
        changed = at;
    }
    return changed;
  }
  void set_currents(double a) { in_.motor_current_left_a = in_.motor_current_right_a = a; }
  void set_wheels(double v) { in_.wheel_speed_left_mps = in_.wheel_speed_right_mps = v; }

  BehaviourTable table_;
  BehaviourInputs in_;
  BehaviourOutput out_;
  rcs::Nanos now_ = 0;
  bool progressing_ = true;
};

TEST_F(Lockstep, NormalFollowsTheFollower) {
  const BehaviourOutput out = tick();
  EXPECT_EQ(out.behaviour, Behaviour::kNormal);
  EXPECT_FALSE(out.overridden);
  EXPECT_EQ(out.mode, msg::DriveMode::kVelocity);
  EXPECT_DOUBLE_EQ(out.speed_mps, 1.0);
  EXPECT_DOUBLE_EQ(out.turn_rate_rad_s, 0.2);
  EXPECT_EQ(out.follower_mode, follower::FollowerMode::kNormal);
  EXPECT_EQ(table_.status().transitions, 0u);
  EXPECT_EQ(table_.status().reason, TransitionReason::kStart);
  in_.follower_blocked = true;  // the follower found no way: a planned stop
  const msg::DriveCommand cmd = to_drive_command(tick(), 7, 8);
  EXPECT_EQ(cmd.mode, msg::DriveMode::kStop);
  EXPECT_DOUBLE_EQ(cmd.speed_mps, 0.0);
  EXPECT_EQ(cmd.stamp_ns, 7);
}

// The operator's behaviour_override (docs/security.md): the behaviour is held whatever the
// conditions say, until released (-1); then the table decides again.
TEST_F(Lockstep, OperatorOverrideHoldsABehaviourUntilReleased) {
  tick();
  in_.operator_behaviour = static_cast<int>(Behaviour::kHillClimb);
  BehaviourOutput out = tick();
  EXPECT_EQ(out.behaviour, Behaviour::kHillClimb);
  EXPECT_EQ(table_.status().reason, TransitionReason::kOperatorOverride);
  // A bumper hit would enter the reverse behaviour: not while overridden.
  in_.bumper_bits = msg::kBumperFront;
  EXPECT_EQ(run_until(ms(2000), Behaviour::kHillClimb), -1);
  EXPECT_EQ(table_.status().transitions, 1u);
  in_.bumper_bits = 0;
  in_.operator_behaviour = -1;
  out = tick();
  EXPECT_EQ(out.behaviour, Behaviour::kNormal);  // the hill is not there: back to normal
  EXPECT_STREQ(to_string(TransitionReason::kOperatorOverride), "operator_override");
}

TEST_F(Lockstep, ReverseFromBumperBacksUpTheSetDistance) {
  EXPECT_EQ(run_until(ms(1000), Behaviour::kNormal), -1);
  in_.bumper_bits = msg::kBumperFront;
  BehaviourOutput out = tick();  // t = 1.0 s
  EXPECT_EQ(out.behaviour, Behaviour::kReverseFromBumper);
  EXPECT_TRUE(out.overridden);
  EXPECT_DOUBLE_EQ(out.speed_mps, -0.4);
  EXPECT_DOUBLE_EQ(out.turn_rate_rad_s, 0.0);
  EXPECT_EQ(table_.status().entered_at, ms(1000));
  EXPECT_EQ(table_.status().reason, TransitionReason::kBumperHit);
  in_.bumper_bits = 0;
  set_wheels(-0.4);
  in_.ground_speed_mps = -0.4;  // backing as commanded: 0.04 m per step, 0.6 m after 1.5 s
  EXPECT_EQ(run_until(ms(3000), Behaviour::kReverseFromBumper), ms(2500));
  EXPECT_EQ(table_.status().current, Behaviour::kNormal);
  EXPECT_EQ(table_.status().previous, Behaviour::kReverseFromBumper);
  EXPECT_EQ(table_.status().reason, TransitionReason::kReversedEnough);
  EXPECT_EQ(table_.status().entered_at, ms(2500));
  EXPECT_EQ(table_.status().entries[static_cast<std::size_t>(Behaviour::kReverseFromBumper)], 1u);
  EXPECT_EQ(table_.status().transitions, 2u);
}

TEST_F(Lockstep, ReverseGivesUpWhenNotMoving) {
  in_.bumper_bits = msg::kBumperLeft;
  tick();  // t = 0
  in_.bumper_bits = 0;
  set_wheels(0.0);
  in_.ground_speed_mps = 0.0;  // wedged
  EXPECT_EQ(run_until(ms(5000), Behaviour::kReverseFromBumper), ms(3000));
  EXPECT_EQ(table_.status().reason, TransitionReason::kReverseTimedOut);
}

TEST_F(Lockstep, WedgedTheReverseTriesTheEscapeMovesInTurn) {
  // Hit on the left, then every move leaves the wheels still (an obstacle behind and beside):
  // each move lasts wedged_s (0.8 s) of still wheels, in the order of ReverseConfig.
  in_.bumper_bits = msg::kBumperLeft;
  BehaviourOutput out = tick();  // t = 0: straight back
  EXPECT_DOUBLE_EQ(out.speed_mps, -0.4);
  EXPECT_DOUBLE_EQ(out.turn_rate_rad_s, 0.0);
  set_wheels(0.0);
  in_.ground_speed_mps = 0.0;
  // Still from t = 0.1 s: the second move from 0.9 s (back, nose right: away from the left hit),
  // the third from 1.7 s (nose left), the fourth, on the spot, from 2.5 s.
  const struct {
    rcs::Nanos at;
    double speed;
    double turn;
  } expected[] = {{ms(800), -0.4, 0.0},
                  {ms(900), -0.4, -0.6},
                  {ms(1600), -0.4, -0.6},
                  {ms(1700), -0.4, 0.6},
                  {ms(2500), 0.0, -0.6}};
  for (const auto& e : expected) {
    run_until(e.at, Behaviour::kReverseFromBumper);
    out = tick();
    EXPECT_EQ(out.behaviour, Behaviour::kReverseFromBumper) << e.at;
    EXPECT_DOUBLE_EQ(out.speed_mps, e.speed) << e.at;
    EXPECT_DOUBLE_EQ(out.turn_rate_rad_s, e.turn) << e.at;
  }
  // Timed out at 3 s with the bumper still pressed: back the next cycle, going on with the
  // last move (on the spot, nose left), not from straight back.
  EXPECT_EQ(run_until(ms(3100), Behaviour::kReverseFromBumper), ms(3000));
  EXPECT_EQ(table_.status().reason, TransitionReason::kReverseTimedOut);
  out = tick();  // t = 3.1 s
  EXPECT_EQ(out.behaviour, Behaviour::kReverseFromBumper);
  EXPECT_DOUBLE_EQ(out.speed_mps, 0.0);
  EXPECT_DOUBLE_EQ(out.turn_rate_rad_s, 0.6);

  // The spin frees it: the wheels turn (no move change), it times out having turned, not
  // backed; a hit on the right much later starts again from straight back.
  in_.bumper_bits = 0;
  in_.wheel_speed_left_mps = -0.3;
  in_.wheel_speed_right_mps = 0.3;
  EXPECT_EQ(run_until(ms(6200), Behaviour::kReverseFromBumper), ms(6100));
  EXPECT_EQ(table_.status().reason, TransitionReason::kReverseTimedOut);
  set_wheels(1.0);
  in_.ground_speed_mps = 1.0;
  run_until(ms(12000), Behaviour::kNormal);
  in_.bumper_bits = msg::kBumperRight;
  out = tick();
  EXPECT_EQ(out.behaviour, Behaviour::kReverseFromBumper);
  EXPECT_DOUBLE_EQ(out.speed_mps, -0.4);
  EXPECT_DOUBLE_EQ(out.turn_rate_rad_s, 0.0);
  in_.bumper_bits = 0;
  set_wheels(0.0);
  in_.ground_speed_mps = 0.0;
  run_until(ms(12000) + ms(900), Behaviour::kReverseFromBumper);
  out = tick();
  EXPECT_DOUBLE_EQ(out.turn_rate_rad_s, 0.6);  // nose left, away from the right hit
}

TEST_F(Lockstep, WithoutWedgeDetectionTheReverseIsStraight) {
  BehaviourConfig config;
  config.reverse.wedged_s = 0.0;
  table_ = BehaviourTable(config);
  in_.bumper_bits = msg::kBumperLeft;
  tick();
  set_wheels(0.0);
  in_.ground_speed_mps = 0.0;
  for (int i = 0; i < 60; ++i) {  // 6 s: two timeouts and re-entries
    const BehaviourOutput out = tick();
    if (out.behaviour == Behaviour::kReverseFromBumper) {
      EXPECT_DOUBLE_EQ(out.speed_mps, -0.4);
      EXPECT_DOUBLE_EQ(out.turn_rate_rad_s, 0.0);
    }
  }
}

TEST_F(Lockstep, SlippingBacksUpThenARandomSeries) {
  run_until(ms(2000), Behaviour::kNormal);
  in_.ground_speed_mps = 0.0;  // wheels turn at 1 m/s, the vehicle does not move
  // Slip from 2.0 s, detected after 0.5 s.
  EXPECT_EQ(run_until(ms(2600), Behaviour::kNormal), ms(2500));
  EXPECT_EQ(table_.status().reason, TransitionReason::kSlipDetected);
  EXPECT_DOUBLE_EQ(out_.speed_mps, -0.4);
  // Backing up until 3.5 s (the wheels still turn, the vehicle still stuck), then four random
  // commands of 0.8 s each from the fixed-seed series, then done at 6.7 s.
  set_wheels(-0.4);
  run_until(ms(3500), Behaviour::kSlipping);
  EXPECT_DOUBLE_EQ(out_.speed_mps, -0.4);
  FixedSeedRandom reference(SlipConfig{}.seed);
  for (int step = 0; step < 4; ++step) {
    const double speed = reference.symmetric() * 0.6;
    const double turn = reference.symmetric() * 1.0;
    for (int k = 0; k < 8; ++k) {
      const BehaviourOutput out = tick();
      ASSERT_EQ(out.behaviour, Behaviour::kSlipping) << step << " " << k;
      EXPECT_DOUBLE_EQ(out.speed_mps, speed);
      EXPECT_DOUBLE_EQ(out.turn_rate_rad_s, turn);
      EXPECT_LE(std::abs(out.speed_mps), 0.6);
      EXPECT_LE(std::abs(out.turn_rate_rad_s), 1.0);
    }
  }
  EXPECT_EQ(now_, ms(6700));
  EXPECT_EQ(tick().behaviour, Behaviour::kNormal);
  EXPECT_EQ(table_.status().reason, TransitionReason::kSlipSequenceDone);
  EXPECT_EQ(table_.status().entered_at, ms(6700));
  // Still stuck with the wheels turning: a fresh detection window from the next step (6.8 s),
  // so again at 7.3 s.
  set_wheels(1.0);
  EXPECT_EQ(run_until(ms(8000), Behaviour::kNormal), ms(7300));
  EXPECT_EQ(table_.status().entries[static_cast<std::size_t>(Behaviour::kSlipping)], 2u);
}

TEST_F(Lockstep, SlippingEndsWhenTheWheelsGrip) {
  in_.ground_speed_mps = 0.1;
  EXPECT_EQ(run_until(ms(600), Behaviour::kNormal), ms(500));
  // Backing up works: the wheels and the vehicle both at -0.4 from 1.0 s; 0.5 s of that ends it.
  run_until(ms(1000), Behaviour::kSlipping);
  set_wheels(-0.4);
  in_.ground_speed_mps = -0.4;
  EXPECT_EQ(run_until(ms(2000), Behaviour::kSlipping), ms(1500));
  EXPECT_EQ(table_.status().reason, TransitionReason::kSlipRecovered);
}

TEST_F(Lockstep, HillClimbKeepsMovingDespiteObstacleReadings) {
  run_until(ms(1000), Behaviour::kNormal);
  set_currents(13.0);  // above the slip current too: on a hill that is the hill's
  in_.pitch_rad = 0.2;
  in_.follower_blocked = true;  // the slope reads as an obstacle
  BehaviourOutput out = tick();
  EXPECT_EQ(out.behaviour, Behaviour::kHillClimb);
  EXPECT_EQ(table_.status().entered_at, ms(1000));
  EXPECT_TRUE(out.overridden);
  EXPECT_DOUBLE_EQ(out.speed_mps, 0.5);
  EXPECT_DOUBLE_EQ(out.turn_rate_rad_s, 0.0);
  in_.follower_blocked = false;
  in_.follower_speed_mps = 0.3;  // too slow for the hill: kept at 0.5, steering kept
  in_.follower_turn_rate_rad_s = 0.1;
  out = tick();
  EXPECT_DOUBLE_EQ(out.speed_mps, 0.5);
  EXPECT_DOUBLE_EQ(out.turn_rate_rad_s, 0.1);
  in_.follower_speed_mps = 0.9;  // fast enough: the follower drives
  out = tick();
  EXPECT_FALSE(out.overridden);
  EXPECT_DOUBLE_EQ(out.speed_mps, 0.9);
  // Levelling: 0.1 rad is inside the hysteresis, 0.05 ends it.
  in_.pitch_rad = 0.1;
  set_currents(3.0);
  EXPECT_EQ(run_until(ms(3000), Behaviour::kHillClimb), -1);
  in_.pitch_rad = 0.05;
  EXPECT_EQ(run_until(ms(4000), Behaviour::kHillClimb), ms(3000));
  EXPECT_EQ(table_.status().reason, TransitionReason::kHillEnded);
}

TEST_F(Lockstep, AggressiveBurstsWhenNoProgressInNoisyTerrain) {
  progressing_ = false;  // circling in tall grass: the distance to the goal stays at 100 m
  in_.follower_rejected_fraction = 0.8;
  in_.goal_bearing_rad = 0.3;
  EXPECT_EQ(run_until(ms(10'500), Behaviour::kNormal), ms(10'000));
  EXPECT_EQ(table_.status().reason, TransitionReason::kNoProgress);
  EXPECT_TRUE(out_.overridden);
  EXPECT_DOUBLE_EQ(out_.speed_mps, 0.8 * std::cos(0.3));
  EXPECT_DOUBLE_EQ(out_.turn_rate_rad_s, 0.3);
  // A 3 s burst; the no-progress clock restarts at its end, so the next one is 10 s later.
  EXPECT_EQ(run_until(ms(14'000), Behaviour::kAggressive), ms(13'000));
  EXPECT_EQ(table_.status().reason, TransitionReason::kBurstDone);
  EXPECT_EQ(run_until(ms(24'000), Behaviour::kNormal), ms(23'000));
  EXPECT_EQ(table_.status().entries[static_cast<std::size_t>(Behaviour::kAggressive)], 2u);
}

TEST_F(Lockstep, NoAggressiveOnCleanMapsOrWhileProgressing) {
  progressing_ = false;
  in_.follower_rejected_fraction = 0.2;  // a clean map: the follower is not confused
  EXPECT_EQ(run_until(ms(30'000), Behaviour::kNormal), -1);
  // Noisy, but progress of 0.6 m at 25 s restarts the 10 s clock.
  BehaviourTable fresh;
  table_ = fresh;
  now_ = 0;
  in_.follower_rejected_fraction = 0.9;
  in_.distance_to_goal_m = 50.0;
  run_until(ms(5000), Behaviour::kNormal);
  in_.distance_to_goal_m = 49.4;
  EXPECT_EQ(run_until(ms(16'000), Behaviour::kNormal), ms(15'000));
}

TEST_F(Lockstep, NarrowCorridorSlowsAndAsksForMoreTrajectories) {
  run_until(ms(1000), Behaviour::kNormal);
  in_.clearance_left_m = 0.4;
  in_.clearance_right_m = 0.3;
  BehaviourOutput out = tick();
  EXPECT_EQ(out.behaviour, Behaviour::kNarrowCorridor);
  EXPECT_EQ(out.follower_mode, follower::FollowerMode::kCorridor);
  EXPECT_FALSE(out.overridden);
  EXPECT_DOUBLE_EQ(out.speed_mps, 0.5);        // capped
  EXPECT_DOUBLE_EQ(out.turn_rate_rad_s, 0.1);  // same curvature as the follower's 1.0 / 0.2
  in_.clearance_left_m = 0.7;                  // inside the hysteresis
  EXPECT_EQ(run_until(ms(3000), Behaviour::kNarrowCorridor), -1);
  in_.clearance_left_m = 0.9;
  EXPECT_EQ(run_until(ms(4000), Behaviour::kNarrowCorridor), ms(3000));
  EXPECT_EQ(table_.status().reason, TransitionReason::kCorridorLeft);
  EXPECT_EQ(out_.follower_mode, follower::FollowerMode::kNormal);
}

TEST_F(Lockstep, HigherPriorityPreempts) {
  // Hill from 1.0 s; the wheels also spin faster than the ground moves: slip is confirmed at
  // 1.5 s and pre-empts the climb.
  run_until(ms(1000), Behaviour::kNormal);
  set_currents(10.0);
  in_.pitch_rad = 0.2;
  in_.ground_speed_mps = 0.2;
  EXPECT_EQ(run_until(ms(1100), Behaviour::kNormal), ms(1000));
  EXPECT_EQ(out_.behaviour, Behaviour::kHillClimb);
  EXPECT_EQ(run_until(ms(2000), Behaviour::kHillClimb), ms(1500));
  EXPECT_EQ(table_.status().current, Behaviour::kSlipping);
  EXPECT_EQ(table_.status().previous, Behaviour::kHillClimb);
  // A bumper hit pre-empts the slip recovery.
  in_.bumper_bits = msg::kBumperRight;
  EXPECT_EQ(tick().behaviour, Behaviour::kReverseFromBumper);
  EXPECT_EQ(table_.status().previous, Behaviour::kSlipping);
  // While reversing, a corridor does not pre-empt (lower priority)...
  in_.bumper_bits = 0;
  set_currents(3.0);
  in_.pitch_rad = 0.0;
  in_.clearance_left_m = in_.clearance_right_m = 0.3;
  set_wheels(-0.4);
  in_.ground_speed_mps = -0.4;
  const rcs::Nanos entered = now_ - kStep;
  EXPECT_EQ(run_until(entered + ms(1400), Behaviour::kReverseFromBumper), -1);
  // ...but is entered straight from it when the reversal is done.
  EXPECT_EQ(run_until(entered + ms(2000), Behaviour::kReverseFromBumper), entered + ms(1500));
  EXPECT_EQ(table_.status().current, Behaviour::kNarrowCorridor);
  EXPECT_EQ(table_.status().previous, Behaviour::kReverseFromBumper);
  EXPECT_EQ(table_.status().reason, TransitionReason::kCorridorEntered);
}

TEST_F(Lockstep, AggressiveBeatsCorridorWhenBothHold) {
  progressing_ = false;
  in_.follower_rejected_fraction = 0.8;
  run_until(ms(9900), Behaviour::kNormal);
  in_.clearance_left_m = in_.clearance_right_m = 0.3;
  in_.now = now_;  // t = 9.9 s: corridor only
  EXPECT_EQ(tick().behaviour, Behaviour::kNarrowCorridor);
  EXPECT_EQ(tick().behaviour, Behaviour::kAggressive);  // t = 10.0 s: both; aggressive wins
  EXPECT_EQ(table_.status().previous, Behaviour::kNarrowCorridor);
}

TEST(FixedSeedRandomTest, MatchesSplitMix64Reference) {
  // splitmix64 seeded with 42, computed independently (Python, 64-bit wrap-around).
  FixedSeedRandom r(42);
  EXPECT_EQ(r.next(), 13679457532755275413ull);
  EXPECT_EQ(r.next(), 2949826092126892291ull);
  EXPECT_EQ(r.next(), 5139283748462763858ull);
  FixedSeedRandom u(42);
  EXPECT_DOUBLE_EQ(u.uniform(), 0.7415648787718233);
}

TEST_F(Lockstep, StepAllocatesNothing) {
  int i = 0;
  progressing_ = false;
  in_.follower_rejected_fraction = 0.9;
  EXPECT_EQ(test::allocations_in_steady_state(5, 2000,
                                              [&] {
                                                ++i;
                                                in_.bumper_bits = i % 300 == 0 ? 1 : 0;
                                                in_.ground_speed_mps = i % 200 < 50 ? 0.0 : 1.0;
                                                in_.pitch_rad = i % 500 < 100 ? 0.2 : 0.0;
                                                tick();
                                              }),
            0u);
  EXPECT_GT(table_.status().transitions, 10u);
}

}  // namespace
}  // namespace traverse::planning::behaviours
