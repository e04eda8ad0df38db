// Clocks: Nanos <-> timespec at the edges (armhf's 32-bit time_t), absolute sleeps that survive
// signals, and the virtual clock used by lockstep.
#include "firmware_like/rcs/clock.hpp"

#include <gtest/gtest.h>
#include <pthread.h>

#include <csignal>
#include <cstdint>
#include <limits>
#include <thread>

#include "tests/support/alloc_guard.hpp"

namespace traverse::rcs {
namespace {

constexpr bool kWideTimeT = sizeof(decltype(timespec{}.tv_sec)) >= 8;

TEST(Timespec, ConvertsOrdinaryValues) {
  auto r = to_timespec(0);
  EXPECT_EQ(r.value.tv_sec, 0);
  EXPECT_EQ(r.value.tv_nsec, 0);
  EXPECT_FALSE(r.clamped);

  r = to_timespec(1'500'000'000);
  EXPECT_EQ(r.value.tv_sec, 1);
  EXPECT_EQ(r.value.tv_nsec, 500'000'000);
  EXPECT_EQ(from_timespec(r.value), 1'500'000'000);
}

TEST(Timespec, NegativeTimesKeepNanosecondsPositive) {
  auto r = to_timespec(-1);
  EXPECT_EQ(r.value.tv_sec, -1);
  EXPECT_EQ(r.value.tv_nsec, 999'999'999);
  EXPECT_EQ(from_timespec(r.value), -1);

  r = to_timespec(-1'500'000'000);
  EXPECT_EQ(r.value.tv_sec, -2);
  EXPECT_EQ(r.value.tv_nsec, 500'000'000);
  EXPECT_EQ(from_timespec(r.value), -1'500'000'000);
}

TEST(Timespec, BeyondTwoToThe31SecondsIsExactOrClampedByTimeTWidth) {
  const Nanos sec = (Nanos{1} << 31) + 5;  // just past the 32-bit time_t limit
  const Nanos t = sec * kNanosPerSecond + 7;
  const auto r = to_timespec(t);
  if constexpr (kWideTimeT) {
    EXPECT_FALSE(r.clamped);
    EXPECT_EQ(static_cast<Nanos>(r.value.tv_sec), sec);
    EXPECT_EQ(r.value.tv_nsec, 7);
    EXPECT_EQ(from_timespec(r.value), t);
  } else {
    // 32-bit time_t: the latest representable instant, never a wrapped (past) one.
    EXPECT_TRUE(r.clamped);
    EXPECT_EQ(static_cast<Nanos>(r.value.tv_sec), Nanos{std::numeric_limits<std::int32_t>::max()});
    EXPECT_EQ(r.value.tv_nsec, 999'999'999);
    EXPECT_GT(from_timespec(r.value), 0);
  }
  const auto back = to_timespec(-t);
  if constexpr (kWideTimeT) {
    EXPECT_FALSE(back.clamped);
    EXPECT_EQ(from_timespec(back.value), -t);
  } else {
    EXPECT_TRUE(back.clamped);
    EXPECT_LT(back.value.tv_sec, 0);
  }
}

TEST(Timespec, NanosExtremesRoundTripOrClamp) {
  constexpr Nanos kMax = std::numeric_limits<Nanos>::max();
  constexpr Nanos kMin = std::numeric_limits<Nanos>::min();
  for (const Nanos t : {kMax, kMin, kMin + 123'456'789, kMax - 987'654'321}) {
    const auto r = to_timespec(t);
    EXPECT_GE(r.value.tv_nsec, 0);
    EXPECT_LT(r.value.tv_nsec, kNanosPerSecond);
    if constexpr (kWideTimeT) {
      EXPECT_FALSE(r.clamped) << t;
      EXPECT_EQ(from_timespec(r.value), t);
    } else {
      EXPECT_TRUE(r.clamped) << t;
    }
  }
}

TEST(Timespec, FromTimespecSaturatesBeyondNanosRange) {
  if constexpr (kWideTimeT) {
    timespec big{};
    big.tv_sec = static_cast<decltype(big.tv_sec)>(Nanos{1} << 40);  // ~35000 years
    EXPECT_EQ(from_timespec(big), std::numeric_limits<Nanos>::max());
    big.tv_sec = -big.tv_sec;
    EXPECT_EQ(from_timespec(big), std::numeric_limits<Nanos>::min());
  } else {
    GTEST_SKIP() << "a 32-bit time_t always fits in Nanos";
  }
}

TEST(MonotonicClock, NowAdvancesAndMatchesSteadyNow) {
  MonotonicClock clock;
  const Nanos a = clock.now();
  const Nanos s = steady_now();
  const Nanos b = clock.now();
  EXPECT_LE(a, s);
  EXPECT_LE(s, b);
  EXPECT_GT(a, 0);
}

TEST(MonotonicClock, SleepUntilReturnsAtOrAfterTheDeadline) {
  MonotonicClock clock;
  const Nanos deadline = clock.now() + 3 * kNanosPerMilli;
  clock.sleep_until(deadline);
  EXPECT_GE(clock.now(), deadline);

  const Nanos before = clock.now();
  clock.sleep_until(before - kNanosPerSecond);  // in the past: at once
  EXPECT_LT(clock.now() - before, 500 * kNanosPerMilli);
}

extern "C" void ignore_signal(int) {}

TEST(MonotonicClock, SignalDoesNotCutTheSleepShort) {
  struct sigaction action {};
  action.sa_handler = ignore_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;  // no SA_RESTART: clock_nanosleep returns EINTR
  struct sigaction old {};
  ASSERT_EQ(sigaction(SIGUSR1, &action, &old), 0);

  MonotonicClock clock;
  const pthread_t sleeper = pthread_self();
  const Nanos deadline = clock.now() + 150 * kNanosPerMilli;
  std::thread interrupter([&] {
    for (int i = 0; i < 3; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      pthread_kill(sleeper, SIGUSR1);
    }
  });
  clock.sleep_until(deadline);
  const Nanos woke = clock.now();
  interrupter.join();
  sigaction(SIGUSR1, &old, nullptr);
  EXPECT_GE(woke, deadline);
}

TEST(VirtualClock, OnlyMovesWhenTold) {
  VirtualClock clock(100);
  EXPECT_EQ(clock.now(), 100);
  clock.advance_to(250);
  EXPECT_EQ(clock.now(), 250);
  clock.advance_to(200);  // never backwards
  EXPECT_EQ(clock.now(), 250);
  clock.sleep_until(1'000);
  EXPECT_EQ(clock.now(), 1'000);
  clock.sleep_until(10);
  EXPECT_EQ(clock.now(), 1'000);
  clock.set(-5);  // a replay seek may go back
  EXPECT_EQ(clock.now(), -5);
}

TEST(VirtualClock, WorksThroughTheClockInterface) {
  VirtualClock virtual_clock;
  Clock& clock = virtual_clock;
  clock.sleep_until(42 * kNanosPerSecond);
  EXPECT_EQ(clock.now(), 42 * kNanosPerSecond);
}

TEST(Clocks, DoNotAllocate) {
  MonotonicClock monotonic;
  VirtualClock virtual_clock;
  Nanos sink = 0;
  Nanos t = 0;
  EXPECT_EQ(traverse::test::allocations_in_steady_state(10, 1000,
                                                        [&] {
                                                          sink += monotonic.now() + steady_now();
                                                          virtual_clock.sleep_until(t += 10);
                                                          sink += to_timespec(t).value.tv_nsec;
                                                        }),
            0u);
  monotonic.sleep_until(monotonic.now() + 1000);
  EXPECT_NE(sink, 0);
}

}  // namespace
}  // namespace traverse::rcs
