// SpscRing on one thread: known answers, element lifetime, a long random sequence against
// std::deque (wrapping the counters many times over), and zero allocations for push and pop.
// The two-thread behaviour is in spsc_ring_threads_test.cpp.
#include "firmware_like/rcs/spsc_ring.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <deque>
#include <memory>
#include <random>

#include "tests/support/alloc_guard.hpp"
#include "tests/support/tracked.hpp"

namespace traverse::rcs {
namespace {

using test::Tracked;

static_assert(SpscRing<int, 8>::capacity() == 8);
static_assert(alignof(SpscRing<char, 2>) >= kCacheLineBytes);
// Producer line, consumer line, then the slots: the indices never share a line.
static_assert(sizeof(SpscRing<char, 2>) >= 3 * kCacheLineBytes);

TEST(SpscRing, UsesAllSlotsInFifoOrder) {
  SpscRing<int, 4> q;
  EXPECT_EQ(q.size_approx(), 0u);
  EXPECT_TRUE(q.empty_approx());
  for (int i = 1; i <= 4; ++i)
    EXPECT_TRUE(q.try_push(i));
  EXPECT_FALSE(q.try_push(5));  // full at N, not N - 1
  EXPECT_EQ(q.size_approx(), 4u);
  int out = 0;
  EXPECT_TRUE(q.try_pop(out));
  EXPECT_EQ(out, 1);
  EXPECT_TRUE(q.try_push(5));
  for (int want = 2; want <= 5; ++want) {
    ASSERT_TRUE(q.try_pop(out));
    EXPECT_EQ(out, want);
  }
  out = 77;
  EXPECT_FALSE(q.try_pop(out));
  EXPECT_EQ(out, 77);  // untouched when empty
}

TEST(SpscRing, HoldsMoveOnlyTypes) {
  SpscRing<std::unique_ptr<int>, 2> q;
  EXPECT_TRUE(q.try_push(std::make_unique<int>(3)));
  EXPECT_TRUE(q.try_emplace(new int(4)));
  std::unique_ptr<int> out;
  ASSERT_TRUE(q.try_pop(out));
  EXPECT_EQ(*out, 3);
  ASSERT_TRUE(q.try_pop(out));
  EXPECT_EQ(*out, 4);
}

TEST(SpscRing, RunsEveryDestructorOnce) {
  Tracked::reset();
  {
    SpscRing<Tracked, 8> q;
    for (int i = 0; i < 8; ++i)
      EXPECT_TRUE(q.try_emplace(i));
    EXPECT_FALSE(q.try_emplace(8));  // refused: nothing built
    EXPECT_EQ(Tracked::live(), 8);
    Tracked out(-1);
    for (int i = 0; i < 3; ++i)
      ASSERT_TRUE(q.try_pop(out));
    EXPECT_EQ(out.get(), 2);
    EXPECT_EQ(Tracked::live(), 6);  // five queued plus `out`
  }
  EXPECT_EQ(Tracked::live(), 0);  // the ring destroyed the five never popped
  EXPECT_EQ(Tracked::errors(), 0);
}

TEST(SpscRing, MatchesStdDequeOverLongRandomSequence) {
  Tracked::reset();
  {
    constexpr std::size_t kN = 16;
    std::mt19937 rng(424242u);
    SpscRing<Tracked, kN> q;
    std::deque<int> ref;
    for (int step = 0; step < 100'000; ++step) {
      // Phases biased to push or to pop, so the ring runs both full and empty.
      const bool push_phase = (step / 500) % 2 == 0;
      const bool push = (rng() % 100) < (push_phase ? 70u : 30u);
      if (push) {
        const int v = static_cast<int>(rng() % 100'000);
        const bool ok = (rng() % 2) ? q.try_push(Tracked(v)) : q.try_emplace(v);
        ASSERT_EQ(ok, ref.size() < kN) << "step " << step;
        if (ok)
          ref.push_back(v);
      } else {
        Tracked out(-7);
        const bool ok = q.try_pop(out);
        ASSERT_EQ(ok, !ref.empty()) << "step " << step;
        if (ok) {
          ASSERT_EQ(out.get(), ref.front());
          ref.pop_front();
        } else {
          ASSERT_EQ(out.get(), -7);
        }
      }
      ASSERT_EQ(q.size_approx(), ref.size());
      ASSERT_EQ(Tracked::live(), static_cast<int>(ref.size()));
    }
    // Drain and compare the full remaining contents.
    Tracked out(0);
    while (!ref.empty()) {
      ASSERT_TRUE(q.try_pop(out));
      ASSERT_EQ(out.get(), ref.front());
      ref.pop_front();
    }
    EXPECT_FALSE(q.try_pop(out));
  }
  EXPECT_EQ(Tracked::live(), 0);
  EXPECT_EQ(Tracked::errors(), 0);
}

TEST(SpscRing, NoAllocationInSteadyState) {
  using test::allocations_in_steady_state;
  SpscRing<Tracked, 32> q;
  Tracked out(0);
  int n = 0;
  EXPECT_EQ(allocations_in_steady_state(10, 1000,
                                        [&] {
                                          while (q.try_emplace(n++)) {
                                          }
                                          q.try_push(out);  // full
                                          while (q.try_pop(out)) {
                                          }
                                          (void)q.size_approx();
                                        }),
            0u);
}

}  // namespace
}  // namespace traverse::rcs
