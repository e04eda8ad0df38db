// FixedPool: known answers, exhaustion and release errors, element lifetime, a long random
// sequence against a std::set of live pointers, and zero allocations for acquire and release.
#include "firmware_like/rcs/fixed_pool.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <map>
#include <random>
#include <set>
#include <type_traits>
#include <vector>

#include "tests/support/alloc_guard.hpp"
#include "tests/support/tracked.hpp"

namespace traverse::rcs {
namespace {

// The pool builds elements in place, so its elements need never be copied or moved.
using Tracked = test::PinnedTracked;

static_assert(std::is_same_v<FixedPool<int, 100>::Index, std::uint16_t>);
static_assert(std::is_same_v<FixedPool<char, 70'000>::Index, std::uint32_t>);
static_assert(FixedPool<int, 7>::capacity() == 7);
static_assert(!std::is_copy_constructible_v<FixedPool<int, 4>>);

TEST(FixedPool, AcquiresUntilExhaustedThenReportsIt) {
  Tracked::reset();
  {
    FixedPool<Tracked, 4> pool;
    EXPECT_EQ(pool.available(), 4u);
    Tracked* p[4];
    for (int i = 0; i < 4; ++i) {
      const auto r = pool.acquire(i, 7);
      ASSERT_TRUE(r.ok());
      EXPECT_EQ(r.error, PoolError::kNone);
      EXPECT_EQ(r.index, i);  // a fresh pool hands out slots in order
      EXPECT_EQ(r.ptr->get(), i * 1000 + 7);
      p[i] = r.ptr;
    }
    EXPECT_EQ(pool.in_use(), 4u);
    EXPECT_TRUE(pool.full());
    const auto none = pool.acquire(9, 9);
    EXPECT_FALSE(none);
    EXPECT_EQ(none.error, PoolError::kExhausted);
    EXPECT_EQ(none.ptr, nullptr);
    EXPECT_EQ(none.index, (FixedPool<Tracked, 4>::kNoIndex));
    EXPECT_EQ(Tracked::live(), 4);  // the refused acquire built nothing

    EXPECT_EQ(pool.release(p[1]), PoolError::kNone);
    EXPECT_EQ(Tracked::live(), 3);
    EXPECT_EQ(pool.available(), 1u);
    const auto again = pool.acquire(5, 5);
    ASSERT_TRUE(again);
    EXPECT_EQ(again.ptr, p[1]);  // the freed slot is reused
    EXPECT_EQ(again.index, 1);
  }
  EXPECT_EQ(Tracked::live(), 0);  // the pool destroyed what was still live
  EXPECT_EQ(Tracked::errors(), 0);
}

TEST(FixedPool, RefusesForeignInteriorAndDoubleFrees) {
  Tracked::reset();
  FixedPool<Tracked, 3> pool;
  FixedPool<Tracked, 3> other;
  Tracked* a = pool.acquire(1, 1).ptr;
  Tracked* b = pool.acquire(2, 2).ptr;
  Tracked* foreign = other.acquire(3, 3).ptr;
  Tracked local(4, 4);

  EXPECT_EQ(pool.release(nullptr), PoolError::kNotFromPool);
  EXPECT_EQ(pool.release(&local), PoolError::kNotFromPool);
  EXPECT_EQ(pool.release(foreign), PoolError::kNotFromPool);
  const auto* interior =
      reinterpret_cast<const Tracked*>(reinterpret_cast<const unsigned char*>(a) + 4);
  EXPECT_EQ(pool.release(interior), PoolError::kNotFromPool);
  EXPECT_EQ(pool.release_at(3), PoolError::kNotFromPool);
  EXPECT_EQ(pool.release_at(2), PoolError::kNotInUse);  // never acquired
  EXPECT_EQ(pool.in_use(), 2u);

  EXPECT_EQ(pool.release(a), PoolError::kNone);
  EXPECT_EQ(pool.release(a), PoolError::kNotInUse);  // double free: refused, nothing destroyed
  EXPECT_EQ(pool.release_at(0), PoolError::kNotInUse);
  EXPECT_EQ(pool.in_use(), 1u);
  EXPECT_EQ(Tracked::live(), 3);  // b, foreign, local
  EXPECT_EQ(b->get(), 2002);
  EXPECT_EQ(Tracked::errors(), 0);
  EXPECT_STREQ(to_string(PoolError::kNotInUse), "not in use");
}

TEST(FixedPool, MapsIndicesAndPointers) {
  FixedPool<Tracked, 5> pool;
  const auto r0 = pool.acquire(0, 1);
  const auto r1 = pool.acquire(0, 2);
  EXPECT_EQ(pool.index_of(r1.ptr), r1.index);
  EXPECT_EQ(pool.at(r1.index), r1.ptr);
  EXPECT_EQ(pool.at(r0.index)->get(), 1);
  EXPECT_TRUE(pool.owns(r0.ptr));
  EXPECT_TRUE(pool.is_live(r0.index));
  EXPECT_EQ(pool.at(4), nullptr);  // free slot
  EXPECT_EQ(pool.at(5), nullptr);  // out of range
  EXPECT_EQ(pool.at(FixedPool<Tracked, 5>::kNoIndex), nullptr);
  ASSERT_EQ(pool.release_at(r0.index), PoolError::kNone);
  EXPECT_EQ(pool.index_of(r0.ptr), (FixedPool<Tracked, 5>::kNoIndex));
  EXPECT_FALSE(pool.owns(r0.ptr));
  EXPECT_EQ(pool.at(r0.index), nullptr);
  const FixedPool<Tracked, 5>& cpool = pool;
  EXPECT_EQ(cpool.at(r1.index)->get(), 2);
  pool.release_all();
  EXPECT_TRUE(pool.empty());
  EXPECT_EQ(pool.at(r1.index), nullptr);
}

TEST(FixedPool, MatchesStdSetOverLongRandomSequence) {
  Tracked::reset();
  {
    constexpr std::size_t kN = 50;
    using Pool = FixedPool<Tracked, kN>;
    std::mt19937 rng(1234567u);
    Pool pool;
    std::set<Tracked*> live;
    std::map<Tracked*, int> expected;  // value of each live object
    std::map<Tracked*, Pool::Index> index_of;
    std::set<Tracked*> ever;  // every address the pool has handed out
    Tracked outside(0, 0);
    for (int step = 0; step < 100'000; ++step) {
      const auto op = rng() % 100;
      if (op < 45) {
        const int v = static_cast<int>(rng() % 1000);
        const auto r = pool.acquire(v, 1);
        if (live.size() == kN) {
          ASSERT_EQ(r.error, PoolError::kExhausted);
          ASSERT_EQ(r.ptr, nullptr);
        } else {
          ASSERT_TRUE(r.ok());
          ASSERT_TRUE(live.insert(r.ptr).second) << "handed out a live slot";
          expected[r.ptr] = v * 1000 + 1;
          index_of[r.ptr] = r.index;
          ever.insert(r.ptr);
        }
      } else if (op < 85) {
        if (!live.empty()) {
          auto it = live.begin();
          std::advance(it, rng() % live.size());
          Tracked* p = *it;
          const auto err = (rng() % 2) ? pool.release(p) : pool.release_at(index_of[p]);
          ASSERT_EQ(err, PoolError::kNone);
          live.erase(it);
          expected.erase(p);
        }
      } else if (op < 93) {
        // An address handed out before: live is fine to skip, free must be a double free.
        auto it = ever.begin();
        if (!ever.empty())
          std::advance(it, rng() % ever.size());
        if (it != ever.end() && !live.contains(*it)) {
          ASSERT_EQ(pool.release(*it), PoolError::kNotInUse);
          ASSERT_EQ(pool.at(index_of[*it]), nullptr);
        }
      } else if (op < 96) {
        ASSERT_EQ(pool.release(&outside), PoolError::kNotFromPool);
      } else if (!live.empty()) {
        Tracked* p = *live.begin();
        const int v = static_cast<int>(rng() % 1000);
        p->set(v);
        expected[p] = v;
      }
      ASSERT_EQ(pool.in_use(), live.size()) << "step " << step;
      ASSERT_EQ(pool.available(), kN - live.size());
      ASSERT_EQ(Tracked::live(), static_cast<int>(live.size()) + 1);
      if (step % 8 == 0 || step > 99'000) {
        for (Tracked* p : live) {
          ASSERT_EQ(p->get(), expected[p]);
          ASSERT_EQ(pool.index_of(p), index_of[p]);
          ASSERT_EQ(pool.at(index_of[p]), p);
        }
      }
    }
    EXPECT_EQ(ever.size(), kN);  // every slot was used, none outside the pool
  }
  EXPECT_EQ(Tracked::live(), 0);
  EXPECT_EQ(Tracked::errors(), 0);
}

TEST(FixedPool, NoAllocationInSteadyState) {
  using test::allocations_in_steady_state;
  FixedPool<Tracked, 32> pool;
  Tracked* held[32] = {};
  int n = 0;
  EXPECT_EQ(allocations_in_steady_state(10, 1000,
                                        [&] {
                                          for (auto& p : held)
                                            p = pool.acquire(n++, 0).ptr;
                                          (void)pool.acquire(0, 0);  // exhausted
                                          for (int i = 0; i < 32; i += 2)
                                            pool.release(held[i]);
                                          (void)pool.release(held[0]);  // double free
                                          for (int i = 1; i < 32; i += 2) {
                                            pool.release_at(pool.index_of(held[i]));
                                          }
                                        }),
            0u);
  EXPECT_TRUE(pool.empty());
}

}  // namespace
}  // namespace traverse::rcs
