#include "firmware_like/rcs/background_saver.hpp"

#include <sched.h>

#include <cerrno>
#include <chrono>
#include <cstring>

#include "firmware_like/rcs/thread_start.hpp"

namespace traverse::rcs {

const char* to_string(SaveSubmit submit) {
  switch (submit) {
    case SaveSubmit::kQueued:
      return "queued";
    case SaveSubmit::kBusy:
      return "busy (the last save of this slot is still being written)";
    case SaveSubmit::kTooLarge:
      return "payload larger than the slot's buffer";
    case SaveSubmit::kPathTooLong:
      return "path too long";
    case SaveSubmit::kNoSlot:
      return "no such slot, or not claimed";
  }
  return "?";
}

BackgroundSaver::BackgroundSaver() : shared_(std::make_unique<Shared>()) {
  sem_init(&shared_->wake, 0, 0);
}

BackgroundSaver::~BackgroundSaver() {
  stop(kSaverStopWait);
  if (shared_)
    sem_destroy(&shared_->wake);
}

SaverSlot BackgroundSaver::add_slot(const char* name, std::size_t capacity) {
  if (thread_running_ || !shared_ || shared_->slot_count >= kSaverMaxSlots)
    return {};
  const int index = shared_->slot_count++;
  Slot& s = shared_->slots[static_cast<std::size_t>(index)];
  std::strncpy(s.name.data(), name, s.name.size() - 1);
  // Zero-filled here so that every page is touched at start-up, not in the first cycle's copy.
  s.buffer = std::make_unique<std::byte[]>(capacity);
  s.capacity = capacity;
  return {index};
}

bool BackgroundSaver::start(std::string& error) {
  if (thread_running_)
    return true;
  pthread_attr_t attr;
  int rc = pthread_attr_init(&attr);
  if (rc == 0) {
    // Explicit, so that a caller already raised to SCHED_FIFO does not pass it on.
    sched_param param{};
    param.sched_priority = 0;
    rc = pthread_attr_setinheritsched(&attr, PTHREAD_EXPLICIT_SCHED);
    if (rc == 0)
      rc = pthread_attr_setschedpolicy(&attr, SCHED_OTHER);
    if (rc == 0)
      rc = pthread_attr_setschedparam(&attr, &param);
    if (rc == 0)
      rc = start_thread_and_wait(thread_, &attr, &BackgroundSaver::thread_entry, shared_.get());
    pthread_attr_destroy(&attr);
  }
  if (rc != 0) {
    error = std::string("background saver: cannot create its thread: ") + std::strerror(rc);
    return false;
  }
  pthread_setname_np(thread_, "saver");
  thread_running_ = true;
  return true;
}

BackgroundSaver::Slot* BackgroundSaver::slot_of(SaverSlot slot) const {
  if (!shared_ || slot.index < 0 || slot.index >= shared_->slot_count)
    return nullptr;
  return &shared_->slots[static_cast<std::size_t>(slot.index)];
}

std::span<std::byte> BackgroundSaver::claim(SaverSlot slot) {
  Slot* s = slot_of(slot);
  if (s == nullptr)
    return {};
  std::uint8_t expected = kFree;
  if (!s->state.compare_exchange_strong(expected, kClaimed, std::memory_order_acquire,
                                        std::memory_order_relaxed)) {
    s->refused_busy.fetch_add(1, std::memory_order_relaxed);
    return {};
  }
  return {s->buffer.get(), s->capacity};
}

SaveSubmit BackgroundSaver::commit(SaverSlot slot, std::string_view path, SavedKind kind,
                                   std::uint16_t payload_version, std::size_t length) {
  Slot* s = slot_of(slot);
  if (s == nullptr || s->state.load(std::memory_order_relaxed) != kClaimed)
    return SaveSubmit::kNoSlot;
  if (length > s->capacity) {
    release(slot);
    return SaveSubmit::kTooLarge;
  }
  if (path.size() > kSavedMaxPath) {
    release(slot);
    return SaveSubmit::kPathTooLong;
  }
  std::memcpy(s->path.data(), path.data(), path.size());
  s->path[path.size()] = '\0';
  s->path_length = path.size();
  s->kind = kind;
  s->payload_version = payload_version;
  s->length = length;
  s->queued.fetch_add(1, std::memory_order_relaxed);
  shared_->jobs_queued.fetch_add(1, std::memory_order_relaxed);
  // Release: the buffer and the job above are the thread's once it sees kQueued.
  s->state.store(kQueued, std::memory_order_release);
  sem_post(&shared_->wake);  // never blocks (async-signal-safe even)
  return SaveSubmit::kQueued;
}

void BackgroundSaver::release(SaverSlot slot) {
  Slot* s = slot_of(slot);
  if (s != nullptr && s->state.load(std::memory_order_relaxed) == kClaimed)
    s->state.store(kFree, std::memory_order_release);
}

SaveSubmit BackgroundSaver::submit(SaverSlot slot, std::string_view path, SavedKind kind,
                                   std::uint16_t payload_version,
                                   std::span<const std::span<const std::byte>> parts) {
  if (slot_of(slot) == nullptr)
    return SaveSubmit::kNoSlot;
  const std::span<std::byte> buffer = claim(slot);
  if (buffer.empty())
    return SaveSubmit::kBusy;
  std::size_t length = 0;
  for (const std::span<const std::byte>& part : parts) {
    if (part.size() > buffer.size() - length) {
      release(slot);
      return SaveSubmit::kTooLarge;
    }
    if (!part.empty())
      std::memcpy(buffer.data() + length, part.data(), part.size());
    length += part.size();
  }
  return commit(slot, path, kind, payload_version, length);
}

bool BackgroundSaver::take_result(SaverSlot slot, SavedResult& out) {
  Slot* s = slot_of(slot);
  // kDone: the thread has published the result and touches the slot no more until the next
  // commit, which only this (the owner's) thread can make after freeing it here.
  if (s == nullptr || s->state.load(std::memory_order_acquire) != kDone)
    return false;
  out = s->result;
  s->state.store(kFree, std::memory_order_release);
  return true;
}

bool BackgroundSaver::busy(SaverSlot slot) const {
  const Slot* s = slot_of(slot);
  return s != nullptr && s->state.load(std::memory_order_acquire) != kFree;
}

SaverSlotCounters BackgroundSaver::counters(SaverSlot slot) const {
  const Slot* s = slot_of(slot);
  if (s == nullptr)
    return {};
  return {s->queued.load(std::memory_order_relaxed),
          s->refused_busy.load(std::memory_order_relaxed),
          s->written.load(std::memory_order_relaxed), s->failed.load(std::memory_order_relaxed)};
}

const char* BackgroundSaver::slot_name(SaverSlot slot) const {
  const Slot* s = slot_of(slot);
  return s == nullptr ? "" : s->name.data();
}

std::size_t BackgroundSaver::capacity(SaverSlot slot) const {
  const Slot* s = slot_of(slot);
  return s == nullptr ? 0 : s->capacity;
}

void* BackgroundSaver::thread_entry(void* shared) {
  mark_helper_thread();
  auto* s = static_cast<Shared*>(shared);
  run(*s);
  if (s->orphaned.load(std::memory_order_acquire)) {
    sem_destroy(&s->wake);
    delete s;
  }
  return nullptr;
}

void BackgroundSaver::run(Shared& shared) {
  for (;;) {
    while (sem_wait(&shared.wake) != 0 && errno == EINTR) {
    }
    // One post per job (and one for stop), but a pass takes every queued slot: later wake-ups
    // may find nothing, which is harmless.
    for (int i = 0; i < shared.slot_count; ++i) {
      Slot& s = shared.slots[static_cast<std::size_t>(i)];
      std::uint8_t expected = kQueued;
      if (!s.state.compare_exchange_strong(expected, kWriting, std::memory_order_acquire,
                                           std::memory_order_relaxed))
        continue;
      s.result = save_file(std::string_view(s.path.data(), s.path_length), s.kind,
                           s.payload_version, std::span<const std::byte>(s.buffer.get(), s.length));
      (s.result.ok() ? s.written : s.failed).fetch_add(1, std::memory_order_relaxed);
      s.state.store(kDone, std::memory_order_release);
      {
        const std::lock_guard<std::mutex> lock(shared.done_mutex);
        ++shared.jobs_finished;
      }
      shared.done_cv.notify_all();
    }
    // stop() flushes first; whatever was queued after that is still written before the end.
    if (shared.stop.load(std::memory_order_acquire)) {
      bool pending = false;
      for (int i = 0; i < shared.slot_count; ++i)
        pending = pending || shared.slots[static_cast<std::size_t>(i)].state.load(
                                 std::memory_order_acquire) == kQueued;
      if (!pending)
        return;
    }
  }
}

bool BackgroundSaver::flush(Nanos timeout) {
  if (!shared_)
    return false;
  Shared& s = *shared_;
  const std::uint64_t target = s.jobs_queued.load(std::memory_order_relaxed);
  std::unique_lock<std::mutex> lock(s.done_mutex);
  if (s.jobs_finished >= target)
    return true;
  if (!thread_running_)
    return false;
  return s.done_cv.wait_for(lock, std::chrono::nanoseconds(timeout),
                            [&] { return s.jobs_finished >= target; });
}

bool BackgroundSaver::stop(Nanos timeout) {
  if (!thread_running_)
    return flush(0);  // false when jobs were queued that no thread will write
  const bool flushed = flush(timeout);
  thread_running_ = false;
  if (!flushed) {
    // The thread is stuck in the disk: it keeps its slots, frees them when it ends, and the
    // shut-down goes on without it.
    shared_->orphaned.store(true, std::memory_order_release);
  }
  shared_->stop.store(true, std::memory_order_release);
  sem_post(&shared_->wake);
  if (!flushed) {
    pthread_detach(thread_);
    static_cast<void>(shared_.release());
    return false;
  }
  pthread_join(thread_, nullptr);
  return true;
}

}  // namespace traverse::rcs
