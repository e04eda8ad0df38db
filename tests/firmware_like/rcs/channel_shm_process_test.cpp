// Channels across processes: the parent creates shm channels through a ChannelStore, a forked
// child attaches to them by name through its own store, and the two exchange 100,000 checksummed
// messages per run (queued: every one must arrive, in order; latest: the reader's accounting
// must add up). Then segment ownership across processes: a live owner is never taken over, a dead
// owner's segments are replaced. Segment names carry the pid so parallel runs never collide.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdint>
#include <limits>
#include <string>
#include <thread>

#include "firmware_like/rcs/channel.hpp"
#include "firmware_like/rcs/channel_store.hpp"
#include "firmware_like/rcs/shm_segment.hpp"

namespace traverse::rcs {
namespace {

constexpr std::uint64_t kMax = std::numeric_limits<std::uint64_t>::max();
constexpr std::uint64_t kMessages = 100000;
constexpr std::uint64_t kFirst = kMax - kMessages / 2;  // both runs cross the 64-bit wrap
constexpr std::uint32_t kQueueSlots = 64;
constexpr std::uint64_t kWindow = 48;  // writer stays this close to the reader's last ack
constexpr std::uint64_t kAckEvery = 8;
constexpr auto kDeadline = std::chrono::seconds(90);

constexpr std::uint64_t mix(std::uint64_t x) {  // splitmix64 finaliser
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

struct Payload {  // 256 bytes, self-checking
  static constexpr std::uint16_t kTypeId = 9201;
  static constexpr const char* kTypeName = "TestPayload";
  std::uint64_t counter;
  std::array<std::uint64_t, 30> words;
  std::uint64_t checksum;

  void fill(std::uint64_t n) {
    counter = n;
    std::uint64_t sum = mix(n);
    for (std::size_t i = 0; i < words.size(); ++i) {
      words[i] = mix(n * 0x100000001b3ULL + i);
      sum = mix(sum ^ words[i]);
    }
    checksum = sum;
  }
  bool intact() const {
    std::uint64_t sum = mix(counter);
    for (std::size_t i = 0; i < words.size(); ++i) {
      if (words[i] != mix(counter * 0x100000001b3ULL + i))
        return false;
      sum = mix(sum ^ words[i]);
    }
    return sum == checksum;
  }
};
static_assert(sizeof(Payload) == 256);

struct Ack {
  static constexpr std::uint16_t kTypeId = 9202;
  static constexpr const char* kTypeName = "TestAck";
  std::uint64_t received;
};

struct Tally {  // the child's findings, posted back before it exits
  static constexpr std::uint16_t kTypeId = 9203;
  static constexpr const char* kTypeName = "TestTally";
  std::uint64_t reads;
  std::uint64_t missed;
  std::uint64_t torn;
  std::uint64_t wrong_generation;
  std::uint64_t out_of_order;
  std::uint64_t bad_missed;
};

ChannelSpec shm_spec(const char* name, const MessageTypeInfo& type, ChannelMode mode,
                     std::uint32_t slots, const std::string& endpoint) {
  ChannelSpec spec;
  spec.name = name;
  spec.type_name = type.name;
  spec.type_id = type.id;
  spec.message_size = type.size;
  spec.mode = mode;
  spec.slots = slots;
  spec.storage = ChannelStorage::kShm;
  spec.endpoint = endpoint;
  return spec;
}

ChannelPlacement placement() {
  const std::string prefix = "/traverse.shm_process_test." + std::to_string(getpid()) + ".";
  ChannelPlacement p;
  p.source_file = "shm_process_test";
  p.channels.push_back(shm_spec("queued", type_info_of<Payload>(), ChannelMode::kQueued,
                                kQueueSlots, prefix + "queued"));
  p.channels.push_back(
      shm_spec("latest", type_info_of<Payload>(), ChannelMode::kLatest, 2, prefix + "latest"));
  p.channels.push_back(
      shm_spec("ack", type_info_of<Ack>(), ChannelMode::kLatest, 2, prefix + "ack"));
  p.channels.push_back(
      shm_spec("tally", type_info_of<Tally>(), ChannelMode::kLatest, 2, prefix + "tally"));
  return p;
}

bool past(std::chrono::steady_clock::time_point start) {
  return std::chrono::steady_clock::now() - start > kDeadline;
}

// Counts a delivered message into the tally; `next` is the generation expected next.
void check(const Payload& m, const ReadResult& r, std::uint64_t& next, Tally& tally) {
  ++tally.reads;
  tally.missed += r.missed;
  if (!m.intact())
    ++tally.torn;
  if (m.counter != r.generation - kFirst)
    ++tally.wrong_generation;
  if (r.generation - kFirst < next - kFirst)
    ++tally.out_of_order;
  if (r.missed != r.generation - next)
    ++tally.bad_missed;
  next = r.generation + 1;
}

// Child of the queued run: attaches by name, reads and checks every message, acks progress.
[[noreturn]] void queued_child(const ChannelPlacement& p) {
  ChannelStore store;
  ChannelReader<Payload> in;
  ChannelWriter<Ack> ack;
  ChannelWriter<Tally> tally_out;
  if (!store.init(p, ShmRole::kAttach, nullptr) || !store.reader("queued", in, nullptr) ||
      !store.writer("ack", ack, nullptr) || !store.writer("tally", tally_out, nullptr)) {
    _exit(10);
  }
  Tally tally{};
  Payload m{};
  std::uint64_t next = kFirst;
  const auto start = std::chrono::steady_clock::now();
  while (tally.reads + tally.missed < kMessages) {
    const ReadResult r = in.read(m);
    if (!r.is_new()) {
      if (past(start))
        _exit(11);
      std::this_thread::yield();
      continue;
    }
    check(m, r, next, tally);
    if (tally.reads % kAckEvery == 0)
      ack.write(Ack{tally.reads});
  }
  ack.write(Ack{tally.reads});
  tally_out.write(tally);
  _exit(0);
}

// Child of the latest run: attaches by name and writes every message flat out.
[[noreturn]] void latest_child(const ChannelPlacement& p) {
  ChannelStore store;
  ChannelWriter<Payload> out;
  if (!store.init(p, ShmRole::kAttach, nullptr) || !store.writer("latest", out, nullptr)) {
    _exit(20);
  }
  Payload m{};
  for (std::uint64_t n = 0; n < kMessages; ++n) {
    m.fill(n);
    out.write(m);
    if (n % 256 == 0)
      std::this_thread::yield();
  }
  _exit(0);
}

int wait_for(pid_t child) {
  int status = 0;
  if (waitpid(child, &status, 0) != child)
    return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// Every segment of the placement is gone (the creating store unlinks them when destroyed).
void expect_segments_removed(const ChannelPlacement& p) {
  for (const ChannelSpec& spec : p.channels) {
    ShmSegment segment;
    EXPECT_EQ(ShmSegment::attach(spec.endpoint, 0, segment).error, ShmError::kNotFound)
        << spec.endpoint;
  }
}

TEST(ChannelShmProcess, QueuedDeliversEveryMessageToTheOtherProcess) {
  const ChannelPlacement p = placement();
  {
    ChannelStore store;
    store.set_first_generation(kFirst);
    std::string error;
    ASSERT_TRUE(store.init(p, ShmRole::kCreate, &error)) << error;
    ChannelWriter<Payload> out;
    ChannelReader<Ack> acks;
    ChannelReader<Tally> tallies;
    ASSERT_TRUE(store.writer("queued", out, &error)) << error;
    ASSERT_TRUE(store.reader("ack", acks, &error)) << error;
    ASSERT_TRUE(store.reader("tally", tallies, &error)) << error;

    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0)
      queued_child(p);

    // Test-level flow control through the ack channel; the channel writer itself never waits.
    Payload m{};
    Ack ack{0};
    bool timed_out = false;
    const auto start = std::chrono::steady_clock::now();
    for (std::uint64_t n = 0; n < kMessages && !timed_out; ++n) {
      while (n - ack.received >= kWindow) {
        if (!acks.read(ack).is_new())
          std::this_thread::yield();
        if (past(start)) {
          timed_out = true;
          break;
        }
      }
      m.fill(n);
      out.write(m);
    }
    const int exit_code = wait_for(child);
    EXPECT_FALSE(timed_out);
    ASSERT_EQ(exit_code, 0) << "child failed (10: attach, 11: timed out)";
    EXPECT_EQ(out.generation(), kFirst + kMessages);

    Tally tally{};
    ASSERT_TRUE(tallies.read(tally).is_new()) << "the child posts its tally before exiting";
    EXPECT_EQ(tally.reads, kMessages) << "flow-controlled: every message arrives";
    EXPECT_EQ(tally.missed, 0u);
    EXPECT_EQ(tally.torn, 0u);
    EXPECT_EQ(tally.wrong_generation, 0u);
    EXPECT_EQ(tally.out_of_order, 0u);
    EXPECT_EQ(tally.bad_missed, 0u);
    ASSERT_TRUE(acks.read(ack).is_new() || ack.received == kMessages);
    EXPECT_EQ(ack.received, kMessages);
  }
  expect_segments_removed(p);
}

TEST(ChannelShmProcess, LatestReaderAccountsForEveryGeneration) {
  const ChannelPlacement p = placement();
  {
    ChannelStore store;
    store.set_first_generation(kFirst);
    std::string error;
    ASSERT_TRUE(store.init(p, ShmRole::kCreate, &error)) << error;
    ChannelReader<Payload> in;
    ASSERT_TRUE(store.reader("latest", in, &error)) << error;

    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0)
      latest_child(p);

    Tally tally{};
    Payload m{};
    std::uint64_t next = kFirst;
    std::uint64_t busy = 0;
    const std::uint64_t last = kFirst + kMessages - 1;
    const auto start = std::chrono::steady_clock::now();
    bool timed_out = false;
    while (next != last + 1) {
      const ReadResult r = in.read(m);
      if (r.status == ReadStatus::kBusy)
        ++busy;
      if (!r.is_new()) {
        if (past(start)) {
          timed_out = true;
          break;
        }
        std::this_thread::yield();
        continue;
      }
      check(m, r, next, tally);
    }
    const int exit_code = wait_for(child);
    EXPECT_FALSE(timed_out);
    ASSERT_EQ(exit_code, 0) << "child failed (20: attach)";
    EXPECT_EQ(tally.torn, 0u);
    EXPECT_EQ(tally.wrong_generation, 0u);
    EXPECT_EQ(tally.out_of_order, 0u);
    EXPECT_EQ(tally.bad_missed, 0u);
    EXPECT_EQ(tally.reads + tally.missed, kMessages) << "each generation read or missed once";
    EXPECT_GT(tally.reads, 0u);
    EXPECT_EQ(m.counter, kMessages - 1) << "the reader ends on the newest message";
    ::testing::Test::RecordProperty("latest_reads", std::to_string(tally.reads));
    ::testing::Test::RecordProperty("latest_busy", std::to_string(busy));
  }
  expect_segments_removed(p);
}

// Child exit codes for the ownership tests: 0 is success, anything else says what went wrong.
constexpr int kChildTookOver = 30;      // a second owner was not refused
constexpr int kChildWrongMessage = 31;  // refused, but the message does not say why
constexpr int kChildCannotAttach = 32;  // the owner's segments are gone
constexpr int kChildCannotCreate = 33;

bool says_in_use(const std::string& error, const std::string& endpoint) {
  return error.find("shared memory '" + endpoint + "': in use by a running process") !=
         std::string::npos;
}

TEST(ChannelShmProcess, AnotherProcessCannotTakeOverALiveOwnersSegments) {
  const ChannelPlacement p = placement();
  {
    ChannelStore store;
    std::string error;
    ASSERT_TRUE(store.init(p, ShmRole::kCreate, &error)) << error;
    ChannelWriter<Ack> out;
    ASSERT_TRUE(store.writer("ack", out, &error)) << error;

    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      // The child shares the parent's locked descriptors through fork; its own shm_open is a new
      // open file description, so the parent's lock still refuses it.
      ChannelStore usurper;
      std::string why;
      if (usurper.init(p, ShmRole::kCreate, &why))
        _exit(kChildTookOver);
      if (!says_in_use(why, p.channels[0].endpoint))
        _exit(kChildWrongMessage);
      ChannelStore guest;
      ChannelReader<Ack> in;
      if (!guest.init(p, ShmRole::kAttach, nullptr) || !guest.reader("ack", in, nullptr))
        _exit(kChildCannotAttach);
      _exit(0);
    }
    EXPECT_EQ(wait_for(child), 0) << "30: took over, 31: message, 32: segments gone";

    // Still the parent's channels, and still attachable.
    ChannelStore guest;
    ASSERT_TRUE(guest.init(p, ShmRole::kAttach, &error)) << error;
    ChannelReader<Ack> in;
    ASSERT_TRUE(guest.reader("ack", in, &error)) << error;
    out.write(Ack{77});
    Ack got{};
    ASSERT_TRUE(in.read(got).is_new());
    EXPECT_EQ(got.received, 77u);
  }
  expect_segments_removed(p);
}

TEST(ChannelShmProcess, ADeadOwnersSegmentsAreReplaced) {
  const ChannelPlacement p = placement();
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ChannelStore store;  // never destroyed: _exit leaves every segment behind, as a crash would
    if (!store.init(p, ShmRole::kCreate, nullptr))
      _exit(kChildCannotCreate);
    ChannelWriter<Ack> out;
    if (!store.writer("ack", out, nullptr))
      _exit(kChildCannotCreate);
    out.write(Ack{5});
    _exit(0);
  }
  ASSERT_EQ(wait_for(child), 0) << "33: the child could not create";
  {
    ChannelStore leftover;
    std::string error;
    ASSERT_TRUE(leftover.init(p, ShmRole::kAttach, &error)) << "left behind: " << error;
  }
  {
    ChannelStore store;
    std::string error;
    ASSERT_TRUE(store.init(p, ShmRole::kCreate, &error)) << error;  // its owner is gone
    ChannelReader<Ack> in;
    ASSERT_TRUE(store.reader("ack", in, &error)) << error;
    Ack got{};
    EXPECT_EQ(in.read(got).status, ReadStatus::kNoNew) << "fresh segments, not the dead owner's";
  }
  expect_segments_removed(p);
}

