// Channels in one thread: both modes, exact missed counts, overrun, the 64-bit wrap, independent
// readers, torn-read refusal, zero allocations; the store and shared-memory segments.
#include "firmware_like/rcs/channel.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/mman.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <deque>
#include <limits>
#include <memory>
#include <new>
#include <random>
#include <string>
#include <utility>

#include "firmware_like/rcs/channel_store.hpp"
#include "firmware_like/rcs/shm_segment.hpp"
#include "tests/support/alloc_guard.hpp"

namespace traverse::rcs {
namespace {

using test::allocations_in_steady_state;

constexpr std::uint64_t kMax = std::numeric_limits<std::uint64_t>::max();

struct Small {
  static constexpr std::uint16_t kTypeId = 9001;
  static constexpr const char* kTypeName = "TestSmall";
  std::uint64_t value;
  std::uint32_t tag;
};

struct Other {  // same size as Small, another type
  static constexpr std::uint16_t kTypeId = 9002;
  static constexpr const char* kTypeName = "TestOther";
  std::uint64_t value;
  std::uint32_t tag;
};

struct SmallResized {  // Small's id with another size: a stale catalog
  static constexpr std::uint16_t kTypeId = 9001;
  static constexpr const char* kTypeName = "TestSmall";
  std::uint64_t value[3];
};

struct Odd {  // not a multiple of the word size
  static constexpr std::uint16_t kTypeId = 9003;
  static constexpr const char* kTypeName = "TestOdd";
  std::array<unsigned char, 13> bytes;
};

struct Big {  // above kReaderStackScratchBytes: the reader verifies in its own heap scratch
  static constexpr std::uint16_t kTypeId = 9004;
  static constexpr const char* kTypeName = "TestBig";
  std::array<std::uint32_t, 600> words;
};
static_assert(sizeof(Big) > kReaderStackScratchBytes);

struct AlignedDelete {
  void operator()(std::byte* p) const { ::operator delete[](p, std::align_val_t{64}); }
};
using Memory = std::unique_ptr<std::byte, AlignedDelete>;

Memory allocate(std::size_t bytes) {
  auto* p = static_cast<std::byte*>(::operator new[](bytes, std::align_val_t{64}));
  std::memset(p, 0, bytes);
  return Memory(p);
}

// A channel over its own memory, with a settable first generation.
template <Message T>
struct TestChannel {
  explicit TestChannel(ChannelMode mode, std::uint32_t slots, std::uint64_t first = 0)
      : bytes(ChannelCore::bytes_for(sizeof(T), slots)), memory(allocate(bytes)) {
    core = ChannelCore::format(memory.get(), bytes, type_info_of<T>(), mode, slots, first);
  }
  std::size_t bytes;
  Memory memory;
  ChannelCore core;
};

Small small(std::uint64_t value) {
  return Small{value, static_cast<std::uint32_t>(value * 3)};
}

TEST(ChannelLayout, SlotCountIsAPowerOfTwoOfAtLeastTwo) {
  EXPECT_EQ(ChannelCore::slot_count_for(0), 2u);
  EXPECT_EQ(ChannelCore::slot_count_for(1), 2u);
  EXPECT_EQ(ChannelCore::slot_count_for(2), 2u);
  EXPECT_EQ(ChannelCore::slot_count_for(3), 4u);
  EXPECT_EQ(ChannelCore::slot_count_for(5), 8u);
  EXPECT_EQ(ChannelCore::slot_count_for(64), 64u);
  EXPECT_EQ(ChannelCore::slot_count_for(65), 128u);
  EXPECT_EQ(ChannelCore::slot_count_for(kChannelMaxSlots), kChannelMaxSlots);
  EXPECT_EQ(ChannelCore::slot_count_for(kChannelMaxSlots + 1), 0u);
  EXPECT_EQ(ChannelCore::bytes_for(16, 1), ChannelCore::bytes_for(16, 2));
  EXPECT_GT(ChannelCore::bytes_for(16, 4), ChannelCore::bytes_for(16, 2));
  EXPECT_EQ(ChannelCore::bytes_for(16, 4) % kChannelAlignment, 0u);
  EXPECT_EQ(ChannelCore::bytes_for(0, 4), 0u);
  EXPECT_EQ(ChannelCore::bytes_for(kChannelMaxMessageSize + 1, 4), 0u);
}

TEST(ChannelLayout, FormatRefusesBadMemoryAndArguments) {
  const std::size_t bytes = ChannelCore::bytes_for(sizeof(Small), 4);
  Memory memory = allocate(bytes + 64);
  const MessageTypeInfo type = type_info_of<Small>();
  EXPECT_EQ(ChannelCore::format(memory.get() + 8, bytes, type, ChannelMode::kQueued, 4).error(),
            ChannelError::kMisaligned);
  EXPECT_EQ(ChannelCore::format(memory.get(), bytes - 1, type, ChannelMode::kQueued, 4).error(),
            ChannelError::kTooSmall);
  EXPECT_EQ(
      ChannelCore::format(memory.get(), bytes, MessageTypeInfo{"x", 1, 0}, ChannelMode::kQueued, 4)
          .error(),
      ChannelError::kBadFormat);
  const ChannelCore core = ChannelCore::format(memory.get(), bytes, type, ChannelMode::kQueued, 3);
  ASSERT_TRUE(core.valid());
  EXPECT_EQ(core.error(), ChannelError::kOk);
  EXPECT_EQ(core.slot_count(), 4u);
  EXPECT_EQ(core.type_id(), Small::kTypeId);
  EXPECT_EQ(core.message_size(), sizeof(Small));
  EXPECT_EQ(core.mode(), ChannelMode::kQueued);
  EXPECT_STREQ(core.type_name(), "TestSmall");
  EXPECT_EQ(core.generation(), 0u);
}

TEST(ChannelLayout, AttachValidatesTheHeader) {
  TestChannel<Small> channel(ChannelMode::kQueued, 4, 1000);
  void* memory = channel.memory.get();
  const std::size_t bytes = channel.bytes;
  const MessageTypeInfo type = type_info_of<Small>();

  const ChannelCore same = ChannelCore::attach(memory, bytes, type, ChannelMode::kQueued, 3);
  ASSERT_TRUE(same.valid());
  EXPECT_EQ(same.first_generation(), 1000u);
  EXPECT_EQ(
      ChannelCore::attach(memory, bytes, type_info_of<Other>(), ChannelMode::kQueued, 4).error(),
      ChannelError::kTypeMismatch);
  EXPECT_EQ(
      ChannelCore::attach(memory, bytes, type_info_of<SmallResized>(), ChannelMode::kQueued, 4)
          .error(),
      ChannelError::kSizeMismatch);
  EXPECT_EQ(ChannelCore::attach(memory, bytes, type, ChannelMode::kLatest, 4).error(),
            ChannelError::kModeMismatch);
  EXPECT_EQ(ChannelCore::attach(memory, bytes, type, ChannelMode::kQueued, 8).error(),
            ChannelError::kSlotMismatch);
  EXPECT_EQ(ChannelCore::attach(memory, bytes - 64, type, ChannelMode::kQueued, 4).error(),
            ChannelError::kTooSmall);

  // The two views share one channel.
  ChannelWriter<Small> writer(channel.core);
  ChannelCore attached = same;
  ChannelReader<Small> reader(attached);
  writer.write(small(7));
  Small out{};
  EXPECT_TRUE(reader.read(out).is_new());
  EXPECT_EQ(out.value, 7u);

  // Header layout: magic at offset 0, layout version (uint16) at offset 4.
  std::uint16_t version = 0;
  std::memcpy(&version, channel.memory.get() + 4, sizeof(version));
  EXPECT_EQ(version, kChannelLayoutVersion);
  const std::uint16_t future = kChannelLayoutVersion + 1;
  std::memcpy(channel.memory.get() + 4, &future, sizeof(future));
  EXPECT_EQ(ChannelCore::attach_any(memory, bytes).error(), ChannelError::kBadVersion);
  std::memset(channel.memory.get(), 0, 4);
  EXPECT_EQ(ChannelCore::attach_any(memory, bytes).error(), ChannelError::kBadMagic);

  Memory blank = allocate(bytes);
  EXPECT_EQ(ChannelCore::attach_any(blank.get(), bytes).error(), ChannelError::kBadMagic);
}

TEST(ChannelLatest, ReadsTheNewestAndCountsWhatItSkipped) {
  TestChannel<Small> channel(ChannelMode::kLatest, 1, 50);
  ASSERT_EQ(channel.core.slot_count(), 2u) << "latest mode uses at least two slots";
  ChannelWriter<Small> writer(channel.core);
  ChannelReader<Small> reader(channel.core);
  ASSERT_TRUE(writer.valid());
  ASSERT_TRUE(reader.valid());
  EXPECT_EQ(writer.generation(), 50u);

  Small out{123, 4};
  ReadResult r = reader.read(out);
  EXPECT_EQ(r.status, ReadStatus::kNoNew);
  EXPECT_EQ(out.value, 123u) << "kNoNew leaves out alone";

  writer.write(small(1));
  r = reader.read(out);
  EXPECT_TRUE(r.is_new());
  EXPECT_EQ(r.missed, 0u);
  EXPECT_EQ(r.generation, 50u);
  EXPECT_EQ(out.value, 1u);
  EXPECT_EQ(out.tag, 3u);

  r = reader.read(out);
  EXPECT_EQ(r.status, ReadStatus::kNoNew);
  EXPECT_EQ(r.missed, 0u);
  EXPECT_EQ(r.generation, 50u);

  for (std::uint64_t v = 2; v <= 6; ++v)
    writer.write(small(v));
  EXPECT_EQ(writer.generation(), 56u);
  r = reader.read(out);
  EXPECT_TRUE(r.is_new());
  EXPECT_EQ(r.missed, 4u) << "2..5 were overwritten before this read";
  EXPECT_EQ(r.generation, 55u);
  EXPECT_EQ(out.value, 6u);
  EXPECT_EQ(reader.next_generation(), 56u);
}

TEST(ChannelLatest, FirstReadCountsEverythingBeforeItAsMissed) {
  TestChannel<Small> channel(ChannelMode::kLatest, 2);
  ChannelWriter<Small> writer(channel.core);
  for (std::uint64_t v = 0; v < 10; ++v)
    writer.write(small(v));
  ChannelReader<Small> late(channel.core);
  Small out{};
  ReadResult r = late.read(out);
  EXPECT_TRUE(r.is_new());
  EXPECT_EQ(r.missed, 9u);
  EXPECT_EQ(out.value, 9u);

  ChannelReader<Small> news_only(channel.core);
  news_only.skip_to_newest();
  EXPECT_EQ(news_only.read(out).status, ReadStatus::kNoNew);
  writer.write(small(10));
  r = news_only.read(out);
  EXPECT_TRUE(r.is_new());
  EXPECT_EQ(r.missed, 0u);
  EXPECT_EQ(out.value, 10u);
}

TEST(ChannelQueued, DeliversEveryMessageInOrder) {
  TestChannel<Small> channel(ChannelMode::kQueued, 4);
  ChannelWriter<Small> writer(channel.core);
  ChannelReader<Small> reader(channel.core);
  for (std::uint64_t v = 0; v < 3; ++v)
    writer.write(small(v));
  Small out{};
  for (std::uint64_t v = 0; v < 3; ++v) {
    const ReadResult r = reader.read(out);
    ASSERT_TRUE(r.is_new());
    EXPECT_EQ(r.missed, 0u);
    EXPECT_EQ(r.generation, v);
    EXPECT_EQ(out.value, v);
  }
  EXPECT_EQ(reader.read(out).status, ReadStatus::kNoNew);
}

TEST(ChannelQueued, OverrunReaderSkipsToTheOldestStillHeld) {
  TestChannel<Small> channel(ChannelMode::kQueued, 4);
  ChannelWriter<Small> writer(channel.core);
  ChannelReader<Small> reader(channel.core);
  Small out{};
  writer.write(small(100));
  ASSERT_TRUE(reader.read(out).is_new());  // generation 0 read

  for (std::uint64_t v = 1; v <= 10; ++v)
    writer.write(small(100 + v));  // generations 1..10
  ReadResult r = reader.read(out);
  ASSERT_TRUE(r.is_new());
  EXPECT_EQ(r.generation, 7u) << "a ring of 4 still holds 7..10";
  EXPECT_EQ(r.missed, 6u) << "1..6 are gone";
  EXPECT_EQ(out.value, 107u);
  for (std::uint64_t g = 8; g <= 10; ++g) {
    r = reader.read(out);
    ASSERT_TRUE(r.is_new());
    EXPECT_EQ(r.generation, g);
    EXPECT_EQ(r.missed, 0u);
    EXPECT_EQ(out.value, 100 + g);
  }
  EXPECT_EQ(reader.read(out).status, ReadStatus::kNoNew);
}

TEST(ChannelWrap, QueuedCrossesTheGenerationWrapWithExactCounts) {
  // Four messages straddling 2^64: every slot must hold its own message. With a ring that is
  // not a power of two, generation 2^64-1 and 0 would land in the same slot.
  TestChannel<Small> channel(ChannelMode::kQueued, 4, kMax - 1);
  ChannelWriter<Small> writer(channel.core);
  ChannelReader<Small> reader(channel.core);
  for (std::uint64_t v = 0; v < 4; ++v)
    writer.write(small(v));  // kMax-1, kMax, 0, 1
  EXPECT_EQ(writer.generation(), 2u);
  Small out{};
  const std::uint64_t expected_gen[] = {kMax - 1, kMax, 0, 1};
  for (std::uint64_t v = 0; v < 4; ++v) {
    const ReadResult r = reader.read(out);
    ASSERT_TRUE(r.is_new());
    EXPECT_EQ(r.missed, 0u);
    EXPECT_EQ(r.generation, expected_gen[v]);
    EXPECT_EQ(out.value, v);
  }
  EXPECT_EQ(reader.read(out).status, ReadStatus::kNoNew);

  // Overrun across the wrap: a fresh reader starts at kMax-1; after 7 more writes (to 9) the
  // ring holds 6..9 (values 8..11), so 8 generations were missed.
  ChannelReader<Small> late(channel.core);
  for (std::uint64_t v = 4; v < 12; ++v)
    writer.write(small(v));
  const ReadResult r = late.read(out);
  ASSERT_TRUE(r.is_new());
  EXPECT_EQ(r.generation, 6u);
  EXPECT_EQ(r.missed, 8u);
  EXPECT_EQ(out.value, 8u);
}

TEST(ChannelWrap, LatestCrossesTheGenerationWrapWithExactCounts) {
  TestChannel<Small> channel(ChannelMode::kLatest, 2, kMax - 2);
  ChannelWriter<Small> writer(channel.core);
  ChannelReader<Small> reader(channel.core);
  Small out{};
  std::uint64_t expected = kMax - 2;
  for (std::uint64_t v = 0; v < 6; ++v) {  // one read per write across the wrap: nothing missed
    writer.write(small(v));
    const ReadResult r = reader.read(out);
    ASSERT_TRUE(r.is_new());
    EXPECT_EQ(r.missed, 0u);
    EXPECT_EQ(r.generation, expected);
    EXPECT_EQ(out.value, v);
    ++expected;
  }
  EXPECT_EQ(reader.next_generation(), 3u);
  for (std::uint64_t v = 6; v < 11; ++v)
    writer.write(small(v));
  const ReadResult r = reader.read(out);
  ASSERT_TRUE(r.is_new());
  EXPECT_EQ(r.missed, 4u);
  EXPECT_EQ(r.generation, 7u);
  EXPECT_EQ(out.value, 10u);

  // Skipping across the wrap in one read.
  TestChannel<Small> second(ChannelMode::kLatest, 2, kMax - 3);
  ChannelWriter<Small> w2(second.core);
  ChannelReader<Small> r2(second.core);
  w2.write(small(0));
  ASSERT_TRUE(r2.read(out).is_new());  // generation kMax-3
  for (std::uint64_t v = 1; v <= 8; ++v)
    w2.write(small(v));
  const ReadResult skipped = r2.read(out);
  ASSERT_TRUE(skipped.is_new());
  EXPECT_EQ(skipped.generation, 4u);  // kMax-3 + 8 wraps to 4
  EXPECT_EQ(skipped.missed, 7u);
  EXPECT_EQ(out.value, 8u);
}

// A long random mix of writes and reads against a std::deque model of the ring.
void check_against_reference(ChannelMode mode, std::uint32_t slots, std::uint64_t first,
                             std::uint32_t seed) {
  TestChannel<Small> channel(mode, slots, first);
  const std::uint64_t ring = channel.core.slot_count();
  ChannelWriter<Small> writer(channel.core);
  ChannelReader<Small> reader(channel.core);
  std::deque<std::pair<std::uint64_t, std::uint64_t>> held;  // (generation, value), last `ring`
  std::uint64_t end = first;
  std::uint64_t cursor = first;
  std::uint64_t total_missed = 0;
  std::uint64_t total_read = 0;
  std::mt19937_64 rng(seed);
  for (int step = 0; step < 20000; ++step) {
    const int writes = static_cast<int>(rng() % 7);
    for (int i = 0; i < writes; ++i) {
      const std::uint64_t value = rng();
      writer.write(small(value));
      held.emplace_back(end, value);
      if (held.size() > ring)
        held.pop_front();
      ++end;
    }
    const int reads = static_cast<int>(rng() % 5);
    for (int i = 0; i < reads; ++i) {
      Small out{};
      const ReadResult r = reader.read(out);
      if (end == cursor) {
        ASSERT_EQ(r.status, ReadStatus::kNoNew) << "step " << step;
        continue;
      }
      std::uint64_t target = end - 1;
      if (mode == ChannelMode::kQueued)
        target = end - cursor > ring ? end - ring : cursor;
      ASSERT_EQ(r.status, ReadStatus::kNew) << "step " << step;
      ASSERT_EQ(r.generation, target) << "step " << step;
      ASSERT_EQ(r.missed, target - cursor) << "step " << step;
      const auto index = static_cast<std::size_t>(target - held.front().first);
      ASSERT_LT(index, held.size());
      ASSERT_EQ(held[index].first, target);
      ASSERT_EQ(out.value, held[index].second) << "step " << step;
      ASSERT_EQ(out.tag, static_cast<std::uint32_t>(held[index].second * 3));
      total_missed += r.missed;
      ++total_read;
      cursor = target + 1;
    }
  }
  EXPECT_EQ(total_missed + total_read, cursor - first) << "every generation read or missed";
  EXPECT_GT(total_read, 1000u);
  EXPECT_GT(total_missed, 0u);
}

TEST(ChannelReference, QueuedMatchesTheModel) {
  check_against_reference(ChannelMode::kQueued, 8, 0, 1);
  check_against_reference(ChannelMode::kQueued, 3, 5, 2);
}
TEST(ChannelReference, QueuedMatchesTheModelAcrossTheWrap) {
  check_against_reference(ChannelMode::kQueued, 8, kMax - 20000, 3);
  check_against_reference(ChannelMode::kQueued, 2, kMax - 100, 4);
}
TEST(ChannelReference, LatestMatchesTheModel) {
  check_against_reference(ChannelMode::kLatest, 2, 0, 5);
  check_against_reference(ChannelMode::kLatest, 4, kMax - 30000, 6);
}

TEST(ChannelReaders, AreIndependent) {
  TestChannel<Small> channel(ChannelMode::kQueued, 8);
  ChannelWriter<Small> writer(channel.core);
  ChannelReader<Small> fast(channel.core);
  ChannelReader<Small> slow(channel.core);
  ChannelReader<Small> idle(channel.core);
  Small out{};
  for (std::uint64_t v = 0; v < 20; ++v) {
    writer.write(small(v));
    const ReadResult r = fast.read(out);
    ASSERT_TRUE(r.is_new());
    EXPECT_EQ(r.missed, 0u);
    EXPECT_EQ(out.value, v);
    if (v % 5 == 4) {  // drains every fifth write: never more than a ring behind
      for (std::uint64_t g = v - 4; g <= v; ++g) {
        const ReadResult s = slow.read(out);
        ASSERT_TRUE(s.is_new());
        EXPECT_EQ(s.missed, 0u);
        EXPECT_EQ(s.generation, g);
      }
      EXPECT_EQ(slow.read(out).status, ReadStatus::kNoNew);
    }
  }
  EXPECT_EQ(slow.next_generation(), 20u);
  EXPECT_EQ(fast.next_generation(), 20u);
  const ReadResult r = idle.read(out);
  ASSERT_TRUE(r.is_new());
  EXPECT_EQ(r.generation, 12u);
  EXPECT_EQ(r.missed, 12u);
  // A copied reader carries on from the same place, independently.
  ChannelReader<Small> copy = idle;
  EXPECT_EQ(copy.read(out).generation, 13u);
  EXPECT_EQ(idle.read(out).generation, 13u);
}

TEST(ChannelPayload, OddAndLargeSizesRoundTrip) {
  TestChannel<Odd> odd(ChannelMode::kQueued, 2);
  ChannelWriter<Odd> odd_writer(odd.core);
  ChannelReader<Odd> odd_reader(odd.core);
  Odd in{};
  for (std::size_t i = 0; i < in.bytes.size(); ++i)
    in.bytes[i] = static_cast<unsigned char>(i + 200);
  odd_writer.write(in);
  Odd out{};
  ASSERT_TRUE(odd_reader.read(out).is_new());
  EXPECT_EQ(out.bytes, in.bytes);

  TestChannel<Big> big(ChannelMode::kLatest, 2);
  ChannelWriter<Big> big_writer(big.core);
  ChannelReader<Big> big_reader(big.core);
  auto big_in = std::make_unique<Big>();
  auto big_out = std::make_unique<Big>();
  for (int round = 0; round < 3; ++round) {
    for (std::size_t i = 0; i < big_in->words.size(); ++i) {
      big_in->words[i] = static_cast<std::uint32_t>(i * 2654435761u + static_cast<unsigned>(round));
    }
    big_writer.write(*big_in);
    ASSERT_TRUE(big_reader.read(*big_out).is_new());
    EXPECT_EQ(big_out->words, big_in->words);
  }
  ChannelReader<Big> copy = big_reader;  // gets its own scratch
  big_writer.write(*big_in);
  ASSERT_TRUE(copy.read(*big_out).is_new());
  EXPECT_EQ(big_out->words, big_in->words);
  ASSERT_TRUE(big_reader.read(*big_out).is_new());
}

TEST(ChannelTorn, SlotBeingWrittenGivesBusyAndLeavesOutAlone) {
  for (const ChannelMode mode : {ChannelMode::kLatest, ChannelMode::kQueued}) {
    TestChannel<Small> channel(mode, 2);
    ChannelWriter<Small> writer(channel.core);
    ChannelReader<Small> reader(channel.core);
    writer.write(small(5));  // generation 0, slot 0
    std::atomic<std::uint64_t>& sequence = channel.core.slot_sequence(0);
    const std::uint64_t even = sequence.load();
    ASSERT_EQ(even % 2, 0u);
    sequence.store(even + 1);  // as if a writer were stuck inside the slot
    Small out{77, 77};
    const ReadResult busy = reader.read(out);
    EXPECT_EQ(busy.status, ReadStatus::kBusy);
    EXPECT_EQ(busy.missed, 0u);
    EXPECT_EQ(out.value, 77u);
    EXPECT_EQ(out.tag, 77u);
    EXPECT_EQ(reader.next_generation(), 0u) << "a busy read consumes nothing";
    sequence.store(even);
    const ReadResult r = reader.read(out);
    EXPECT_TRUE(r.is_new());
    EXPECT_EQ(r.generation, 0u);
    EXPECT_EQ(out.value, 5u);
  }
}

TEST(ChannelTorn, WriterRecoversFromASlotLeftOdd) {
  TestChannel<Small> channel(ChannelMode::kLatest, 2);
  ChannelWriter<Small> writer(channel.core);
  ChannelReader<Small> reader(channel.core);
  channel.core.slot_sequence(0).store(3);  // a writer that died mid-write
  writer.write(small(9));
  EXPECT_EQ(channel.core.slot_sequence(0).load() % 2, 0u);
  Small out{};
  ASSERT_TRUE(reader.read(out).is_new());
  EXPECT_EQ(out.value, 9u);
}

TEST(ChannelViews, UnboundViewsDoNothing) {
  ChannelWriter<Small> writer;
  ChannelReader<Small> reader;
  EXPECT_FALSE(writer.valid());
  EXPECT_FALSE(reader.valid());
  writer.write(small(1));
  EXPECT_EQ(writer.generation(), 0u);
  Small out{};
  EXPECT_EQ(reader.read(out).status, ReadStatus::kNoNew);
}

TEST(ChannelViewsDeathTest, BindingAnotherTypeIsRefused) {
  TestChannel<Small> channel(ChannelMode::kLatest, 2);
  EXPECT_DEBUG_DEATH(
      {
        ChannelWriter<Other> writer(channel.core);
        EXPECT_FALSE(writer.valid());
      },
      "another message type");
  EXPECT_DEBUG_DEATH(
      {
        ChannelReader<SmallResized> reader(channel.core);
        EXPECT_FALSE(reader.valid());
      },
      "another message type");
}

TEST(ChannelAllocations, WriteAndReadAllocateNothing) {
  for (const ChannelMode mode : {ChannelMode::kLatest, ChannelMode::kQueued}) {
    TestChannel<Small> channel(mode, 4);
    ChannelWriter<Small> writer(channel.core);
    ChannelReader<Small> reader(channel.core);
    std::uint64_t v = 0;
    Small out{};
    EXPECT_EQ(allocations_in_steady_state(100, 2000, [&] { writer.write(small(++v)); }), 0u);
    EXPECT_EQ(allocations_in_steady_state(100, 2000, [&] { (void)reader.read(out); }), 0u);
    EXPECT_EQ(allocations_in_steady_state(100, 2000,
                                          [&] {
                                            writer.write(small(++v));
                                            (void)reader.read(out);
                                          }),
              0u);
    EXPECT_EQ(out.value, v);

    TestChannel<Big> big(mode, 2);
    ChannelWriter<Big> big_writer(big.core);
    ChannelReader<Big> big_reader(big.core);
    auto message = std::make_unique<Big>();
    EXPECT_EQ(allocations_in_steady_state(10, 200,
                                          [&] {
                                            ++message->words[0];
                                            big_writer.write(*message);
                                            (void)big_reader.read(*message);
                                          }),
              0u);
  }
}

// --- shared-memory segments ---------------------------------------------------------------

std::string segment_name(const char* what) {
  return "/traverse.channel_test." + std::to_string(getpid()) + "." + what;
}

TEST(ShmSegment, CreateAttachAndUnlinkOnDestruction) {
  const std::string name = segment_name("basic");
  {
    ShmSegment owner;
    ShmStatus status = ShmSegment::create(name, 8192, ShmCreateMode::kExclusive, owner);
    ASSERT_TRUE(status.ok()) << status.message;
    EXPECT_TRUE(owner.owner());
    EXPECT_EQ(owner.size(), 8192u);
    EXPECT_EQ(owner.name(), name);

    ShmSegment again;
    status = ShmSegment::create(name, 8192, ShmCreateMode::kExclusive, again);
    EXPECT_EQ(status.error, ShmError::kExists);
    EXPECT_NE(status.message.find(name), std::string::npos) << status.message;
    EXPECT_NE(status.message.find(std::strerror(EEXIST)), std::string::npos) << status.message;
    EXPECT_FALSE(again.valid());

    ShmSegment guest;
    status = ShmSegment::attach(name, 8192, guest);
    ASSERT_TRUE(status.ok()) << status.message;
    EXPECT_FALSE(guest.owner());
    static_cast<unsigned char*>(owner.data())[100] = 42;  // one segment, two mappings
    EXPECT_EQ(static_cast<unsigned char*>(guest.data())[100], 42);
    EXPECT_NE(owner.data(), guest.data());

    ShmSegment wrong;
    status = ShmSegment::attach(name, 4096, wrong);
    EXPECT_EQ(status.error, ShmError::kSizeMismatch);
    EXPECT_NE(status.message.find("8192"), std::string::npos) << status.message;

    ShmSegment moved = std::move(guest);
    EXPECT_FALSE(guest.valid());
    EXPECT_EQ(static_cast<unsigned char*>(moved.data())[100], 42);
  }
  ShmSegment gone;
  const ShmStatus status = ShmSegment::attach(name, 0, gone);
  EXPECT_EQ(status.error, ShmError::kNotFound) << "the owner unlinks on destruction";
  EXPECT_NE(status.message.find(std::strerror(ENOENT)), std::string::npos) << status.message;
}

TEST(ShmSegment, ReplacesAStaleSegment) {
  const std::string name = segment_name("stale");
  ShmSegment stale;
  ASSERT_TRUE(ShmSegment::create(name, 4096, ShmCreateMode::kExclusive, stale).ok());
  static_cast<unsigned char*>(stale.data())[0] = 9;
  ShmSegment guest;  // still attached: attachers hold no lock, so they do not block a restart
  ASSERT_TRUE(ShmSegment::attach(name, 4096, guest).ok());
  stale.release_ownership();  // as if its process had crashed: the lock goes with the descriptor
  EXPECT_FALSE(stale.owner());
  stale.reset();

  ShmSegment fresh;
  const ShmStatus status = ShmSegment::create(name, 8192, ShmCreateMode::kReplaceStale, fresh);
  ASSERT_TRUE(status.ok()) << status.message;
  EXPECT_EQ(fresh.size(), 8192u);
  EXPECT_EQ(static_cast<unsigned char*>(fresh.data())[0], 0) << "a new, zeroed segment";
  EXPECT_EQ(static_cast<unsigned char*>(guest.data())[0], 9) << "the guest keeps the old one";
  fresh.reset();
  EXPECT_FALSE(ShmSegment::remove(name)) << "already unlinked by its owner";
}

TEST(ShmSegment, RefusesToReplaceASegmentWhoseOwnerIsAlive) {
  // flock is per open file description, so two ShmSegments in one process contend like two
  // processes would.
  const std::string name = segment_name("live");
  ShmSegment owner;
  ASSERT_TRUE(ShmSegment::create(name, 4096, ShmCreateMode::kReplaceStale, owner).ok());
  static_cast<unsigned char*>(owner.data())[7] = 42;

  ShmSegment usurper;
  ShmStatus status = ShmSegment::create(name, 4096, ShmCreateMode::kReplaceStale, usurper);
  EXPECT_EQ(status.error, ShmError::kInUse) << status.message;
  EXPECT_NE(status.message.find("shared memory '" + name + "'"), std::string::npos)
      << status.message;
  EXPECT_NE(status.message.find("in use by a running process"), std::string::npos)
      << status.message;
  EXPECT_FALSE(usurper.valid());
  EXPECT_FALSE(usurper.owner());
  status = ShmSegment::create(name, 4096, ShmCreateMode::kExclusive, usurper);
  EXPECT_EQ(status.error, ShmError::kExists) << status.message;

  // The owner's segment is untouched and still the one the name finds.
  ShmSegment guest;
  ASSERT_TRUE(ShmSegment::attach(name, 4096, guest).ok());
  EXPECT_EQ(static_cast<unsigned char*>(guest.data())[7], 42);
  owner.reset();
  EXPECT_FALSE(ShmSegment::remove(name)) << "the owner unlinked it";
}

TEST(ShmSegment, AnOldOwnerNeverUnlinksANewerOwnersSegment) {
  const std::string name = segment_name("newer");
  {
    ShmSegment old_owner;
    ASSERT_TRUE(ShmSegment::create(name, 4096, ShmCreateMode::kExclusive, old_owner).ok());
    ASSERT_TRUE(ShmSegment::remove(name));  // by hand, while the old owner still runs
    ShmSegment newer;
    const ShmStatus status = ShmSegment::create(name, 8192, ShmCreateMode::kExclusive, newer);
    ASSERT_TRUE(status.ok()) << status.message;
    static_cast<unsigned char*>(newer.data())[1] = 5;

    old_owner.reset();  // the name is no longer its segment: it must leave it alone
    ShmSegment guest;
    const ShmStatus attached = ShmSegment::attach(name, 8192, guest);
    ASSERT_TRUE(attached.ok()) << attached.message;
    EXPECT_EQ(static_cast<unsigned char*>(guest.data())[1], 5);

    // The newer owner is still the owner: a third one is refused.
    ShmSegment third;
    EXPECT_EQ(ShmSegment::create(name, 4096, ShmCreateMode::kReplaceStale, third).error,
              ShmError::kInUse);
  }
  EXPECT_FALSE(ShmSegment::remove(name)) << "the newer owner unlinked its own segment";
}

TEST(ShmSegment, AttachRefusesASegmentTooBigForSizeT) {
  if constexpr (sizeof(std::size_t) >= sizeof(off64_t)) {
    GTEST_SKIP() << "size_t holds every segment size on this target";
  } else {
    const std::string name = segment_name("huge");
    ShmSegment owner;
    ASSERT_TRUE(ShmSegment::create(name, 4096, ShmCreateMode::kExclusive, owner).ok());
    const int fd = shm_open(name.c_str(), O_RDWR, 0);
    ASSERT_GE(fd, 0) << std::strerror(errno);
    // SIZE_MAX + 1 + 4096: a bare cast to size_t would read 4096 and map a prefix.
    const off64_t huge = static_cast<off64_t>(std::numeric_limits<std::size_t>::max()) + 4097;
    const int truncated = ftruncate64(fd, huge);  // sparse on tmpfs: costs no memory
    const int truncate_errno = errno;
    close(fd);
    ASSERT_EQ(truncated, 0) << std::strerror(truncate_errno);
    ShmSegment guest;
    const ShmStatus status = ShmSegment::attach(name, 0, guest);
    EXPECT_EQ(status.error, ShmError::kSizeMismatch) << status.message;
    EXPECT_NE(status.message.find("more than size_t holds"), std::string::npos) << status.message;
    EXPECT_FALSE(guest.valid());
  }
}

TEST(ShmSegment, RefusesBadNamesAndSizes) {
  ShmSegment segment;
  EXPECT_EQ(ShmSegment::create("no-slash", 4096, ShmCreateMode::kExclusive, segment).error,
            ShmError::kBadName);
  EXPECT_EQ(ShmSegment::create("/a/b", 4096, ShmCreateMode::kExclusive, segment).error,
            ShmError::kBadName);
  EXPECT_EQ(ShmSegment::create("/", 4096, ShmCreateMode::kExclusive, segment).error,
            ShmError::kBadName);
  EXPECT_EQ(ShmSegment::create(segment_name("zero"), 0, ShmCreateMode::kExclusive, segment).error,
            ShmError::kBadSize);
  EXPECT_EQ(ShmSegment::attach(segment_name("never"), 0, segment).error, ShmError::kNotFound);
}

// --- the store ------------------------------------------------------------------------------

ChannelSpec spec_of(std::string name, const MessageTypeInfo& type, ChannelMode mode,
                    std::uint32_t slots, ChannelStorage storage, std::string endpoint = {},
                    int line = 0) {
  ChannelSpec spec;
  spec.name = std::move(name);
  spec.type_name = type.name;
  spec.type_id = type.id;
  spec.message_size = type.size;
  spec.mode = mode;
  spec.slots = slots;
  spec.storage = storage;
  spec.endpoint = std::move(endpoint);
  spec.line = line;
  return spec;
}

ChannelPlacement placement_with_shm(const std::string& shm_name) {
  ChannelPlacement placement;
  placement.source_file = "test.toml";
  placement.channels.push_back(spec_of("pose", type_info_of<Small>(), ChannelMode::kLatest, 1,
                                       ChannelStorage::kLocal, {}, 3));
  placement.channels.push_back(spec_of("commands", type_info_of<Small>(), ChannelMode::kQueued, 5,
                                       ChannelStorage::kLocal, {}, 4));
  placement.channels.push_back(spec_of("telemetry", type_info_of<Big>(), ChannelMode::kLatest, 2,
                                       ChannelStorage::kUdp, "127.0.0.1:5000", 5));
  placement.channels.push_back(spec_of("shared", type_info_of<Other>(), ChannelMode::kQueued, 16,
                                       ChannelStorage::kShm, shm_name, 6));
  return placement;
}

TEST(ChannelStore, BuildsEveryChannelAndBindsViews) {
  const std::string shm_name = segment_name("store");
  ChannelStore store;
  std::string error;
  ASSERT_TRUE(store.init(placement_with_shm(shm_name), ShmRole::kCreate, &error)) << error;
  EXPECT_TRUE(store.initialized());
  EXPECT_EQ(store.channel_count(), 4u);
  ASSERT_NE(store.find("pose"), nullptr);
  EXPECT_EQ(store.find("nothing"), nullptr);
  EXPECT_EQ(store.find("commands")->slot_count(), 8u);
  EXPECT_EQ(store.find("commands")->mode(), ChannelMode::kQueued);
  EXPECT_EQ(store.spec("telemetry")->storage, ChannelStorage::kUdp);

  const std::size_t local = ChannelCore::bytes_for(sizeof(Small), 1) +
                            ChannelCore::bytes_for(sizeof(Small), 5) +
                            ChannelCore::bytes_for(sizeof(Big), 2);
  EXPECT_EQ(store.local_bytes(), local);
  EXPECT_EQ(store.shm_bytes(), ChannelCore::bytes_for(sizeof(Other), 16));
  EXPECT_EQ(store.memory_bytes(), store.local_bytes() + store.shm_bytes());
  const std::string summary = store.summary();
  EXPECT_NE(summary.find("telemetry"), std::string::npos) << summary;
  EXPECT_NE(summary.find(shm_name), std::string::npos) << summary;

  ChannelWriter<Small> pose_out;
  ChannelReader<Small> pose_in;
  ASSERT_TRUE(store.writer("pose", pose_out, &error)) << error;
  ASSERT_TRUE(store.reader("pose", pose_in, &error)) << error;
  pose_out.write(small(31));
  Small out{};
  ASSERT_TRUE(pose_in.read(out).is_new());
  EXPECT_EQ(out.value, 31u);

  ChannelWriter<Other> shared_out;
  ChannelReader<Other> shared_in;
  ASSERT_TRUE(store.writer("shared", shared_out, &error)) << error;
  ASSERT_TRUE(store.reader("shared", shared_in, &error)) << error;
  shared_out.write(Other{5, 6});
  Other other{};
  ASSERT_TRUE(shared_in.read(other).is_new());
  EXPECT_EQ(other.value, 5u);

  ChannelWriter<Small> second;
  EXPECT_FALSE(store.writer("pose", second, &error));
  EXPECT_EQ(error.rfind("test.toml:3: channel 'pose' already has a writer", 0), 0u) << error;
  ChannelReader<Small> second_reader;
  EXPECT_TRUE(store.reader("pose", second_reader, &error)) << "readers are not limited";

  EXPECT_FALSE(store.init(placement_with_shm(shm_name), ShmRole::kCreate, &error));
  EXPECT_NE(error.find("twice"), std::string::npos) << error;
}

TEST(ChannelStore, RefusesTheWrongTypeWithAMessage) {
  ChannelStore store;
  std::string error;
  ASSERT_TRUE(store.init(placement_with_shm(segment_name("types")), ShmRole::kCreate, &error))
      << error;
  // Every message starts with FILE:LINE of the channel's declaration, like the config errors.
  ChannelReader<Other> wrong;
  EXPECT_FALSE(store.reader("pose", wrong, &error));
  EXPECT_FALSE(wrong.valid());
  EXPECT_EQ(error.rfind("test.toml:3: channel 'pose' carries TestSmall (type id 9001, 16 bytes), "
                        "not TestOther (type id 9002, 16 bytes) (reader refused)",
                        0),
            0u)
      << error;

  ChannelWriter<SmallResized> resized;
  EXPECT_FALSE(store.writer("commands", resized, &error));
  EXPECT_EQ(error.rfind("test.toml:4: channel 'commands' carries ", 0), 0u) << error;
  EXPECT_NE(error.find("16 bytes"), std::string::npos) << error;
  EXPECT_NE(error.find("24 bytes"), std::string::npos) << error;
  EXPECT_NE(error.find("(writer refused)"), std::string::npos) << error;

  ChannelWriter<Small> writer;
  EXPECT_FALSE(store.writer("commandz", writer, &error));
  EXPECT_EQ(error.rfind("test.toml: no channel 'commandz' in the placement (wanted a writer for "
                        "TestSmall",
                        0),
            0u)
      << error;
  // A refused writer does not use up the channel's one writer.
  EXPECT_TRUE(store.writer("pose", writer, &error)) << error;
}

TEST(ChannelStore, RefusesBadPlacementsAndSaysWhere) {
  std::string error;
  {
    ChannelPlacement placement = placement_with_shm(segment_name("dup"));
    placement.channels[1].name = "pose";
    ChannelStore store;
    EXPECT_FALSE(store.init(placement, ShmRole::kCreate, &error));
    EXPECT_NE(error.find("test.toml:4: channel 'pose': declared twice"), std::string::npos)
        << error;
  }
  {
    ChannelPlacement placement = placement_with_shm("bad name");
    ChannelStore store;
    EXPECT_FALSE(store.init(placement, ShmRole::kCreate, &error));
    EXPECT_NE(error.find("test.toml:6"), std::string::npos) << error;
    EXPECT_NE(error.find("bad name"), std::string::npos) << error;
  }
  {
    ChannelPlacement placement = placement_with_shm(segment_name("zero"));
    placement.channels[2].type_id = 0;
    ChannelStore store;
    EXPECT_FALSE(store.init(placement, ShmRole::kCreate, nullptr));
    EXPECT_FALSE(store.initialized());
  }
  {
    ChannelPlacement placement = placement_with_shm(segment_name("slots"));
    placement.channels[0].slots = kChannelMaxSlots + 1;
    ChannelStore store;
    EXPECT_FALSE(store.init(placement, ShmRole::kCreate, &error));
    EXPECT_NE(error.find("out of range"), std::string::npos) << error;
  }
}

TEST(ChannelStore, SecondStoreAttachesToTheOwnersSegments) {
  const std::string shm_name = segment_name("attach");
  ChannelStore owner;
  std::string error;
  owner.set_first_generation(kMax - 3);
  ASSERT_TRUE(owner.init(placement_with_shm(shm_name), ShmRole::kCreate, &error)) << error;

  ChannelStore guest;
  ASSERT_TRUE(guest.init(placement_with_shm(shm_name), ShmRole::kAttach, &error)) << error;
  ChannelWriter<Other> out;
  ChannelReader<Other> in;
  ASSERT_TRUE(owner.writer("shared", out, &error)) << error;
  ASSERT_TRUE(guest.reader("shared", in, &error)) << error;
  EXPECT_NE(owner.find("shared"), guest.find("shared"));
  for (std::uint64_t v = 0; v < 6; ++v)
    out.write(Other{v, 1});  // across the wrap
  Other got{};
  for (std::uint64_t v = 0; v < 6; ++v) {
    const ReadResult r = in.read(got);
    ASSERT_TRUE(r.is_new());
    EXPECT_EQ(r.generation, kMax - 3 + v);
    EXPECT_EQ(r.missed, 0u);
    EXPECT_EQ(got.value, v);
  }
  // Local channels are per process: the guest has its own.
  EXPECT_EQ(guest.find("pose")->first_generation(), 0u);

  // A placement that disagrees with the creator's is refused, naming both sides.
  ChannelPlacement mismatched = placement_with_shm(shm_name);
  mismatched.channels[3] = spec_of("shared", type_info_of<Small>(), ChannelMode::kQueued, 16,
                                   ChannelStorage::kShm, shm_name, 6);
  ChannelStore wrong;
  EXPECT_FALSE(wrong.init(mismatched, ShmRole::kAttach, &error));
  EXPECT_NE(error.find("holds TestOther"), std::string::npos) << error;
  EXPECT_NE(error.find("wants TestSmall"), std::string::npos) << error;

  mismatched.channels[3] = spec_of("shared", type_info_of<Other>(), ChannelMode::kQueued, 64,
                                   ChannelStorage::kShm, shm_name, 6);
  EXPECT_FALSE(wrong.init(mismatched, ShmRole::kAttach, &error));
  EXPECT_NE(error.find("slot count"), std::string::npos) << error;
}

TEST(ChannelStore, BindErrorsWithoutAFileOrLineStillSayPlacement) {
  ChannelPlacement placement;
  placement.channels.push_back(
      spec_of("pose", type_info_of<Small>(), ChannelMode::kLatest, 1, ChannelStorage::kLocal));
  ChannelStore store;
  std::string error;
  ASSERT_TRUE(store.init(placement, ShmRole::kCreate, &error)) << error;
  ChannelReader<Other> wrong;
  EXPECT_FALSE(store.reader("pose", wrong, &error));
  EXPECT_EQ(error.rfind("placement: channel 'pose' carries TestSmall", 0), 0u) << error;
  EXPECT_FALSE(store.reader("nothing", wrong, &error));
  EXPECT_EQ(error.rfind("placement: no channel 'nothing' in the placement", 0), 0u) << error;
}

TEST(ChannelStore, ASecondOwnerOfTheSameSegmentsIsRefused) {
  // Two `traverse demo` runs with the same segment names: the second must not take over.
  const std::string shm_name = segment_name("owners");
  ChannelStore first;
  std::string error;
  ASSERT_TRUE(first.init(placement_with_shm(shm_name), ShmRole::kCreate, &error)) << error;
  ChannelWriter<Other> out;
  ASSERT_TRUE(first.writer("shared", out, &error)) << error;
  {
    ChannelStore second;
    EXPECT_FALSE(second.init(placement_with_shm(shm_name), ShmRole::kCreate, &error));
    EXPECT_EQ(error.rfind("test.toml:6: channel 'shared': shared memory '" + shm_name +
                              "': in use by a running process",
                          0),
              0u)
        << error;
    EXPECT_EQ(second.memory_bytes(), 0u);
  }
  // The failed store unlinked nothing: the first owner's channel is still the one attached to.
  ChannelStore guest;
  ASSERT_TRUE(guest.init(placement_with_shm(shm_name), ShmRole::kAttach, &error)) << error;
  ChannelReader<Other> in;
  ASSERT_TRUE(guest.reader("shared", in, &error)) << error;
  out.write(Other{11, 12});
  Other got{};
  ASSERT_TRUE(in.read(got).is_new());
  EXPECT_EQ(got.value, 11u);
}

TEST(ChannelStore, AttachWithoutACreatorFails) {
  ChannelStore guest;
  std::string error;
  EXPECT_FALSE(guest.init(placement_with_shm(segment_name("absent")), ShmRole::kAttach, &error));
  EXPECT_NE(error.find("cannot attach"), std::string::npos) << error;
  EXPECT_NE(error.find(std::strerror(ENOENT)), std::string::npos) << error;
  EXPECT_EQ(guest.memory_bytes(), 0u);
}

}  // namespace
}  // namespace traverse::rcs
