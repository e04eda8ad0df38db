// The background saver (issue 26 item 3; DESIGN.md sections 3 and 6; paper sections 4 and 5, the
// map memory and route kept from run to run): one thread outside every rate group writes saved
// files, so that no cycle waits for the disk (a WM2 map save is two fsyncs, about 12 ms here).
//
// A node owns a few slots, each with a buffer allocated at start-up for its largest payload. In a
// cycle it claims a slot (one compare-and-swap), encodes or copies its state into the buffer and
// commits it with a path; the thread writes it with rcs::save_file (temporary file, fsync, atomic
// rename, directory fsync) and publishes the result, which the node takes in a later cycle to
// report the save's success or failure. Nothing on the cycle path allocates, locks or waits.
//
// A busy slot (its job not yet written, or its result not yet taken) refuses a new claim and
// counts it: the caller keeps its request and tries again in a later cycle (a commanded save) or
// skips it (a periodic checkpoint; the next period writes a newer one). One buffer per slot is
// enough for that, where "newest wins" would need a second buffer per slot, since the thread may
// be reading the first.
// See docs/executive.md, "The background saver".
#pragma once

#include <pthread.h>
#include <semaphore.h>

#include <array>
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <string_view>

#include "firmware_like/rcs/saved_file.hpp"
#include "firmware_like/rcs/time.hpp"

namespace traverse::rcs {

constexpr int kSaverMaxSlots = 8;
// How long the destructor lets pending jobs finish before it leaves them (a disk that hangs must
// not hang the shut-down).
constexpr Nanos kSaverStopWait = 5 * kNanosPerSecond;

// Which slot: returned by add_slot, -1 when none was given.
struct SaverSlot {
  int index = -1;
  bool valid() const { return index >= 0; }
};

enum class SaveSubmit : std::uint8_t {
  kQueued = 0,       // the thread will write it; take_result() gives the outcome later
  kBusy = 1,         // the slot's previous job is not written yet (counted as refused)
  kTooLarge = 2,     // more than the slot's buffer
  kPathTooLong = 3,  // longer than kSavedMaxPath
  kNoSlot = 4,       // an invalid slot, or commit without a claim
};
const char* to_string(SaveSubmit submit);

// Per slot, since start-up (readable from any thread; exact once the saver is flushed).
struct SaverSlotCounters {
  std::uint64_t queued = 0;
  std::uint64_t refused_busy = 0;
  std::uint64_t written = 0;
  std::uint64_t failed = 0;
};

class BackgroundSaver {
 public:
  BackgroundSaver();
  // Flushes (at most kSaverStopWait) and stops the thread.
  ~BackgroundSaver();
  BackgroundSaver(const BackgroundSaver&) = delete;
  BackgroundSaver& operator=(const BackgroundSaver&) = delete;

  // Start-up, before start(): a slot named `name` (for messages) whose buffer holds `capacity`
  // bytes, allocated here. Invalid when kSaverMaxSlots are taken or the thread runs already.
  SaverSlot add_slot(const char* name, std::size_t capacity);
  // Start-up: creates the thread (SCHED_OTHER whatever the caller's policy: it must never take
  // the CPU from a rate group). False with `error` when the thread cannot be created.
  bool start(std::string& error);
  bool running() const { return thread_running_; }

  // Cycle path, each slot used by one thread only (its owner: claim, commit, take_result).
  //
  // The slot's buffer to fill, or an empty span when the slot is busy (counted as refused).
  // A claimed slot must be committed or released before it can be claimed again.
  std::span<std::byte> claim(SaverSlot slot);
  // Hands the first `length` bytes of the claimed buffer to the thread, to be saved at `path`
  // with save_file's header. On anything but kQueued the slot is released.
  SaveSubmit commit(SaverSlot slot, std::string_view path, SavedKind kind,
                    std::uint16_t payload_version, std::size_t length);
  // Gives a claimed slot back unsubmitted (the encoding failed).
  void release(SaverSlot slot);
  // claim + copy of `parts` back to back + commit.
  SaveSubmit submit(SaverSlot slot, std::string_view path, SavedKind kind,
                    std::uint16_t payload_version,
                    std::span<const std::span<const std::byte>> parts);
  // True once per finished job, with its result in `out`; taking the result frees the slot, so no
  // result is ever passed over. Call it every cycle.
  bool take_result(SaverSlot slot, SavedResult& out);
  // Claimed, queued, being written, or written with its result not taken yet.
  bool busy(SaverSlot slot) const;
  SaverSlotCounters counters(SaverSlot slot) const;
  const char* slot_name(SaverSlot slot) const;
  std::size_t capacity(SaverSlot slot) const;

  // End of a run or shut-down (never in a cycle): waits until every job queued before the call is
  // written, at most `timeout`. False on timeout, or when jobs are queued and the thread is not
  // running.
  bool flush(Nanos timeout);
  // flush(timeout), then ends the thread. When the flush times out (a disk that hangs), the
  // thread is left to finish its jobs detached, freeing its slots when it ends, and false is
  // returned. Final: the saver takes no jobs after it.
  bool stop(Nanos timeout);

 private:
  // A slot's life: kFree -> (owner: claim) kClaimed -> (commit) kQueued -> (thread) kWriting ->
  // kDone -> (owner: take_result) kFree.
  enum State : std::uint8_t { kFree = 0, kClaimed = 1, kQueued = 2, kWriting = 3, kDone = 4 };

  struct Slot {
    std::array<char, 32> name{};
    std::unique_ptr<std::byte[]> buffer;
    std::size_t capacity = 0;
    std::atomic<std::uint8_t> state{kFree};
    // The job, written by the owner before kQueued, read by the thread while kWriting.
    std::array<char, kSavedMaxPath + 1> path{};
    std::size_t path_length = 0;
    SavedKind kind = SavedKind::kMapMemory;
    std::uint16_t payload_version = 0;
    std::size_t length = 0;
    // Written by the thread while kWriting; read by the owner while kDone.
    SavedResult result;
    std::atomic<std::uint64_t> queued{0};
    std::atomic<std::uint64_t> refused_busy{0};
    std::atomic<std::uint64_t> written{0};
    std::atomic<std::uint64_t> failed{0};
  };

  // Everything the thread touches, so that a thread left behind by stop() keeps it alive.
  struct Shared {
    std::array<Slot, kSaverMaxSlots> slots;
    int slot_count = 0;
    sem_t wake;
    std::atomic<bool> stop{false};
    // Set by a stop() that timed out: the thread frees this when it ends.
    std::atomic<bool> orphaned{false};
    std::atomic<std::uint64_t> jobs_queued{0};
    std::mutex done_mutex;  // never taken on a cycle path: the thread and flush() only
    std::condition_variable done_cv;
    std::uint64_t jobs_finished = 0;  // under done_mutex
  };

  Slot* slot_of(SaverSlot slot) const;
  static void* thread_entry(void* shared);
  static void run(Shared& shared);

  std::unique_ptr<Shared> shared_;
  pthread_t thread_{};
  bool thread_running_ = false;
};

}  // namespace traverse::rcs