TEST(ChannelShmProcess, AForkedChildReleasingOwnershipLeavesTheParentOwner) {
  const std::string name = "/traverse.shm_process_test." + std::to_string(getpid()) + ".release";
  {
    ShmSegment owner;
    const ShmStatus status = ShmSegment::create(name, 4096, ShmCreateMode::kExclusive, owner);
    ASSERT_TRUE(status.ok()) << status.message;
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      // The child's copy shares the parent's open file description: releasing it must close
      // only the child's descriptor, not unlock the parent's segment.
      owner.release_ownership();
      ShmSegment usurper;
      const ShmStatus taken = ShmSegment::create(name, 4096, ShmCreateMode::kReplaceStale, usurper);
      if (taken.ok())
        _exit(kChildTookOver);
      if (taken.error != ShmError::kInUse || !says_in_use(taken.message, name))
        _exit(kChildWrongMessage);
      _exit(0);
    }
    EXPECT_EQ(wait_for(child), 0) << "30: took over, 31: message";
    ShmSegment guest;
    EXPECT_TRUE(ShmSegment::attach(name, 4096, guest).ok());
    EXPECT_TRUE(owner.owner());
  }
  EXPECT_FALSE(ShmSegment::remove(name)) << "the parent unlinked it";
}

}  // namespace
}  // namespace traverse::rcs
