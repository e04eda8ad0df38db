// StaticVector: known answers, element lifetime, a long random sequence against std::vector, and
// zero allocations for every operation.
#include "firmware_like/rcs/static_vector.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <memory>
#include <numeric>
#include <random>
#include <type_traits>
#include <vector>

#include "firmware_like/rcs/message_type.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/support/tracked.hpp"

namespace traverse::rcs {
namespace {

using test::Tracked;

static_assert(!std::is_default_constructible_v<Tracked>);

// Trivial T keeps the vector trivially copyable, so a message may carry one.
struct Waypoint {
  float x, y;
};
struct WaypointList {
  static constexpr std::uint16_t kTypeId = 0x7001;
  static constexpr const char* kTypeName = "test.waypoint_list";
  std::uint32_t serial;
  StaticVector<Waypoint, 16> points;
};
static_assert(std::is_trivially_copyable_v<StaticVector<int, 8>>);
static_assert(Message<WaypointList>);
static_assert(!std::is_trivially_copyable_v<StaticVector<Tracked, 8>>);
static_assert(std::is_copy_constructible_v<StaticVector<Tracked, 8>>);
static_assert(!std::is_copy_constructible_v<StaticVector<std::unique_ptr<int>, 4>>);
static_assert(std::is_move_constructible_v<StaticVector<std::unique_ptr<int>, 4>>);
static_assert(StaticVector<int, 5>::capacity() == 5);

std::vector<int> contents(const StaticVector<Tracked, 37>& v) {
  std::vector<int> out;
  for (const Tracked& t : v)
    out.push_back(t.get());
  return out;
}

TEST(StaticVector, FillsToCapacityThenRefuses) {
  StaticVector<int, 4> v;
  EXPECT_TRUE(v.empty());
  for (int i = 0; i < 4; ++i)
    EXPECT_TRUE(v.push_back(i * 10));
  EXPECT_TRUE(v.full());
  EXPECT_FALSE(v.push_back(99));
  EXPECT_FALSE(v.emplace_back(99));
  ASSERT_EQ(v.size(), 4u);
  EXPECT_EQ(v[0], 0);
  EXPECT_EQ(v.back(), 30);
  EXPECT_EQ(std::accumulate(v.begin(), v.end(), 0), 60);
  EXPECT_EQ(v.data() + 4, v.end());
  StaticVector<int, 4> copy = v;
  EXPECT_TRUE(copy == v);
  copy[3] = 31;
  EXPECT_FALSE(copy == v);
  EXPECT_TRUE(v.pop_back());
  EXPECT_EQ(v.back(), 20);
  v.clear();
  EXPECT_TRUE(v.empty());
  EXPECT_FALSE(v.pop_back());
}

TEST(StaticVector, EraseKeepsOrderEraseUnorderedSwapsLast) {
  StaticVector<int, 8> v;
  for (int i = 0; i < 5; ++i)
    v.push_back(i);
  EXPECT_TRUE(v.erase(1));  // 0 2 3 4
  EXPECT_EQ((std::vector<int>(v.begin(), v.end())), (std::vector<int>{0, 2, 3, 4}));
  EXPECT_TRUE(v.erase_unordered(0));  // 4 2 3
  EXPECT_EQ((std::vector<int>(v.begin(), v.end())), (std::vector<int>{4, 2, 3}));
  EXPECT_TRUE(v.erase_unordered(2));  // last: plain pop
  EXPECT_EQ((std::vector<int>(v.begin(), v.end())), (std::vector<int>{4, 2}));
  EXPECT_FALSE(v.erase(2));
  EXPECT_FALSE(v.erase_unordered(2));
  EXPECT_EQ(v.size(), 2u);
}

TEST(StaticVector, RunsEveryDestructorOnce) {
  Tracked::reset();
  {
    StaticVector<Tracked, 6> v;
    for (int i = 0; i < 6; ++i)
      EXPECT_TRUE(v.emplace_back(i));
    EXPECT_FALSE(v.emplace_back(6));  // refused: nothing built
    EXPECT_EQ(Tracked::live(), 6);
    v.erase(0);
    v.erase_unordered(1);
    v.pop_back();
    EXPECT_EQ(Tracked::live(), 3);
    StaticVector<Tracked, 6> copy(v);
    EXPECT_EQ(Tracked::live(), 6);
    StaticVector<Tracked, 6> moved(std::move(copy));
    EXPECT_EQ(Tracked::live(), 9);  // moved-from keeps its (moved-from) elements
    copy = v;
    EXPECT_EQ(Tracked::live(), 9);
    moved = std::move(copy);
    EXPECT_EQ(Tracked::live(), 9);
    copy.clear();
    EXPECT_EQ(Tracked::live(), 6);
    ASSERT_EQ(moved.size(), 3u);
    EXPECT_EQ(moved[0].get(), 1);
    EXPECT_EQ(moved[1].get(), 5);
    EXPECT_EQ(moved[2].get(), 3);
  }
  EXPECT_EQ(Tracked::live(), 0);
  EXPECT_EQ(Tracked::errors(), 0);
}

TEST(StaticVector, HoldsMoveOnlyTypes) {
  StaticVector<std::unique_ptr<int>, 3> v;
  v.push_back(std::make_unique<int>(7));
  v.emplace_back(new int(8));
  StaticVector<std::unique_ptr<int>, 3> w(std::move(v));
  ASSERT_EQ(w.size(), 2u);
  EXPECT_EQ(*w[0], 7);
  EXPECT_EQ(*w[1], 8);
  EXPECT_FALSE(v[0]);  // moved from
  w.erase(0);
  EXPECT_EQ(*w[0], 8);
}

TEST(StaticVector, TravelsInsideAMessageAsBytes) {
  WaypointList a{};
  a.serial = 42;
  a.points.push_back({1.5f, 2.5f});
  a.points.push_back({-3.0f, 4.0f});
  unsigned char wire[sizeof(WaypointList)];
  std::memcpy(wire, &a, sizeof a);
  WaypointList b;
  std::memcpy(&b, wire, sizeof b);
  ASSERT_EQ(b.points.size(), 2u);
  EXPECT_EQ(b.points[1].x, -3.0f);
  EXPECT_EQ(b.points[1].y, 4.0f);
  // Unused capacity is zero, so equal contents give equal bytes on the wire.
  WaypointList c{};
  c.serial = 42;
  c.points.push_back({1.5f, 2.5f});
  c.points.push_back({-3.0f, 4.0f});
  EXPECT_EQ(std::memcmp(&a, &c, sizeof a), 0);
}

TEST(StaticVector, MatchesStdVectorOverLongRandomSequence) {
  Tracked::reset();
  {
    std::mt19937 rng(20240611u);
    StaticVector<Tracked, 37> v;
    std::vector<int> ref;
    constexpr std::size_t kN = 37;
    for (int step = 0; step < 100'000; ++step) {
      const auto op = rng() % 100;
      const int value = static_cast<int>(rng() % 100'000);
      if (op < 30) {
        const bool pushed = v.push_back(Tracked(value));
        ASSERT_EQ(pushed, ref.size() < kN);
        if (pushed)
          ref.push_back(value);
      } else if (op < 45) {
        const bool pushed = v.emplace_back(value);
        ASSERT_EQ(pushed, ref.size() < kN);
        if (pushed)
          ref.push_back(value);
      } else if (op < 60) {
        ASSERT_EQ(v.pop_back(), !ref.empty());
        if (!ref.empty())
          ref.pop_back();
      } else if (op < 72) {
        const std::size_t i = rng() % (ref.size() + 2);  // sometimes out of range
        ASSERT_EQ(v.erase(i), i < ref.size());
        if (i < ref.size())
          ref.erase(ref.begin() + static_cast<std::ptrdiff_t>(i));
      } else if (op < 84) {
        const std::size_t i = rng() % (ref.size() + 2);
        ASSERT_EQ(v.erase_unordered(i), i < ref.size());
        if (i < ref.size()) {
          ref[i] = ref.back();
          ref.pop_back();
        }
      } else if (op < 94) {
        if (!ref.empty()) {
          const std::size_t i = rng() % ref.size();
          v[i] = Tracked(value);
          ref[i] = value;
        }
      } else if (op < 97) {
        StaticVector<Tracked, 37> copy(v);
        v = std::move(copy);
      } else if (op < 99) {
        StaticVector<Tracked, 37> other;
        other.emplace_back(1);
        other = v;
        v.clear();
        v = std::move(other);
      } else if (rng() % 8 == 0) {
        v.clear();
        ref.clear();
      }
      ASSERT_EQ(v.size(), ref.size()) << "step " << step;
      ASSERT_EQ(v.full(), ref.size() == kN);
      ASSERT_EQ(contents(v), ref) << "step " << step;
      ASSERT_EQ(Tracked::live(), static_cast<int>(ref.size())) << "step " << step;
    }
  }
  EXPECT_EQ(Tracked::live(), 0);
  EXPECT_EQ(Tracked::errors(), 0);
}

TEST(StaticVector, NoAllocationInSteadyState) {
  using test::allocations_in_steady_state;
  StaticVector<Tracked, 16> v;
  int n = 0;
  EXPECT_EQ(allocations_in_steady_state(10, 1000,
                                        [&] {
                                          while (v.push_back(Tracked(n++))) {
                                          }
                                          v.emplace_back(n);
                                          v.erase(3);
                                          v.erase_unordered(1);
                                          v.pop_back();
                                          v[0] = Tracked(n);
                                        }),
            0u);
  StaticVector<Tracked, 16> other(v);
  EXPECT_EQ(allocations_in_steady_state(10, 1000,
                                        [&] {
                                          other = v;
                                          StaticVector<Tracked, 16> moved(std::move(other));
                                          other = std::move(moved);
                                          other.clear();
                                        }),
            0u);
  StaticVector<int, 64> ints;
  EXPECT_EQ(allocations_in_steady_state(10, 1000,
                                        [&] {
                                          ints.clear();
                                          for (int i = 0; i < 64; ++i)
                                            ints.push_back(i);
                                          StaticVector<int, 64> copy = ints;
                                          ints = copy;
                                        }),
            0u);
}

}  // namespace
}  // namespace traverse::rcs
