// SpscRing between a real producer thread and a real consumer thread: every value arrives exactly
// once, in order, with its payload intact; size_approx stays within capacity for an observer.
// Labelled `concurrency`, so the ThreadSanitizer preset checks the acquire/release pairs.
#include "firmware_like/rcs/spsc_ring.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <optional>
#include <thread>

#include "tests/support/alloc_guard.hpp"

namespace traverse::rcs {
namespace {

// Several words, each derived from the sequence number, so a torn or stale slot shows up.
struct Payload {
  std::uint64_t seq;
  std::uint64_t inverted;
  std::uint32_t words[6];
};

Payload make_payload(std::uint64_t seq) {
  Payload p{seq, ~seq, {}};
  for (std::uint32_t i = 0; i < 6; ++i)
    p.words[i] = static_cast<std::uint32_t>(seq * 2654435761u) + i;
  return p;
}

bool payload_ok(const Payload& p, std::uint64_t want) {
  if (p.seq != want || p.inverted != ~want)
    return false;
  for (std::uint32_t i = 0; i < 6; ++i) {
    if (p.words[i] != static_cast<std::uint32_t>(want * 2654435761u) + i)
      return false;
  }
  return true;
}

// Spins with a yield: under qemu or TSan the two threads may share one core.
template <class T, std::size_t N>
void produce(SpscRing<T, N>& q, std::uint64_t count, T (*make)(std::uint64_t)) {
  for (std::uint64_t i = 0; i < count; ++i) {
    const T v = make(i);
    while (!q.try_push(v))
      std::this_thread::yield();
  }
}

std::uint64_t make_u64(std::uint64_t i) {
  return i * 3 + 1;
}

// Sizes keep the test short on a loaded 2-core machine, where every yield can cost a time slice.
TEST(SpscRingThreads, ValuesArriveOnceInOrder) {
  constexpr std::uint64_t kCount = 400'000;
  static SpscRing<std::uint64_t, 1024> q;
  std::atomic<bool> go{false};
  std::atomic<int> ready{0};
  std::uint64_t received = 0;
  std::uint64_t mismatches = 0;
  std::uint64_t allocations = 0;
  std::optional<test::AllocationGuard> guard;
  // Both threads are running before the guard starts, so starting them is not counted.
  std::thread consumer([&] {
    ready.fetch_add(1);
    while (!go.load(std::memory_order_acquire))
      std::this_thread::yield();
    std::uint64_t v = 0;
    while (received < kCount) {
      if (!q.try_pop(v)) {
        std::this_thread::yield();
        continue;
      }
      if (v != make_u64(received))
        ++mismatches;
      ++received;
    }
    allocations = guard->count();  // process-wide: the producer's pushes are counted too
  });
  std::thread producer([&] {
    ready.fetch_add(1);
    while (!go.load(std::memory_order_acquire))
      std::this_thread::yield();
    produce(q, kCount, make_u64);
  });
  while (ready.load() < 2)
    std::this_thread::yield();
  guard.emplace();
  go.store(true, std::memory_order_release);
  producer.join();
  consumer.join();
  EXPECT_EQ(received, kCount);
  EXPECT_EQ(mismatches, 0u);
  EXPECT_EQ(q.size_approx(), 0u);
  std::uint64_t extra = 0;
  EXPECT_FALSE(q.try_pop(extra));  // nothing duplicated
  EXPECT_EQ(allocations, 0u);
}

TEST(SpscRingThreads, SmallRingKeepsPayloadsIntactAndSizeBounded) {
  constexpr std::uint64_t kCount = 100'000;
  static SpscRing<Payload, 8> q;  // small: many full and empty transitions
  std::atomic<bool> done{false};
  std::uint64_t received = 0;
  std::uint64_t corrupt = 0;
  std::size_t max_seen = 0;
  std::thread observer([&] {
    while (!done.load(std::memory_order_acquire)) {
      const std::size_t n = q.size_approx();
      if (n > max_seen)
        max_seen = n;
      std::this_thread::yield();
    }
  });
  std::thread consumer([&] {
    Payload p{};
    while (received < kCount) {
      if (!q.try_pop(p)) {
        std::this_thread::yield();
        continue;
      }
      if (!payload_ok(p, received))
        ++corrupt;
      ++received;
    }
  });
  std::thread producer([] { produce(q, kCount, make_payload); });
  producer.join();
  consumer.join();
  done.store(true, std::memory_order_release);
  observer.join();
  EXPECT_EQ(received, kCount);
  EXPECT_EQ(corrupt, 0u);
  EXPECT_LE(max_seen, 8u);
}

}  // namespace
}  // namespace traverse::rcs
