// The commanded save and the periodic checkpoint over the background saver, driven as a node's
// cycle drives them (on_command: new_command and command; always: poll; execute: take_state):
// the command's state is EXEC in its own cycle however fast the disk and DONE or ERROR in the
// cycle that takes the result; a refusal or a failed write is counted and ends the command in
// ERROR; a save commanded while the last is still being written waits for its slot; a new command
// stops a save in flight from deciding the state but not from being counted; checkpoints keep
// their schedule and are skipped while their slot is busy; nothing allocates after start-up.
#include "firmware_like/rcs/save_job.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "tests/support/alloc_guard.hpp"
#include "tests/support/temp_dir.hpp"

namespace traverse::rcs {
namespace {

constexpr Nanos kWait = 10 * kNanosPerSecond;
constexpr std::size_t kCapacity = 256;
constexpr std::uint16_t kVersion = 3;

// What a node's encoder does: copies its state into the slot's buffer; `length` 0 is "nothing to
// save".
struct Payload {
  std::array<std::byte, kCapacity> bytes{};
  std::size_t length = 0;
  int calls = 0;

  std::size_t encode(std::span<std::byte> buffer) {
    ++calls;
    std::copy_n(bytes.begin(), length, buffer.begin());
    return length;
  }
  void fill(std::size_t n, unsigned seed) {
    length = n;
    for (std::size_t i = 0; i < n; ++i)
      bytes[i] = static_cast<std::byte>((i * 13u + seed) & 0xFFu);
  }
};

std::vector<char> read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// One node cycle: a command (a save when `save`, any other verb otherwise) or none, the poll, and
// the state execute() would return. The tallies of the cycle are added into `total`.
struct Cycle {
  SaveTally total;
  NodeState state = NodeState::kExec;
};

enum class Command { kNone, kSave, kOther };

Cycle cycle(CommandedSave& job, Command command) {
  Cycle c;
  const auto add = [&c](const SaveTally& t) {
    c.total.written += t.written;
    c.total.failed += t.failed;
    c.total.command_failed = c.total.command_failed || t.command_failed;
  };
  if (command != Command::kNone)
    job.new_command();
  if (command == Command::kSave)
    add(job.command());
  add(job.poll());
  c.state = job.take_state();
  return c;
}

struct Fixture {
  test::TempDir dir;
  BackgroundSaver saver;
  Payload payload;
  CommandedSave job;
  std::string path = (dir.path() / "job.trvs").string();

