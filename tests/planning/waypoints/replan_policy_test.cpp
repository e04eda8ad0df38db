// The replan policy in virtual time: at most 5 Hz, and only on a map change or leaving the path.
#include "planning/waypoints/replan_policy.hpp"

#include <gtest/gtest.h>

#include <array>

namespace traverse::planning::waypoints {
namespace {

using mapping::Point2d;
constexpr rcs::Nanos kMs = rcs::kNanosPerMilli;
const std::array<Point2d, 2> kPath{{{0, 0}, {10, 0}}};

TEST(ReplanPolicy, FirstThenOnlyOnChange) {
  ReplanPolicy p;
  EXPECT_EQ(p.check(0, 7, {0, 0}, {}), ReplanReason::kFirst);
  p.planned(0, 7);
  EXPECT_EQ(p.check(1000 * kMs, 7, {5, 0.5}, kPath), ReplanReason::kNone);
  EXPECT_EQ(p.check(1000 * kMs, 8, {5, 0.5}, kPath), ReplanReason::kMapChanged);
  EXPECT_EQ(p.check(1000 * kMs, 7, {5, 1.6}, kPath), ReplanReason::kOffPath);
  EXPECT_EQ(p.check(1000 * kMs, 7, {5, 1.5}, kPath), ReplanReason::kNone);  // not more than 1.5
}

TEST(ReplanPolicy, RateLimitedToFiveHertz) {
  ReplanPolicy p;
  p.planned(1000 * kMs, 1);
  EXPECT_EQ(p.check(1100 * kMs, 2, {0, 0}, kPath), ReplanReason::kRateLimited);
  EXPECT_EQ(p.check(1199 * kMs, 2, {0, 0}, kPath), ReplanReason::kRateLimited);
  EXPECT_EQ(p.check(1200 * kMs, 2, {0, 0}, kPath), ReplanReason::kMapChanged);
}

TEST(ReplanPolicy, MapChangingEveryCycleAt20HzPlansAt5Hz) {
  ReplanPolicy p;
  std::uint64_t generation = 0;
  int plans = 0;
  rcs::Nanos last = -1;
  for (rcs::Nanos t = 0; t < 2000 * kMs; t += 50 * kMs) {
    ++generation;
    if (ReplanPolicy::should_plan(p.check(t, generation, {0, 0}, kPath))) {
      if (last >= 0) {
        EXPECT_EQ(t - last, 200 * kMs);
      }
      last = t;
      p.planned(t, generation);
      ++plans;
    }
  }
  EXPECT_EQ(plans, 10);  // t = 0, 0.2, ..., 1.8 s
}

}  // namespace
}  // namespace traverse::planning::waypoints
