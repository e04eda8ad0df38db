// DriveLimiter known answers (DESIGN.md section 1, BG0: wheel speeds with acceleration limits):
// jerk-shaped start, ramp at max_accel, deceleration at max_decel, turning in place, clamps.
#include "planning/comms/drive_limiter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "tests/support/alloc_guard.hpp"

namespace traverse::planning::comms {
namespace {

constexpr double kDt = 0.02;
constexpr double kEps = 1e-12;

TEST(DriveLimiter, StepRampsWithTheJerkLimitShapingTheStart) {
  DriveLimits limits;  // accel 1, decel 2, jerk 10: the acceleration reaches 1 after 5 cycles
  limits.max_speed_mps = 3.0;
  DriveLimiter limiter(limits);
  // a = 0.2, 0.4, ..., 1.0, then 1.0: v = cumulative a * dt.
  const double expected[] = {0.004, 0.012, 0.024, 0.040, 0.060, 0.080, 0.100};
  for (double v : expected) {
    const WheelSpeeds w = limiter.step(2.0, 0.0, kDt);
    EXPECT_NEAR(w.left_mps, v, kEps);
    EXPECT_NEAR(w.right_mps, v, kEps);
  }
  // Then it goes on at max_accel, eases in and arrives exactly, never beyond.
  double previous = limiter.current().left_mps;
  double previous_accel = 1.0;
  int cycles = 7;
  while (limiter.current().left_mps < 2.0 && cycles < 1000) {
    const double v = limiter.step(2.0, 0.0, kDt).left_mps;
    const double accel = (v - previous) / kDt;
    EXPECT_LE(accel, 1.0 + 1e-9);
    // The arrival step ends the ramp on the target, so the jerk bound holds until then.
    if (v < 2.0) {
      EXPECT_LE(std::abs(accel - previous_accel), 10.0 * kDt + 1e-9) << "cycle " << cycles;
    }
    EXPECT_LE(v, 2.0);
    previous = v;
    previous_accel = accel;
    ++cycles;
  }
  EXPECT_EQ(limiter.current().left_mps, 2.0);
  // 2 m/s at 1 m/s^2 is 100 cycles; the jerk-limited start and end add about a/j = 0.1 s.
  EXPECT_GE(cycles, 100);
  EXPECT_LE(cycles, 108);
}

TEST(DriveLimiter, DeceleratesAtMaxDecel) {
  WheelRamp ramp;
  ramp.reset(2.0);
  for (int i = 1; i <= 49; ++i) {
    ramp.step(0.0, kDt, 1.0, 2.0, 0.0);
    EXPECT_NEAR(ramp.speed(), 2.0 - 0.04 * i, 1e-9);
  }
  ramp.step(0.0, kDt, 1.0, 2.0, 0.0);
  ramp.step(0.0, kDt, 1.0, 2.0, 0.0);
  EXPECT_EQ(ramp.speed(), 0.0);
}

TEST(DriveLimiter, StopStepIsExactlySpeedOverDecel) {
  DriveLimits limits;
  limits.max_jerk_mps3 = 0.0;
  DriveLimiter limiter(limits);
  while (limiter.current().left_mps < 1.0)
    limiter.step(1.0, 0.0, kDt);
  // 1 m/s at 2 m/s^2: 0.5 s, 25 cycles of 0.04 m/s.
  for (int i = 1; i < 25; ++i)
    EXPECT_NEAR(limiter.stop_step(kDt).left_mps, 1.0 - 0.04 * i, 1e-9);
  limiter.stop_step(kDt);
  limiter.stop_step(kDt);
  EXPECT_TRUE(limiter.stopped());
}

TEST(DriveLimiter, TurningInPlaceGivesEqualAndOppositeWheels) {
  DriveLimiter limiter;  // track 0.5 m: 1 rad/s is 0.25 m/s per wheel
  for (int i = 0; i < 100; ++i) {
    const WheelSpeeds w = limiter.step(0.0, 1.0, kDt);
    EXPECT_EQ(w.left_mps, -w.right_mps);
    EXPECT_LE(w.right_mps, 0.25);
  }
  EXPECT_EQ(limiter.current().left_mps, -0.25);
  EXPECT_EQ(limiter.current().right_mps, 0.25);
}

TEST(DriveLimiter, ClampsSpeedTurnRateAndTheFasterWheel) {
  DriveLimiter limiter;  // max speed 1.5, max turn rate 2, track 0.5
  WheelSpeeds t = limiter.clamped_target(5.0, 0.0);
  EXPECT_EQ(t.left_mps, 1.5);
  EXPECT_EQ(t.right_mps, 1.5);
  t = limiter.clamped_target(0.0, -9.0);  // clamped to -2 rad/s: wheels +-0.5
  EXPECT_EQ(t.left_mps, 0.5);
  EXPECT_EQ(t.right_mps, -0.5);
  // 1.5 m/s and 2 rad/s would need 1.0 and 2.0: scaled by 0.75, keeping the curvature.
  t = limiter.clamped_target(1.5, 2.0);
  EXPECT_NEAR(t.left_mps, 0.75, kEps);
  EXPECT_NEAR(t.right_mps, 1.5, kEps);
  t = limiter.clamped_target(std::numeric_limits<double>::quiet_NaN(), 0.0);
  EXPECT_EQ(t.left_mps, 0.0);
  EXPECT_EQ(t.right_mps, 0.0);
}

TEST(DriveLimiter, NoAllocations) {
  DriveLimiter limiter;
  int i = 0;
  EXPECT_EQ(test::allocations_in_steady_state(10, 1000,
                                              [&] {
                                                if (++i % 100 < 50)
                                                  limiter.step(1.0, 0.5, kDt);
                                                else
                                                  limiter.stop_step(kDt);
                                              }),
            0u);
}

}  // namespace
}  // namespace traverse::planning::comms
