// The capture thread and its triple-buffer handoff (capture_thread.hpp).
//
// Handoff: three slots; the thread owns `back_`, the consumer owns `front_`, and `middle_` holds
// the third index plus kFresh. The thread fills back, then exchanges it into the middle and takes
// the old middle as its next back; the consumer, when the middle is fresh, exchanges its front
// for it. Each side only ever touches the slot it owns, so a pair is never read while written,
// and the newest complete pair is always the one the consumer gets. The exchanges are acq_rel: the
// pixels written before publishing are visible after taking.
#include "drivers/camera/capture_thread.hpp"
#include "firmware_like/rcs/clock.hpp"
#include "firmware_like/rcs/thread_start.hpp"

#include <pthread.h>
#include <time.h>
#include <unistd.h>

#include <cstdarg>
#include <cstdio>
#include <cstring>

namespace traverse::drivers::camera {
namespace {

void sleep_for(rcs::Nanos ns) {
  if (ns <= 0)
    return;
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(ns / rcs::kNanosPerSecond);
  ts.tv_nsec = static_cast<long>(ns % rcs::kNanosPerSecond);
  ::clock_nanosleep(CLOCK_MONOTONIC, 0, &ts, nullptr);  // EINTR: the loop asks again anyway
}

// Waits in steps short enough that close() never waits long for a thread in backoff.
constexpr rcs::Nanos kLongestSleep = 10 * rcs::kNanosPerMilli;

}  // namespace

const char* to_string(CaptureState state) {
  switch (state) {
    case CaptureState::kStopped:
      return "stopped";
    case CaptureState::kStreaming:
      return "streaming";
    case CaptureState::kLost:
      return "lost";
    case CaptureState::kEnded:
      return "ended";
  }
  return "?";
}

ThreadedFrameSource::ThreadedFrameSource(std::string name, FrameSource& source,
                                         CaptureOptions options)
    : name_(std::move(name)), source_(&source), options_(options) {}

ThreadedFrameSource::~ThreadedFrameSource() {
  close();
}

void ThreadedFrameSource::report(const char* format, ...) const {
  if (options_.report_fd < 0)
    return;
  // One write(2) per line from a stack buffer: no allocation, and lines of two eyes never mix.
  char line[400];
  int n = std::snprintf(line, sizeof line, "%s: ", name_.c_str());
  if (n < 0)
    return;
  std::va_list args;
  va_start(args, format);
  const int m = std::vsnprintf(line + n, sizeof line - static_cast<std::size_t>(n), format, args);
  va_end(args);
  if (m < 0)
    return;
  std::size_t length = static_cast<std::size_t>(n) + static_cast<std::size_t>(m);
  if (length > sizeof line - 2)
    length = sizeof line - 2;
  line[length++] = '\n';
  [[maybe_unused]] const ssize_t written = ::write(options_.report_fd, line, length);
}

bool ThreadedFrameSource::open(OpenError& error) {
  close();
  OpenError source_error;
  const bool opened = source_->open(source_error);
  if (!opened && !options_.start_without_source) {
    error = source_error;
    error.reason = name_ + ": " + error.reason;
    return false;
  }
  const bool given = options_.format.width != 0;
  if (opened && given && !(source_->format() == options_.format)) {
    error = OpenError{source_error.source, 0,
                      name_ +
                          ": the source delivers another image size or pixel format than "
                          "configured"};
    source_->close();
    return false;
  }
  format_ = opened ? source_->format() : options_.format;
  if (!slots_.allocate(format_, 3)) {
    error = OpenError{
        source_error.source, 0,
        name_ + (given || opened ? ": invalid image format"
                                 : ": the image format must be configured when the source "
                                   "may start absent (CaptureOptions::format)")};
    if (opened)
      source_->close();
    return false;
  }
  back_ = 0;
  middle_.store(1, std::memory_order_relaxed);
  front_ = 2;
  source_open_ = opened;
  attempts_since_loss_ = 0;
  errors_in_row_ = 0;
  const rcs::Nanos now = rcs::steady_now();
  last_pair_at_ = now;
  backoff_ = options_.backoff_first;
  next_attempt_at_ = now + backoff_;
  for (auto* counter : {&published_, &overwritten_, &source_errors_, &losses_, &reopen_attempts_,
                        &reopens_, &taken_})
    counter->store(0, std::memory_order_relaxed);
  counters_ = FrameCounters{};
  if (!opened) {
    report("%s: %s; retrying every %.2f s to %.2f s", source_error.source.c_str(),
           source_error.reason.c_str(), rcs::to_seconds(options_.backoff_first),
           rcs::to_seconds(options_.backoff_max));
  }
  state_.store(opened ? CaptureState::kStreaming : CaptureState::kLost, std::memory_order_release);
  stop_.store(false, std::memory_order_release);
  const int rc =
      rcs::start_thread_and_wait(thread_, nullptr, &ThreadedFrameSource::thread_entry, this);
  if (rc != 0) {
    error = OpenError{source_error.source, 0,
                      name_ + ": cannot start the capture thread: " + std::strerror(rc)};
    if (source_open_)
      source_->close();
    source_open_ = false;
    state_.store(CaptureState::kStopped, std::memory_order_release);
    return false;
  }
  thread_running_ = true;
  open_ = true;
  // Thread names are at most 15 characters: "cap " and the start of ours.
  char thread_name[16];
  std::snprintf(thread_name, sizeof thread_name, "cap %s", name_.c_str());
  ::pthread_setname_np(thread_, thread_name);
  return true;
}

void* ThreadedFrameSource::thread_entry(void* self) {
  rcs::mark_helper_thread();
  static_cast<ThreadedFrameSource*>(self)->run();
  return nullptr;
}

void ThreadedFrameSource::close() {
  open_ = false;
  if (thread_running_) {
    stop_.store(true, std::memory_order_release);
    pthread_join(thread_, nullptr);
    thread_running_ = false;
  }
  if (source_open_)
    source_->close();
  source_open_ = false;
  state_.store(CaptureState::kStopped, std::memory_order_release);
}

// After start-up, so through the source's allocation-free reopen(); its reason arrives in a fixed
// buffer and is reported in one.
bool ThreadedFrameSource::try_open(const char* why) {
  reopen_attempts_.fetch_add(1, std::memory_order_relaxed);
  ++attempts_since_loss_;
  ReopenError error;
  if (source_->reopen(error)) {
    if (source_->format() == format_) {
      source_open_ = true;
      errors_in_row_ = 0;
      last_pair_at_ = rcs::steady_now();
      backoff_ = options_.backoff_first;
      reopens_.fetch_add(1, std::memory_order_relaxed);
      state_.store(CaptureState::kStreaming, std::memory_order_release);
      report("reopened after %d attempt(s) (%s)", attempts_since_loss_, why);
      return true;
    }
    // The sources here refuse that themselves; this catches one that does not.
    source_->close();
    std::snprintf(error.text, sizeof error.text, "%s",
                  "the source opens, but with another image size or pixel format than before");
  }
  backoff_ = backoff_ * 2 < options_.backoff_max ? backoff_ * 2 : options_.backoff_max;
  next_attempt_at_ = rcs::steady_now() + backoff_;
  report("reopen attempt %d failed: %s; next in %.2f s", attempts_since_loss_, error.text,
         rcs::to_seconds(backoff_));
  return false;
}

void ThreadedFrameSource::lose(const char* reason) {
  source_->close();
  source_open_ = false;
  attempts_since_loss_ = 0;
  losses_.fetch_add(1, std::memory_order_relaxed);
  state_.store(CaptureState::kLost, std::memory_order_release);
  backoff_ = options_.backoff_first;
  next_attempt_at_ = rcs::steady_now() + backoff_;
  report("source lost (%s); reopening in %.2f s, backing off to %.2f s", reason,
         rcs::to_seconds(backoff_), rcs::to_seconds(options_.backoff_max));
}

void ThreadedFrameSource::run() {
  bool ever_opened = source_open_;
  while (!stop_.load(std::memory_order_acquire)) {
    if (!source_open_) {
      const rcs::Nanos now = rcs::steady_now();
      if (now < next_attempt_at_) {
        const rcs::Nanos wait = next_attempt_at_ - now;
        sleep_for(wait < kLongestSleep ? wait : kLongestSleep);
        continue;
      }
      if (try_open(ever_opened ? "after a loss" : "first open"))
        ever_opened = true;
      continue;
    }
    StereoFrame& slot = slots_.slot(back_);
    const GrabResult result = source_->grab(slot);
    switch (result.status) {
      case GrabStatus::kFrame: {
        errors_in_row_ = 0;
        last_pair_at_ = rcs::steady_now();
        const std::uint32_t previous = middle_.exchange(back_ | kFresh, std::memory_order_acq_rel);
        if ((previous & kFresh) != 0)
          overwritten_.fetch_add(1, std::memory_order_relaxed);
        back_ = previous & kIndexMask;
        published_.fetch_add(1, std::memory_order_release);
        break;  // straight on: a source with a backlog is drained to its newest pair
      }
      case GrabStatus::kNone:
        if (options_.silence_before_reopen > 0 &&
            rcs::steady_now() - last_pair_at_ > options_.silence_before_reopen) {
          lose("no pair for longer than the silence limit");
          break;
        }
        sleep_for(options_.poll_interval);
        break;
      case GrabStatus::kError:
        source_errors_.fetch_add(1, std::memory_order_relaxed);
        if (++errors_in_row_ >= options_.errors_before_reopen) {
          lose(to_string(result.error));
          break;
        }
        sleep_for(options_.poll_interval);
        break;
      case GrabStatus::kEnd:
        if (options_.reopen_at_end) {
          lose("the stream ended (its writer closed)");
          break;
        }
        report("the source ended; not reopened");
        state_.store(CaptureState::kEnded, std::memory_order_release);
        return;
    }
  }
}

GrabResult ThreadedFrameSource::grab(StereoFrame& out) {
  if (!open_)
    return {GrabStatus::kError, GrabError::kNotOpen};
  if (!out.left.matches(format_) || !out.right.matches(format_))
    return {GrabStatus::kError, GrabError::kSlotMismatch};
  // The thread's counters, as the consumer's FrameCounters.
  counters_.dropped =
      overwritten_.load(std::memory_order_relaxed) + source_errors_.load(std::memory_order_relaxed);
  counters_.read_errors = source_errors_.load(std::memory_order_relaxed);
  if ((middle_.load(std::memory_order_acquire) & kFresh) == 0) {
    if (state_.load(std::memory_order_acquire) == CaptureState::kEnded &&
        (middle_.load(std::memory_order_acquire) & kFresh) == 0)
      return {GrabStatus::kEnd, GrabError::kNone};
    return {GrabStatus::kNone, GrabError::kNone};
  }
  front_ = middle_.exchange(front_, std::memory_order_acq_rel) & kIndexMask;
  const StereoFrame& pair = slots_.slot(front_);
  copy_into(pair.left.data, pair.left.stride, format_.width, format_.height, format_.format,
            out.left);
  copy_into(pair.right.data, pair.right.stride, format_.width, format_.height, format_.format,
            out.right);
  out.timestamp = pair.timestamp;
  out.sequence = pair.sequence;
  ++counters_.frames;
  taken_.fetch_add(1, std::memory_order_relaxed);
  return {GrabStatus::kFrame, GrabError::kNone};
}

CaptureStats ThreadedFrameSource::stats() const {
  CaptureStats s;
  s.published = published_.load(std::memory_order_relaxed);
  s.taken = taken_.load(std::memory_order_relaxed);
  s.overwritten = overwritten_.load(std::memory_order_relaxed);
  s.source_errors = source_errors_.load(std::memory_order_relaxed);
  s.losses = losses_.load(std::memory_order_relaxed);
  s.reopen_attempts = reopen_attempts_.load(std::memory_order_relaxed);
  s.reopens = reopens_.load(std::memory_order_relaxed);
  s.state = state_.load(std::memory_order_acquire);
  return s;
}

}  // namespace traverse::drivers::camera