  bool attach(const std::string& at) {
    return job.attach(saver, "job", kCapacity, at, SavedKind::kRoute, kVersion,
                      SaveEncoder::of<&Payload::encode>(&payload));
  }
  bool start() {
    std::string error;
    const bool ok = saver.start(error);
    EXPECT_TRUE(ok) << error;
    return ok;
  }
  // A save commanded into a missing folder and written (failed) by the thread; its result is
  // for the next cycle to take.
  void command_a_failing_save() {
    ASSERT_TRUE(attach((dir.path() / "no_such_dir" / "job.trvs").string()));
    ASSERT_TRUE(start());
    payload.fill(10, 1);
    EXPECT_EQ(cycle(job, Command::kSave).state, NodeState::kExec);
    ASSERT_TRUE(saver.flush(kWait));
  }
};

TEST(CommandedSave, IsExecInTheCommandsCycleAndDoneInTheCycleThatTakesTheResult) {
  Fixture f;
  ASSERT_TRUE(f.attach(f.path));
  ASSERT_TRUE(f.start());
  f.payload.fill(100, 7);

  f.job.new_command();
  SaveTally t = f.job.command();
  EXPECT_EQ(t.written + t.failed, 0u);
  EXPECT_TRUE(f.job.in_flight());
  // Even with the file already written, the command's own cycle takes no result.
  ASSERT_TRUE(f.saver.flush(kWait));
  t = f.job.poll();
  EXPECT_EQ(t.written, 0u);
  EXPECT_EQ(f.job.take_state(), NodeState::kExec);

  const Cycle next = cycle(f.job, Command::kNone);
  EXPECT_EQ(next.state, NodeState::kDone) << f.job.result().what();
  EXPECT_EQ(next.total.written, 1u);
  EXPECT_EQ(next.total.failed, 0u);
  EXPECT_FALSE(next.total.command_failed);
  EXPECT_FALSE(f.job.in_flight());
  EXPECT_TRUE(f.job.result().ok());
  EXPECT_EQ(cycle(f.job, Command::kNone).state, NodeState::kExec) << "DONE is returned once";

  const std::string reference = (f.dir.path() / "sync.trvs").string();
  ASSERT_TRUE(
      save_file(reference, SavedKind::kRoute, kVersion, std::span(f.payload.bytes).first(100))
          .ok());
  EXPECT_EQ(read_all(f.path), read_all(reference));
  EXPECT_EQ(f.payload.calls, 1);
}

TEST(CommandedSave, AFailedWriteEndsTheCommandInErrorAndIsCounted) {
  Fixture f;
  f.command_a_failing_save();
  const Cycle c = cycle(f.job, Command::kNone);
  EXPECT_EQ(c.state, NodeState::kError);
  EXPECT_EQ(c.total.failed, 1u);
  EXPECT_EQ(c.total.written, 0u);
  EXPECT_TRUE(c.total.command_failed);
  EXPECT_EQ(f.job.result().error, SavedError::kWriteFailed);
  EXPECT_NE(std::string(f.job.result().what()).find("no_such_dir"), std::string::npos);
}

TEST(CommandedSave, ARefusedPathFailsInTheCommandsOwnCycle) {
  Fixture f;
  const std::string long_path(kSavedMaxPath + 1, 'p');
  ASSERT_TRUE(f.attach(long_path));
  f.payload.fill(10, 1);
  const Cycle c = cycle(f.job, Command::kSave);
  EXPECT_EQ(c.state, NodeState::kError);
  EXPECT_EQ(c.total.failed, 1u);
  EXPECT_TRUE(c.total.command_failed);
  EXPECT_EQ(f.job.result().error, SavedError::kPathTooLong);
  EXPECT_NE(std::string(f.job.result().what()).find("save refused: path too long"),
            std::string::npos)
      << f.job.result().what();
  EXPECT_FALSE(f.job.in_flight());
  EXPECT_FALSE(f.saver.busy(SaverSlot{0})) << "the slot is given back";
}

TEST(CommandedSave, NothingEncodedIsARefusalAndGivesTheSlotBack) {
  Fixture f;
  ASSERT_TRUE(f.attach(f.path));
  f.payload.length = 0;
  const Cycle c = cycle(f.job, Command::kSave);
  EXPECT_EQ(c.state, NodeState::kError);
  EXPECT_EQ(c.total.failed, 1u);
  EXPECT_EQ(f.job.result().error, SavedError::kWriteFailed);
  EXPECT_NE(std::string(f.job.result().what()).find("nothing to save"), std::string::npos);
  EXPECT_FALSE(f.saver.busy(SaverSlot{0}));
  EXPECT_EQ(f.saver.counters(SaverSlot{0}).queued, 0u);
}

TEST(CommandedSave, ASaveCommandedWhileTheLastIsBeingWrittenWaitsForItsSlot) {
  Fixture f;
  ASSERT_TRUE(f.attach(f.path));  // not started: the first save stays queued
  f.payload.fill(20, 1);
  EXPECT_EQ(cycle(f.job, Command::kSave).state, NodeState::kExec);
  f.payload.fill(30, 2);
  const Cycle second = cycle(f.job, Command::kSave);
  EXPECT_EQ(second.state, NodeState::kExec);
  EXPECT_TRUE(f.job.in_flight());
  EXPECT_EQ(f.payload.calls, 1) << "the second is not encoded while the slot is busy";
  ASSERT_TRUE(f.start());
  ASSERT_TRUE(f.saver.flush(kWait));
  // Takes the first result (not this command's), then submits the second.
  const Cycle c = cycle(f.job, Command::kNone);
  EXPECT_EQ(c.total.written, 1u);
  EXPECT_EQ(c.state, NodeState::kExec);
  EXPECT_EQ(f.payload.calls, 2);
  ASSERT_TRUE(f.saver.flush(kWait));
  const Cycle done = cycle(f.job, Command::kNone);
  EXPECT_EQ(done.state, NodeState::kDone);
  EXPECT_EQ(done.total.written, 1u);
  std::array<std::byte, kCapacity> back{};
  const SavedResult loaded = load_file(f.path, SavedKind::kRoute, kVersion, back);
  ASSERT_TRUE(loaded.ok()) << loaded.what();
  EXPECT_EQ(loaded.payload_length, 30u) << "the file is the second save";
}

TEST(CommandedSave, ANewCommandEndsTheWaitButTheSaveIsStillCounted) {
  Fixture f;
  f.command_a_failing_save();
  const Cycle c = cycle(f.job, Command::kOther);
  EXPECT_EQ(c.total.failed, 1u);
  EXPECT_FALSE(c.total.command_failed) << "the failure is not the new command's";
  EXPECT_EQ(c.state, NodeState::kExec);
  EXPECT_EQ(f.job.result().error, SavedError::kWriteFailed);
}

TEST(CommandedSave, WithoutASaverItDoesNothing) {
  CommandedSave job;
  EXPECT_FALSE(job.attached());
  const Cycle c = cycle(job, Command::kSave);
  EXPECT_EQ(c.total.written + c.total.failed, 0u);
  EXPECT_EQ(c.state, NodeState::kExec);
  EXPECT_FALSE(job.in_flight());
  BackgroundSaver full;
  for (int i = 0; i < kSaverMaxSlots; ++i)
    ASSERT_TRUE(full.add_slot("s", 8).valid());
  Payload p;
  EXPECT_FALSE(job.attach(full, "none left", 8, "x.trvs", SavedKind::kRoute, 1,
                          SaveEncoder::of<&Payload::encode>(&p)));
  EXPECT_FALSE(job.attached());
}

struct PeriodicFixture {
  test::TempDir dir;
  BackgroundSaver saver;
  Payload payload;
  PeriodicSave checkpoint;
  std::string path = (dir.path() / "c.trvs.checkpoint").string();

