// OverwriteRing: known answers, element lifetime, a long random sequence against std::deque, and
// zero allocations for every operation.
#include "firmware_like/rcs/overwrite_ring.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <deque>
#include <random>
#include <type_traits>
#include <vector>

#include "tests/support/alloc_guard.hpp"
#include "tests/support/tracked.hpp"

namespace traverse::rcs {
namespace {

using test::Tracked;

template <std::size_t N>
std::vector<int> contents(const OverwriteRing<Tracked, N>& r) {
  std::vector<int> out;
  for (std::size_t i = 0; i < r.size(); ++i)
    out.push_back(r[i].get());
  return out;
}

TEST(OverwriteRing, DropsOldestWhenFull) {
  OverwriteRing<int, 3> r;
  EXPECT_FALSE(r.push(1));
  EXPECT_FALSE(r.push(2));
  EXPECT_FALSE(r.push(3));
  EXPECT_TRUE(r.full());
  EXPECT_EQ(r.overwritten(), 0u);
  EXPECT_TRUE(r.push(4));  // drops 1
  EXPECT_TRUE(r.push(5));  // drops 2
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0], 3);
  EXPECT_EQ(r[1], 4);
  EXPECT_EQ(r[2], 5);
  EXPECT_EQ(r.front(), 3);
  EXPECT_EQ(r.back(), 5);
  EXPECT_EQ(r.overwritten(), 2u);
  int out = 0;
  EXPECT_TRUE(r.pop_front(out));
  EXPECT_EQ(out, 3);
  EXPECT_FALSE(r.full());
  EXPECT_FALSE(r.push(6));  // room again: no overwrite
  EXPECT_EQ(r[0], 4);
  EXPECT_EQ(r.back(), 6);
  r.clear();
  EXPECT_TRUE(r.empty());
  EXPECT_EQ(r.overwritten(), 0u);
  out = 77;
  EXPECT_FALSE(r.pop_front(out));
  EXPECT_EQ(out, 77);
  EXPECT_FALSE(r.drop_front());
}

TEST(OverwriteRing, PushingItsOwnOldestElementIsSafe) {
  Tracked::reset();
  {
    OverwriteRing<Tracked, 3> r;
    r.emplace(10);
    r.emplace(20);
    r.emplace(30);
    EXPECT_TRUE(r.push(r.front()));  // the argument is the element being dropped
    EXPECT_EQ(contents(r), (std::vector<int>{20, 30, 10}));
  }
  EXPECT_EQ(Tracked::live(), 0);
  EXPECT_EQ(Tracked::errors(), 0);
}

TEST(OverwriteRing, RunsEveryDestructorOnce) {
  Tracked::reset();
  {
    OverwriteRing<Tracked, 5> r;
    for (int i = 0; i < 12; ++i)
      r.emplace(i);
    EXPECT_EQ(Tracked::live(), 5);
    EXPECT_EQ(r.overwritten(), 7u);
    Tracked out(0);
    EXPECT_TRUE(r.pop_front(out));
    EXPECT_EQ(out.get(), 7);
    EXPECT_EQ(Tracked::live(), 5);  // four in the ring plus `out`
    OverwriteRing<Tracked, 5> copy(r);
    EXPECT_EQ(contents(copy), (std::vector<int>{8, 9, 10, 11}));
    EXPECT_EQ(copy.overwritten(), 7u);
    copy.emplace(12);
    copy.emplace(13);  // the copy wraps independently
    r = copy;
    EXPECT_EQ(contents(r), (std::vector<int>{9, 10, 11, 12, 13}));
    EXPECT_EQ(Tracked::live(), 11);
  }
  EXPECT_EQ(Tracked::live(), 0);
  EXPECT_EQ(Tracked::errors(), 0);
}

template <std::size_t N>
void run_random_against_deque(std::uint32_t seed) {
  Tracked::reset();
  {
    std::mt19937 rng(seed);
    OverwriteRing<Tracked, N> r;
    std::deque<int> ref;
    std::uint64_t ref_overwritten = 0;
    for (int step = 0; step < 100'000; ++step) {
      const auto op = rng() % 100;
      const int value = static_cast<int>(rng() % 100'000);
      if (op < 55) {
        const bool dropped = ref.size() == N;
        if (dropped) {
          ref.pop_front();
          ++ref_overwritten;
        }
        ref.push_back(value);
        ASSERT_EQ(op < 30 ? r.push(Tracked(value)) : r.emplace(value), dropped);
      } else if (op < 80) {
        Tracked out(-5);
        ASSERT_EQ(r.pop_front(out), !ref.empty());
        if (!ref.empty()) {
          ASSERT_EQ(out.get(), ref.front());
          ref.pop_front();
        } else {
          ASSERT_EQ(out.get(), -5);
        }
      } else if (op < 90) {
        ASSERT_EQ(r.drop_front(), !ref.empty());
        if (!ref.empty())
          ref.pop_front();
      } else if (op < 97) {
        if (!ref.empty()) {
          const std::size_t i = rng() % ref.size();
          r[i] = Tracked(value);
          ref[i] = value;
        }
      } else if (op < 99) {
        OverwriteRing<Tracked, N> copy(r);
        r.clear();
        r = copy;
      } else if (rng() % 4 == 0) {
        r.clear();
        ref.clear();
        ref_overwritten = 0;
      }
      ASSERT_EQ(r.size(), ref.size()) << "step " << step;
      ASSERT_EQ(r.full(), ref.size() == N);
      ASSERT_EQ(r.overwritten(), ref_overwritten);
      ASSERT_EQ(contents(r), std::vector<int>(ref.begin(), ref.end())) << "step " << step;
      if (!ref.empty()) {
        ASSERT_EQ(r.front().get(), ref.front());
        ASSERT_EQ(r.back().get(), ref.back());
      }
      ASSERT_EQ(Tracked::live(), static_cast<int>(ref.size()));
    }
  }
  EXPECT_EQ(Tracked::live(), 0);
  EXPECT_EQ(Tracked::errors(), 0);
}

TEST(OverwriteRing, MatchesStdDequeOverLongRandomSequence) {
  run_random_against_deque<13>(7u);  // not a power of two
  run_random_against_deque<16>(8u);
  run_random_against_deque<1>(9u);
}

TEST(OverwriteRing, NoAllocationInSteadyState) {
  using test::allocations_in_steady_state;
  OverwriteRing<Tracked, 10> r;
  int n = 0;
  Tracked out(0);
  EXPECT_EQ(allocations_in_steady_state(10, 1000,
                                        [&] {
                                          for (int i = 0; i < 13; ++i)
                                            r.emplace(n++);
                                          r.push(Tracked(n));
                                          r.pop_front(out);
                                          r.drop_front();
                                          r[2] = out;
                                        }),
            0u);
  OverwriteRing<Tracked, 10> copy(r);
  EXPECT_EQ(allocations_in_steady_state(10, 1000,
                                        [&] {
                                          copy = r;
                                          copy.clear();
                                        }),
            0u);
}

}  // namespace
}  // namespace traverse::rcs
