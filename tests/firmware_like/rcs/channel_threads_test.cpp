// Channels across threads: one writer and three readers hammer a channel with self-checking
// messages. Any torn read breaks a message's pattern or checksum; generations must rise, and
// every generation must be either read or reported missed, exactly once.
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <memory>
#include <new>
#include <string>
#include <thread>
#include <vector>

#include "firmware_like/rcs/channel.hpp"

namespace traverse::rcs {
namespace {

constexpr std::uint64_t kMax = std::numeric_limits<std::uint64_t>::max();

constexpr std::uint64_t mix(std::uint64_t x) {  // splitmix64 finaliser
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

template <std::uint16_t kId, std::size_t kWords>
struct Checked {
  static constexpr std::uint16_t kTypeId = kId;
  static constexpr const char* kTypeName = "TestChecked";
  std::uint64_t counter;
  std::array<std::uint64_t, kWords> words;
  std::uint64_t checksum;

  static void fill(Checked& m, std::uint64_t counter) {
    m.counter = counter;
    std::uint64_t sum = mix(counter);
    for (std::size_t i = 0; i < kWords; ++i) {
      m.words[i] = mix(counter * 1315423911ULL + i);
      sum = mix(sum ^ m.words[i]);
    }
    m.checksum = sum;
  }
  static bool intact(const Checked& m) {
    std::uint64_t sum = mix(m.counter);
    for (std::size_t i = 0; i < kWords; ++i) {
      if (m.words[i] != mix(m.counter * 1315423911ULL + i))
        return false;
      sum = mix(sum ^ m.words[i]);
    }
    return sum == m.checksum;
  }
};
using Checked64 = Checked<9101, 6>;    // 64 bytes: verified on the reader's stack
using Checked4K = Checked<9102, 510>;  // 4 KB: verified in the reader's heap scratch
static_assert(sizeof(Checked64) == 64);
static_assert(sizeof(Checked4K) == 4096);

struct ReaderTally {
  std::uint64_t reads = 0;
  std::uint64_t missed = 0;
  std::uint64_t busy = 0;
  std::uint64_t torn = 0;
  std::uint64_t out_of_order = 0;
  std::uint64_t bad_missed = 0;
  std::uint64_t wrong_generation = 0;
  std::uint64_t overlapped = 0;  // reads during which the writer moved on: real concurrency
};

struct AlignedDelete {
  void operator()(std::byte* p) const { ::operator delete[](p, std::align_val_t{64}); }
};

// Writes at least `messages`, and goes on (up to a time cap) until the readers have overlapped
// the writer often enough: on a loaded two-core machine threads may otherwise just take turns.
template <class T>
void hammer(ChannelMode mode, std::uint32_t slots, std::uint64_t messages, int reader_count) {
  constexpr std::uint64_t kMinOverlaps = 500;
  constexpr auto kTimeCap = std::chrono::milliseconds(1000);
  const std::size_t bytes = ChannelCore::bytes_for(sizeof(T), slots);
  std::unique_ptr<std::byte, AlignedDelete> memory(
      static_cast<std::byte*>(::operator new[](bytes, std::align_val_t{64})));
  const std::uint64_t first = kMax - messages / 2;  // the run crosses the 64-bit wrap
  ChannelCore core =
      ChannelCore::format(memory.get(), bytes, type_info_of<T>(), mode, slots, first);
  ASSERT_TRUE(core.valid());

  std::atomic<int> ready{0};
  std::atomic<bool> done{false};
  std::atomic<std::uint64_t> end{0};  // generation after the last message, once done
  std::atomic<std::uint64_t> overlaps{0};
  std::vector<ReaderTally> tallies(static_cast<std::size_t>(reader_count));
  std::vector<std::thread> readers;
  for (int r = 0; r < reader_count; ++r) {
    readers.emplace_back([&, r] {
      ChannelReader<T> reader(core);
      auto out = std::make_unique<T>();
      ReaderTally& tally = tallies[static_cast<std::size_t>(r)];
      std::uint64_t expected_next = first;
      ready.fetch_add(1);
      while (true) {
        const std::uint64_t before = core.generation();
        const ReadResult result = reader.read(*out);
        if (core.generation() != before) {
          ++tally.overlapped;
          overlaps.fetch_add(1, std::memory_order_relaxed);
        }
        if (result.status == ReadStatus::kBusy) {
          ++tally.busy;
          continue;
        }
        if (result.status == ReadStatus::kNoNew) {
          if (done.load(std::memory_order_acquire) && expected_next == end.load())
            break;
          std::this_thread::yield();
          continue;
        }
        ++tally.reads;
        tally.missed += result.missed;
        if (!T::intact(*out))
          ++tally.torn;
        if (out->counter != result.generation - first)
          ++tally.wrong_generation;
        if (result.generation - first < expected_next - first)
          ++tally.out_of_order;
        if (result.missed != result.generation - expected_next)
          ++tally.bad_missed;
        expected_next = result.generation + 1;
      }
    });
  }
  while (ready.load() < reader_count)
    std::this_thread::yield();

  ChannelWriter<T> writer(core);
  auto message = std::make_unique<T>();
  const auto start = std::chrono::steady_clock::now();
  std::uint64_t written = 0;
  while (written < messages || (overlaps.load(std::memory_order_relaxed) < kMinOverlaps &&
                                std::chrono::steady_clock::now() - start < kTimeCap)) {
    T::fill(*message, written);
    writer.write(*message);
    ++written;
    if (written % 1024 == 0)
      std::this_thread::yield();
  }
  end.store(first + written);
  done.store(true, std::memory_order_release);
  for (std::thread& t : readers)
    t.join();

  EXPECT_EQ(writer.generation(), first + written);
  // Not a failure: on an overloaded machine the threads may only have taken turns. The
  // single-threaded tests prove the torn-read refusal deterministically; this is the stress run.
  if (overlaps.load() < kMinOverlaps) {
    std::printf("note: only %llu reads overlapped a write (machine busy?)\n",
                static_cast<unsigned long long>(overlaps.load()));
  }
  ::testing::Test::RecordProperty("overlapped_reads", std::to_string(overlaps.load()));
  for (const ReaderTally& tally : tallies) {
    EXPECT_EQ(tally.torn, 0u);
    EXPECT_EQ(tally.wrong_generation, 0u);
    EXPECT_EQ(tally.out_of_order, 0u);
    EXPECT_EQ(tally.bad_missed, 0u);
    EXPECT_EQ(tally.reads + tally.missed, written) << "each generation read or missed once";
    EXPECT_GT(tally.reads, 0u);
  }
}

TEST(ChannelThreads, LatestSmallMessages) {
  hammer<Checked64>(ChannelMode::kLatest, 2, 100000, 3);
}
TEST(ChannelThreads, QueuedSmallMessages) {
  hammer<Checked64>(ChannelMode::kQueued, 16, 100000, 3);
}
TEST(ChannelThreads, LatestLargeMessages) {
  hammer<Checked4K>(ChannelMode::kLatest, 2, 10000, 3);
}
TEST(ChannelThreads, QueuedLargeMessagesSmallRing) {
  hammer<Checked4K>(ChannelMode::kQueued, 2, 10000, 2);
}

}  // namespace
}  // namespace traverse::rcs
