// Camera capture in its own thread, one per eye (issue 26 item 3, "nothing blocking inside a
// cycle"; DESIGN.md section 3: bounded time; section 5: loss of an input is detected and the
// controller degrades rather than crashes). ThreadedFrameSource wraps any FrameSource (V4L2, the
// shared-memory frames of traverse-sim, a recording): its thread grabs into a preallocated triple
// buffer, and grab() on the SP1 cycle only takes the newest complete pair, never blocking or
// waiting. A pair the thread publishes before SP1 took the previous one overwrites it and is
// counted as dropped. When the source fails persistently (a device unplugged, the shm writer gone)
// the thread closes it and reopens it with exponential backoff, reporting each step by name;
// SP1 sees "no frame" meanwhile. The reopen goes through FrameSource::reopen(), which reuses the
// buffers of the first open and reports into a fixed buffer, so a device lost and back after
// start-up costs no allocation (section 3). OpenCV-free: builds on every board. docs/camera.md
// "Capture thread".
#pragma once

#include <pthread.h>

#include <atomic>
#include <cstdint>
#include <string>

#include "drivers/camera/frame.hpp"
#include "drivers/camera/frame_source.hpp"
#include "firmware_like/rcs/time.hpp"

namespace traverse::drivers::camera {

struct CaptureOptions {
  // What the consumer expects. Width 0 takes the source's format at the first open; it must be
  // given when the thread may start before the source exists (start_without_source).
  ImageFormat format;
  // open() succeeds when the source cannot be opened yet (a USB camera plugged in later,
  // traverse-sim started after the controller): the thread keeps trying with backoff.
  bool start_without_source = false;
  // A source that keeps failing is closed and reopened: this many errors in a row, or no pair
  // for this long (0: never), or the end of the stream when reopen_at_end (shm: the writer
  // closed; false for a recording that should simply stop).
  int errors_before_reopen = 5;
  rcs::Nanos silence_before_reopen = 3 * rcs::kNanosPerSecond;
  bool reopen_at_end = true;
  // Reopen attempts wait backoff_first, then twice as long after every failed attempt, at most
  // backoff_max.
  rcs::Nanos backoff_first = 100 * rcs::kNanosPerMilli;
  rcs::Nanos backoff_max = 2 * rcs::kNanosPerSecond;
  // How long the thread sleeps after "nothing new" or an error before asking the source again.
  rcs::Nanos poll_interval = 2 * rcs::kNanosPerMilli;
  // State changes are reported here, one line each, named ("sp1_left camera: ..."); -1: silent.
  int report_fd = 2;
};

enum class CaptureState : std::uint8_t {
  kStopped,    // not started, or closed
  kStreaming,  // the source is open
  kLost,       // the source failed or is absent; the thread is reopening it
  kEnded,      // the source ended and is not reopened (a recording without loop)
};
const char* to_string(CaptureState state);

// A snapshot of the thread's counters; any thread may take one.
struct CaptureStats {
  std::uint64_t published = 0;        // pairs the thread put in the handoff
  std::uint64_t taken = 0;            // pairs grab() delivered
  std::uint64_t overwritten = 0;      // published pairs replaced before grab() took them
  std::uint64_t source_errors = 0;    // kError results of the source (its own drops)
  std::uint64_t losses = 0;           // times the source was given up and closed
  std::uint64_t reopen_attempts = 0;  // reopen() calls after a loss or an absent start
  std::uint64_t reopens = 0;          // of which succeeded
  CaptureState state = CaptureState::kStopped;
};

class ThreadedFrameSource final : public FrameSource {
 public:
  // `name` (e.g. "sp1_left camera") prefixes every report; `source` must outlive this object and
  // is used by the capture thread only, from open() to close().
  ThreadedFrameSource(std::string name, FrameSource& source, CaptureOptions options = {});
  ~ThreadedFrameSource() override;
  ThreadedFrameSource(const ThreadedFrameSource&) = delete;
  ThreadedFrameSource& operator=(const ThreadedFrameSource&) = delete;

  // Start-up: opens the source (or, with start_without_source, accepts that it is absent), takes
  // the three handoff slots and starts the thread. Errors name this source and the device.
  bool open(OpenError& error) override;
  // Cycle path, any one consumer thread: the newest pair published since the last grab (kFrame),
  // or kNone. kEnd once the source ended for good and its last pair was taken. Copies the pair
  // into `out`; never blocks, waits or allocates.
  GrabResult grab(StereoFrame& out) override;
  // Stops and joins the thread, then closes the source.
  void close() override;

  const ImageFormat& format() const override { return format_; }
  // frames = pairs taken, dropped = overwritten + the source's own errors (the consumer's view,
  // updated by grab()).
  const FrameCounters& counters() const override { return counters_; }
  CaptureStats stats() const;
  const std::string& name() const { return name_; }

 private:
  static void* thread_entry(void* self);
  void run();
  bool try_open(const char* why);
  void lose(const char* reason);
  void report(const char* format, ...) const __attribute__((format(printf, 2, 3)));

  // Handoff word: the index of the middle slot, and kFresh while it holds a pair not yet taken.
  static constexpr std::uint32_t kFresh = 4;
  static constexpr std::uint32_t kIndexMask = 3;

  std::string name_;
  FrameSource* source_;
  CaptureOptions options_;
  ImageFormat format_;
  FrameRing slots_;  // three pairs: the thread's back slot, the middle, the consumer's front
  std::atomic<std::uint32_t> middle_{1};
  std::uint32_t back_ = 0;   // the thread's
  std::uint32_t front_ = 2;  // the consumer's
  pthread_t thread_{};
  bool thread_running_ = false;
  std::atomic<bool> stop_{false};
  bool open_ = false;  // the owner's: between a successful open() and close()

  // Capture thread only.
  bool source_open_ = false;
  int errors_in_row_ = 0;
  int attempts_since_loss_ = 0;  // numbers the reports of one recovery
  rcs::Nanos last_pair_at_ = 0;
  rcs::Nanos next_attempt_at_ = 0;
  rcs::Nanos backoff_ = 0;

  // Written by the capture thread, read by anyone.
  std::atomic<std::uint64_t> published_{0};
  std::atomic<std::uint64_t> overwritten_{0};
  std::atomic<std::uint64_t> source_errors_{0};
  std::atomic<std::uint64_t> losses_{0};
  std::atomic<std::uint64_t> reopen_attempts_{0};
  std::atomic<std::uint64_t> reopens_{0};
  std::atomic<CaptureState> state_{CaptureState::kStopped};

  // The consumer's.
  std::atomic<std::uint64_t> taken_{0};
  FrameCounters counters_;
};

}  // namespace traverse::drivers::camera