  bool attach(double period_s, const std::string& at) {
    return checkpoint.attach(saver, "checkpoint", kCapacity, at, SavedKind::kMapMemory, kVersion,
                             period_s, SaveEncoder::of<&Payload::encode>(&payload));
  }
};

TEST(PeriodicSave, KeepsItsScheduleAndSkipsWhileItsSlotIsBusy) {
  PeriodicFixture f;
  ASSERT_TRUE(f.attach(1.0, f.path));
  f.payload.fill(50, 4);
  constexpr Nanos kS = kNanosPerSecond;
  EXPECT_FALSE(f.checkpoint.due(5 * kS)) << "the first call starts the schedule";
  EXPECT_FALSE(f.checkpoint.due(6 * kS - 1));
  ASSERT_TRUE(f.checkpoint.due(6 * kS));
  SaveTally t = f.checkpoint.submit(6 * kS + kS / 2);  // the next is a period after this
  EXPECT_EQ(t.skipped + t.failed, 0u);
  EXPECT_FALSE(f.checkpoint.due(7 * kS));
  ASSERT_TRUE(f.checkpoint.due(7 * kS + kS / 2));
  t = f.checkpoint.submit(7 * kS + kS / 2);  // no thread yet: the first is still queued
  EXPECT_EQ(t.skipped, 1u);
  EXPECT_EQ(f.payload.calls, 1);

  std::string error;
  ASSERT_TRUE(f.saver.start(error)) << error;
  ASSERT_TRUE(f.saver.flush(kWait));
  t = f.checkpoint.poll();
  EXPECT_EQ(t.written, 1u);
  EXPECT_TRUE(f.checkpoint.result().ok()) << f.checkpoint.result().what();
  EXPECT_EQ(f.checkpoint.poll().written, 0u) << "a result is taken once";
  std::array<std::byte, kCapacity> back{};
  const SavedResult loaded = load_file(f.path, SavedKind::kMapMemory, kVersion, back);
  ASSERT_TRUE(loaded.ok()) << loaded.what();
  EXPECT_EQ(loaded.payload_length, 50u);
  EXPECT_EQ(std::memcmp(back.data(), f.payload.bytes.data(), 50), 0);
}

TEST(PeriodicSave, AFailedWriteIsCountedAndNamed) {
  PeriodicFixture f;
  const std::string path = (f.dir.path() / "no_such_dir" / "c.trvs.checkpoint").string();
  ASSERT_TRUE(f.attach(0.5, path));
  std::string error;
  ASSERT_TRUE(f.saver.start(error)) << error;
  f.payload.fill(8, 1);
  EXPECT_FALSE(f.checkpoint.due(0));
  ASSERT_TRUE(f.checkpoint.due(kNanosPerSecond / 2));
  EXPECT_EQ(f.checkpoint.submit(kNanosPerSecond / 2).failed, 0u) << "queued";
  ASSERT_TRUE(f.saver.flush(kWait));
  const SaveTally t = f.checkpoint.poll();
  EXPECT_EQ(t.failed, 1u);
  EXPECT_EQ(t.written, 0u);
  EXPECT_FALSE(t.command_failed) << "a checkpoint ends no command";
  EXPECT_NE(std::string(f.checkpoint.result().what()).find("c.trvs.checkpoint"), std::string::npos);
}

TEST(PeriodicSave, NothingEncodedGivesTheSlotBackAndCountsNothing) {
  PeriodicFixture f;
  ASSERT_TRUE(f.attach(1.0, f.path));
  f.payload.length = 0;
  EXPECT_FALSE(f.checkpoint.due(0));
  ASSERT_TRUE(f.checkpoint.due(kNanosPerSecond));
  const SaveTally t = f.checkpoint.submit(kNanosPerSecond);
  EXPECT_EQ(t.written + t.failed + t.skipped, 0u);
  EXPECT_FALSE(f.saver.busy(SaverSlot{0}));
  EXPECT_FALSE(f.checkpoint.due(kNanosPerSecond)) << "the period starts again";
}

TEST(PeriodicSave, IsNeverDueWithoutAPeriodAPathOrASaver) {
  PeriodicFixture none;
  ASSERT_TRUE(none.attach(0.0, none.path));
  PeriodicFixture no_path;
  ASSERT_TRUE(no_path.attach(1.0, ""));
  PeriodicSave detached;
  for (Nanos t = 0; t < 10 * kNanosPerSecond; t += kNanosPerSecond / 5) {
    EXPECT_FALSE(none.checkpoint.due(t));
    EXPECT_FALSE(no_path.checkpoint.due(t));
    EXPECT_FALSE(detached.due(t));
  }
  EXPECT_EQ(detached.submit(0).skipped, 0u);
  EXPECT_EQ(none.payload.calls + no_path.payload.calls, 0);
}

TEST(SaveJob, TheCheckpointFileIsBesideTheFileWhenThePathFits) {
  EXPECT_EQ(checkpoint_path_for(""), "");
  EXPECT_EQ(checkpoint_path_for("maps/wm2.trvs"), "maps/wm2.trvs.checkpoint");
  const std::string longest(kSavedMaxPath - std::strlen(".checkpoint"), 'a');
  EXPECT_EQ(checkpoint_path_for(longest).size(), kSavedMaxPath);
  EXPECT_EQ(checkpoint_path_for(longest + "a"), "");
}

TEST(SaveJob, ARefusalIsReportedAsTheSavedErrorItMeans) {
  EXPECT_EQ(saved_error_of(SaveSubmit::kQueued), SavedError::kNone);
  EXPECT_EQ(saved_error_of(SaveSubmit::kPathTooLong), SavedError::kPathTooLong);
  EXPECT_EQ(saved_error_of(SaveSubmit::kTooLarge), SavedError::kWriteFailed);
  EXPECT_EQ(saved_error_of(SaveSubmit::kBusy), SavedError::kWriteFailed);
  EXPECT_EQ(saved_error_of(SaveSubmit::kNoSlot), SavedError::kWriteFailed);
}

TEST(SaveJob, CyclesAllocateNothingAfterStart) {
  ASSERT_TRUE(test::allocation_counting_active());
  Fixture f;
  PeriodicSave checkpoint;
  Payload checkpoint_payload;
  ASSERT_TRUE(f.attach(f.path));
  ASSERT_TRUE(checkpoint.attach(f.saver, "checkpoint", kCapacity, f.path + ".checkpoint",
                                SavedKind::kRoute, kVersion, 0.2,
                                SaveEncoder::of<&Payload::encode>(&checkpoint_payload)));
  ASSERT_TRUE(f.start());
  f.payload.fill(200, 3);
  checkpoint_payload.fill(120, 5);
  int i = 0;
  std::uint32_t saves = 0, checkpoints = 0;
  const auto step = [&] {
    const Nanos now = static_cast<Nanos>(i) * kNanosPerSecond / 5;
    const Cycle c = cycle(f.job, i % 4 == 1 ? Command::kSave : Command::kNone);
    saves += c.total.written;
    checkpoints += checkpoint.poll().written;
    if (checkpoint.due(now))
      static_cast<void>(checkpoint.submit(now));
    ++i;
    EXPECT_TRUE(f.saver.flush(kWait));  // the cycles that pass while the thread writes
  };
  EXPECT_EQ(test::allocations_in_steady_state(3, 20, step), 0u);
  EXPECT_GE(saves, 5u);
  EXPECT_GE(checkpoints, 20u);
}

}  // namespace
}  // namespace traverse::rcs
