// The background saver: a job written by the thread is byte for byte what save_file writes in
// the caller's thread, and its result comes back once; a busy slot refuses and counts; a failed
// write is reported with its message; flush and stop are bounded (a write that hangs in the kernel
// does not hang the shut-down); claiming, committing and taking results allocate nothing after
// start; two owners on two slots run against the thread (ThreadSanitizer runs this test); a file
// damaged by a crash mid-write is never trusted and a new save replaces it.
#include "firmware_like/rcs/background_saver.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

#include "tests/support/alloc_guard.hpp"
#include "tests/support/temp_dir.hpp"

namespace traverse::rcs {
namespace {

constexpr Nanos kWait = 10 * kNanosPerSecond;

std::vector<std::byte> pattern(std::size_t n, unsigned seed) {
  std::vector<std::byte> v(n);
  for (std::size_t i = 0; i < n; ++i)
    v[i] = static_cast<std::byte>((i * 37u + seed) & 0xFFu);
  return v;
}

std::vector<char> read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

SaveSubmit submit_one(BackgroundSaver& saver, SaverSlot slot, const std::string& path,
                      std::span<const std::byte> payload) {
  const std::span<const std::byte> parts[] = {payload};
  return saver.submit(slot, path, SavedKind::kRoute, 2, parts);
}

// Polls as a node would, one cycle at a time, until the slot's result arrives.
SavedResult wait_result(BackgroundSaver& saver, SaverSlot slot) {
  SavedResult r;
  for (int i = 0; i < 10000; ++i) {
    if (saver.take_result(slot, r))
      return r;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ADD_FAILURE() << "no result from slot " << saver.slot_name(slot);
  return r;
}

TEST(BackgroundSaver, WritesWhatSaveFileWritesAndReportsOnce) {
  test::TempDir dir;
  BackgroundSaver saver;
  const SaverSlot slot = saver.add_slot("route", 4096);
  ASSERT_TRUE(slot.valid());
  std::string error;
  ASSERT_TRUE(saver.start(error)) << error;

  const auto payload = pattern(1000, 5);
  const std::string path = (dir.path() / "bg.trvs").string();
  const std::string reference = (dir.path() / "sync.trvs").string();
  ASSERT_EQ(submit_one(saver, slot, path, payload), SaveSubmit::kQueued);
  const SavedResult r = wait_result(saver, slot);
  ASSERT_TRUE(r.ok()) << r.what();
  SavedResult again;
  EXPECT_FALSE(saver.take_result(slot, again)) << "a result is taken once";

  ASSERT_TRUE(save_file(reference, SavedKind::kRoute, 2, payload).ok());
  EXPECT_EQ(read_all(path), read_all(reference));
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  std::array<std::byte, 4096> back{};
  const SavedResult loaded = load_file(path, SavedKind::kRoute, 2, back);
  ASSERT_TRUE(loaded.ok()) << loaded.what();
  EXPECT_EQ(loaded.payload_length, 1000u);

  const SaverSlotCounters c = saver.counters(slot);
  EXPECT_EQ(c.queued, 1u);
  EXPECT_EQ(c.written, 1u);
  EXPECT_EQ(c.failed, 0u);
  EXPECT_EQ(c.refused_busy, 0u);
}

TEST(BackgroundSaver, ClaimEncodeCommitWritesTheBufferAsFilled) {
  test::TempDir dir;
  BackgroundSaver saver;
  const SaverSlot slot = saver.add_slot("map", 256);
  std::string error;
  ASSERT_TRUE(saver.start(error)) << error;
  const std::span<std::byte> buffer = saver.claim(slot);
  ASSERT_EQ(buffer.size(), 256u);
  for (std::size_t i = 0; i < 40; ++i)
    buffer[i] = static_cast<std::byte>(i);
  const std::string path = (dir.path() / "m.trvs").string();
  ASSERT_EQ(saver.commit(slot, path, SavedKind::kMapMemory, 1, 40), SaveSubmit::kQueued);
  ASSERT_TRUE(wait_result(saver, slot).ok());
  std::array<std::byte, 256> back{};
  const SavedResult loaded = load_file(path, SavedKind::kMapMemory, 1, back);
  ASSERT_TRUE(loaded.ok()) << loaded.what();
  ASSERT_EQ(loaded.payload_length, 40u);
  for (std::size_t i = 0; i < 40; ++i)
    EXPECT_EQ(back[i], static_cast<std::byte>(i));
}

TEST(BackgroundSaver, ABusySlotRefusesAndCountsUntilItsJobIsWritten) {
  test::TempDir dir;
  BackgroundSaver saver;
  const SaverSlot a = saver.add_slot("a", 64);
  const SaverSlot b = saver.add_slot("b", 64);
  const auto payload = pattern(64, 1);
  const std::string path_a = (dir.path() / "a.trvs").string();
  // Not started yet: the job stays queued, so the slot is busy for as long as we look.
  ASSERT_EQ(submit_one(saver, a, path_a, payload), SaveSubmit::kQueued);
  EXPECT_TRUE(saver.busy(a));
  EXPECT_EQ(submit_one(saver, a, path_a, payload), SaveSubmit::kBusy);
  EXPECT_TRUE(saver.claim(a).empty());
  EXPECT_EQ(saver.counters(a).refused_busy, 2u);
  SavedResult none;
  EXPECT_FALSE(saver.take_result(a, none)) << "nothing written yet";
  // The other slot is independent.
  EXPECT_FALSE(saver.busy(b));
  EXPECT_FALSE(saver.claim(b).empty());
  EXPECT_TRUE(saver.claim(b).empty()) << "claimed and not committed is busy too";
  saver.release(b);
  EXPECT_FALSE(saver.busy(b));
  // Queued with no thread: flush cannot finish, and says so at once.
  EXPECT_FALSE(saver.flush(kNanosPerMilli));

  std::string error;
  ASSERT_TRUE(saver.start(error)) << error;
  ASSERT_TRUE(saver.flush(kWait));
  EXPECT_TRUE(saver.busy(a)) << "written, but busy until its result is taken";
  EXPECT_EQ(submit_one(saver, a, path_a, payload), SaveSubmit::kBusy);
  SavedResult r;
  ASSERT_TRUE(saver.take_result(a, r));
  EXPECT_TRUE(r.ok()) << r.what();
  EXPECT_FALSE(saver.busy(a));
  EXPECT_EQ(submit_one(saver, a, path_a, payload), SaveSubmit::kQueued);
  EXPECT_TRUE(saver.flush(kWait));
  EXPECT_EQ(saver.counters(a).written, 2u);
}

TEST(BackgroundSaver, RefusesWhatDoesNotFitAndReleasesTheSlot) {
  BackgroundSaver saver;
  const SaverSlot slot = saver.add_slot("small", 16);
  const auto payload = pattern(17, 2);
  EXPECT_EQ(submit_one(saver, slot, "x.trvs", payload), SaveSubmit::kTooLarge);
  EXPECT_FALSE(saver.busy(slot));
  ASSERT_FALSE(saver.claim(slot).empty());
  EXPECT_EQ(saver.commit(slot, "x.trvs", SavedKind::kRoute, 1, 17), SaveSubmit::kTooLarge);
  EXPECT_FALSE(saver.busy(slot));
  const std::string long_path(kSavedMaxPath + 1, 'p');
  EXPECT_EQ(submit_one(saver, slot, long_path, std::span(payload).first(4)),
            SaveSubmit::kPathTooLong);
  EXPECT_FALSE(saver.busy(slot));
  EXPECT_EQ(saver.commit(slot, "x.trvs", SavedKind::kRoute, 1, 1), SaveSubmit::kNoSlot)
      << "commit without a claim";
  EXPECT_EQ(submit_one(saver, SaverSlot{}, "x.trvs", payload), SaveSubmit::kNoSlot);
  EXPECT_EQ(saver.counters(slot).queued, 0u);
}

TEST(BackgroundSaver, SlotsAreFixedAtStartUp) {
  BackgroundSaver saver;
  for (int i = 0; i < kSaverMaxSlots; ++i)
    EXPECT_TRUE(saver.add_slot("s", 8).valid());
  EXPECT_FALSE(saver.add_slot("one too many", 8).valid());
  BackgroundSaver started;
  std::string error;
  ASSERT_TRUE(started.start(error)) << error;
  EXPECT_FALSE(started.add_slot("after start", 8).valid());
}

TEST(BackgroundSaver, AFailedWriteIsReportedWithTheFileAndCounted) {
  test::TempDir dir;
  BackgroundSaver saver;
  const SaverSlot slot = saver.add_slot("route", 64);
  std::string error;
  ASSERT_TRUE(saver.start(error)) << error;
  const std::string path = (dir.path() / "no_such_folder" / "r.trvs").string();
  ASSERT_EQ(submit_one(saver, slot, path, pattern(8, 3)), SaveSubmit::kQueued);
  const SavedResult r = wait_result(saver, slot);
  EXPECT_EQ(r.error, SavedError::kWriteFailed);
  EXPECT_NE(std::string(r.what()).find(path), std::string::npos) << r.what();
  EXPECT_EQ(saver.counters(slot).failed, 1u);
  EXPECT_EQ(saver.counters(slot).written, 0u);
}

TEST(BackgroundSaver, CyclesAllocateNothingAfterStart) {
  test::TempDir dir;
  BackgroundSaver saver;
  const SaverSlot slot = saver.add_slot("map", 600 * 1024);
  std::string error;
  ASSERT_TRUE(saver.start(error)) << error;
  const auto payload = pattern(512 * 1024, 9);
  const std::string path = (dir.path() / "big.trvs").string();
  int results = 0;
  // Everything a node does (submit, poll) and what the thread does (save_file), with flush
  // standing in for the cycles that pass while the thread writes.
  const std::uint64_t allocations = test::allocations_in_steady_state(1, 5, [&] {
    EXPECT_EQ(submit_one(saver, slot, path, payload), SaveSubmit::kQueued);
    EXPECT_TRUE(saver.flush(kWait));
    SavedResult r;
    if (saver.take_result(slot, r) && r.ok())
      ++results;
  });
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(results, 6);
  EXPECT_TRUE(test::allocation_counting_active());
}

TEST(BackgroundSaver, TwoOwnersAgainstTheThread) {
  test::TempDir dir;
  BackgroundSaver saver;
  const SaverSlot slots[2] = {saver.add_slot("one", 2048), saver.add_slot("two", 2048)};
  std::string error;
  ASSERT_TRUE(saver.start(error)) << error;
  constexpr int kJobs = 25;
  int ok[2] = {0, 0};
  int refused[2] = {0, 0};
  const auto owner = [&](int k) {
    const std::string path = (dir.path() / ("owner" + std::to_string(k) + ".trvs")).string();
    int submitted = 0;
    SavedResult r;
    // A 1 kHz "cycle": poll, then submit when the slot is free (a checkpoint's pattern).
    while (ok[k] < kJobs) {
      if (saver.take_result(slots[k], r)) {
        EXPECT_TRUE(r.ok()) << r.what();
        ++ok[k];
      }
      if (submitted < kJobs) {
        const auto payload = pattern(static_cast<std::size_t>(100 + submitted),
                                     static_cast<unsigned>(k * 100 + submitted));
        const std::span<const std::byte> parts[] = {payload};
        if (saver.submit(slots[k], path, SavedKind::kRoute, 1, parts) == SaveSubmit::kQueued)
          ++submitted;
        else
          ++refused[k];
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    // The last job's content is in the file.
    std::array<std::byte, 2048> back{};
    const SavedResult loaded = load_file(path, SavedKind::kRoute, 1, back);
    ASSERT_TRUE(loaded.ok()) << loaded.what();
    const auto last = pattern(100 + kJobs - 1, static_cast<unsigned>(k * 100 + kJobs - 1));
    ASSERT_EQ(loaded.payload_length, last.size());
    EXPECT_TRUE(std::equal(last.begin(), last.end(), back.begin()));
  };
  std::thread one(owner, 0), two(owner, 1);
  one.join();
  two.join();
  EXPECT_TRUE(saver.flush(kWait));
  for (int k = 0; k < 2; ++k) {
    const SaverSlotCounters c = saver.counters(slots[k]);
    EXPECT_EQ(c.queued, static_cast<std::uint64_t>(kJobs));
    EXPECT_EQ(c.written, static_cast<std::uint64_t>(kJobs));
    EXPECT_EQ(c.refused_busy, static_cast<std::uint64_t>(refused[k]));
  }
}

// A write that never finishes (the .tmp is a FIFO nobody reads, so open(2) blocks as a hung disk
// would): flush and stop give up after their bound and the shut-down goes on.
TEST(BackgroundSaver, StopIsBoundedWhenAWriteHangs) {
  test::TempDir dir;
  const std::string path = (dir.path() / "hung.trvs").string();
  const std::string fifo = path + ".tmp";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  auto saver = std::make_unique<BackgroundSaver>();
  const SaverSlot slot = saver->add_slot("hung", 64);
  std::string error;
  ASSERT_TRUE(saver->start(error)) << error;
  ASSERT_EQ(submit_one(*saver, slot, path, pattern(8, 4)), SaveSubmit::kQueued);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(saver->flush(50 * kNanosPerMilli));
  EXPECT_FALSE(saver->stop(50 * kNanosPerMilli));
  saver.reset();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(2));
  // Let the orphaned thread finish (fsync on a FIFO fails, so it removes the .tmp) and end.
  const int reader = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK);
  ASSERT_GE(reader, 0);
  for (int i = 0; i < 2000 && std::filesystem::exists(fifo); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  ::close(reader);
  EXPECT_FALSE(std::filesystem::exists(path)) << "a failed write never publishes the file";
}

// What a crash mid-write can leave: a partial .tmp beside the good file (the rename never
// happened), or, from a writer that did not replace atomically, a truncated file. Neither is
// trusted, and the next save through the saver replaces them.
TEST(BackgroundSaver, ACrashMidWriteLeavesNothingTrusted) {
  test::TempDir dir;
  BackgroundSaver saver;
  const SaverSlot slot = saver.add_slot("route", 4096);
  std::string error;
  ASSERT_TRUE(saver.start(error)) << error;
  const std::string path = (dir.path() / "r.trvs").string();
  const auto first = pattern(500, 7);
  ASSERT_EQ(submit_one(saver, slot, path, first), SaveSubmit::kQueued);
  ASSERT_TRUE(wait_result(saver, slot).ok());
  const std::vector<char> good = read_all(path);

  // The crash: half of the next file in .tmp.
  const auto second = pattern(800, 8);
  ASSERT_TRUE(save_file((dir.path() / "whole.trvs").string(), SavedKind::kRoute, 2, second).ok());
  const std::vector<char> whole = read_all((dir.path() / "whole.trvs").string());
  std::ofstream(path + ".tmp", std::ios::binary)
      .write(whole.data(), static_cast<std::streamsize>(whole.size() / 2));
  std::array<std::byte, 4096> back{};
  SavedResult loaded = load_file(path, SavedKind::kRoute, 2, back);
  ASSERT_TRUE(loaded.ok()) << loaded.what();
  EXPECT_EQ(loaded.payload_length, first.size()) << "the old file, not the half-written one";
  EXPECT_EQ(read_all(path), good);

  // The partial file itself, and a truncated file at the path, are refused.
  loaded = load_file(path + ".tmp", SavedKind::kRoute, 2, back);
  EXPECT_EQ(loaded.error, SavedError::kTruncated) << loaded.what();
  std::filesystem::copy_file(path + ".tmp", path,
                             std::filesystem::copy_options::overwrite_existing);
  loaded = load_file(path, SavedKind::kRoute, 2, back);
  EXPECT_EQ(loaded.error, SavedError::kTruncated) << loaded.what();

  // The next save replaces both.
  ASSERT_EQ(submit_one(saver, slot, path, second), SaveSubmit::kQueued);
  ASSERT_TRUE(wait_result(saver, slot).ok());
  EXPECT_EQ(read_all(path), whole);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
}

}  // namespace
}  // namespace traverse::rcs
