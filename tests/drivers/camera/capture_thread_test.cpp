// ThreadedFrameSource: camera capture in its own thread (capture_thread.hpp). Against a scripted
// source whose pairs carry a pattern per sequence number: grab() gives the newest complete pair
// or "nothing" at once, pairs overwritten before they were taken are counted as dropped, a source
// that keeps failing is closed and reopened with doubling waits and each step is reported by
// name, an absent source is waited for, a recording's end is the end, and the capture loop
// allocates nothing. Against real shared-memory frames: the writer (traverse-sim) stops, the
// thread reports the loss, and picks up the new writer's frames when it comes back; and a writer
// in a process of its own, stopped, killed and restarted again and again, while the reopen path
// (reattaching, and failing while the segment is gone) allocates nothing. Runs under
// ThreadSanitizer (label concurrency).
#include "drivers/camera/capture_thread.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <csignal>
#include <cstring>
#include <string>

#include "drivers/camera/shm_frame_writer.hpp"
#include "drivers/camera/shm_source.hpp"
#include "tests/support/alloc_guard.hpp"

namespace traverse::drivers::camera {
namespace {

constexpr ImageFormat kFormat{16, 8, PixelFormat::kBgr8};
constexpr rcs::Nanos kMs = rcs::kNanosPerMilli;

rcs::Nanos now_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<rcs::Nanos>(ts.tv_sec) * rcs::kNanosPerSecond + ts.tv_nsec;
}

void sleep_ms(int ms) {
  timespec ts{ms / 1000, static_cast<long>(ms % 1000) * 1000000L};
  ::nanosleep(&ts, nullptr);
}

// Polls `done` every millisecond for up to `limit_ms`; true once it holds.
template <class Fn>
bool wait_for(Fn&& done, int limit_ms = 5000) {
  for (int i = 0; i < limit_ms; ++i) {
    if (done())
      return true;
    sleep_ms(1);
  }
  return done();
}

std::uint8_t left_byte(std::uint64_t sequence) {
  return static_cast<std::uint8_t>(sequence * 7 + 1);
}
std::uint8_t right_byte(std::uint64_t sequence) {
  return static_cast<std::uint8_t>(255 - sequence * 3);
}

// Whole images of one sequence's bytes, so a pair mixed from two grabs shows.
bool holds(const StereoFrame& pair, std::uint64_t sequence) {
  for (std::size_t i = 0; i < kFormat.bytes(); ++i) {
    if (pair.left.data[i] != left_byte(sequence) || pair.right.data[i] != right_byte(sequence))
      return false;
  }
  return pair.timestamp == static_cast<rcs::Nanos>(1000 + 50 * sequence);
}

// A source driven by the test: each grab makes the next pair while fewer than `available` were
// made (or always, free running); `present` false makes open() fail, `failing` makes grab() fail,
// `ended` makes it report the end. Open calls are timed, in a preallocated table.
class ScriptedSource final : public FrameSource {
 public:
  std::atomic<bool> present{true};
  std::atomic<bool> failing{false};
  std::atomic<bool> ended{false};
  std::atomic<bool> free_running{false};
  std::atomic<std::uint64_t> available{0};
  std::atomic<int> opens{0};
  std::atomic<int> closes{0};
  std::array<std::atomic<rcs::Nanos>, 64> open_times{};

  bool open(OpenError& error) override {
    const int n = opens.fetch_add(1);
    if (n < static_cast<int>(open_times.size()))
      open_times[static_cast<std::size_t>(n)].store(now_ns());
    if (!present.load()) {
      error = OpenError{"/dev/video7", 0, "cannot open: No such file or directory"};
      return false;
    }
    return true;
  }
  GrabResult grab(StereoFrame& out) override {
    if (failing.load())
      return {GrabStatus::kError, GrabError::kRead};
    if (ended.load())
      return {GrabStatus::kEnd, GrabError::kNone};
    if (!free_running.load() && sequence_ >= available.load())
      return {GrabStatus::kNone, GrabError::kNone};
    std::memset(out.left.data, left_byte(sequence_), kFormat.bytes());
    std::memset(out.right.data, right_byte(sequence_), kFormat.bytes());
    out.timestamp = static_cast<rcs::Nanos>(1000 + 50 * sequence_);
    out.sequence = sequence_++;
    made_.fetch_add(1);
    return {GrabStatus::kFrame, GrabError::kNone};
  }
  void close() override { closes.fetch_add(1); }
  const ImageFormat& format() const override { return format_; }
  const FrameCounters& counters() const override { return counters_; }
  std::uint64_t made() const { return made_.load(); }

 private:
  ImageFormat format_ = kFormat;
  FrameCounters counters_;
  std::uint64_t sequence_ = 0;  // the capture thread's
  std::atomic<std::uint64_t> made_{0};
};

// The report lines, through a pipe.
class Reports {
 public:
  Reports() { EXPECT_EQ(::pipe2(fds_, O_NONBLOCK | O_CLOEXEC), 0); }
  ~Reports() {
    ::close(fds_[0]);
    ::close(fds_[1]);
  }
  int fd() const { return fds_[1]; }
  std::string drain() {
    char buffer[4096];
    for (;;) {
      const ssize_t n = ::read(fds_[0], buffer, sizeof buffer);
      if (n <= 0)
        break;
      text_.append(buffer, static_cast<std::size_t>(n));
    }
    return text_;
  }

 private:
  int fds_[2] = {-1, -1};
  std::string text_;
};

class CaptureThread : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(ring_.allocate(kFormat, 1)); }
  CaptureOptions options() {
    CaptureOptions o;
    o.report_fd = reports_.fd();
    o.poll_interval = 1 * kMs;
    return o;
  }
  StereoFrame& out() { return ring_.slot(0); }

  ScriptedSource source_;
  Reports reports_;
  FrameRing ring_;
};

TEST_F(CaptureThread, GrabGivesNothingAtOnceAndThenTheNewestCompletePair) {
  ThreadedFrameSource capture("sp1_left camera", source_, options());
  OpenError error;
  ASSERT_TRUE(capture.open(error)) << error.to_string();
  EXPECT_EQ(capture.format(), kFormat);
  EXPECT_EQ(capture.grab(out()).status, GrabStatus::kNone);
  source_.available.store(5);
  ASSERT_TRUE(wait_for([&] { return capture.stats().published == 5; }));
  // Five published before the consumer looked: it gets the fifth, the other four were dropped.
  ASSERT_EQ(capture.grab(out()).status, GrabStatus::kFrame);
  EXPECT_EQ(out().sequence, 4u);
  EXPECT_TRUE(holds(out(), 4));
  EXPECT_EQ(capture.grab(out()).status, GrabStatus::kNone);
  const CaptureStats s = capture.stats();
  EXPECT_EQ(s.taken, 1u);
  EXPECT_EQ(s.overwritten, 4u);
  EXPECT_EQ(capture.counters().frames, 1u);
  EXPECT_EQ(capture.counters().dropped, 4u);
  EXPECT_EQ(s.state, CaptureState::kStreaming);
  source_.available.store(6);
  ASSERT_TRUE(wait_for([&] { return capture.stats().published == 6; }));
  ASSERT_EQ(capture.grab(out()).status, GrabStatus::kFrame);
  EXPECT_EQ(out().sequence, 5u);
  EXPECT_EQ(capture.stats().overwritten, 4u);  // taken in time: not dropped
  capture.close();
  EXPECT_EQ(capture.grab(out()).status, GrabStatus::kError);  // closed
  EXPECT_EQ(source_.closes.load(), 1);
}

// The thread racing the consumer: every pair taken is whole and newer than the one before, and
// every pair published is either taken, overwritten, or the one still waiting.
TEST_F(CaptureThread, AFreeRunningSourceNeverShowsAMixedPair) {
  source_.free_running.store(true);
  ThreadedFrameSource capture("sp1_left camera", source_, options());
  OpenError error;
  ASSERT_TRUE(capture.open(error)) << error.to_string();
  std::uint64_t last = 0, taken = 0;
  bool whole = true, increasing = true;
  const rcs::Nanos end = now_ns() + 300 * kMs;
  while (now_ns() < end) {
    if (capture.grab(out()).status == GrabStatus::kFrame) {
      whole = whole && holds(out(), out().sequence);
      increasing = increasing && (taken == 0 || out().sequence > last);
      last = out().sequence;
      ++taken;
    }
  }
  capture.close();
  EXPECT_TRUE(whole);
  EXPECT_TRUE(increasing);
  EXPECT_GT(taken, 10u);
  const CaptureStats s = capture.stats();
  EXPECT_EQ(s.taken, taken);
  EXPECT_EQ(s.published, source_.made());
  EXPECT_LE(s.published - s.taken - s.overwritten, 1u);
  EXPECT_GT(s.overwritten, 0u);  // the source is much faster than this consumer's checks
}

TEST_F(CaptureThread, ASourceThatKeepsFailingIsReopenedWithDoublingWaits) {
  CaptureOptions o = options();
  o.errors_before_reopen = 3;
  o.backoff_first = 10 * kMs;
  o.backoff_max = 80 * kMs;
  ThreadedFrameSource capture("sp1_left camera", source_, o);
  OpenError error;
  ASSERT_TRUE(capture.open(error)) << error.to_string();
  source_.available.store(1);
  ASSERT_TRUE(wait_for([&] { return capture.grab(out()).status == GrabStatus::kFrame; }));
  // Unplugged: grabs fail, the device is gone.
  source_.present.store(false);
  source_.failing.store(true);
  ASSERT_TRUE(wait_for([&] { return capture.stats().reopen_attempts >= 5; }));
  EXPECT_EQ(capture.stats().state, CaptureState::kLost);
  EXPECT_EQ(capture.stats().losses, 1u);
  EXPECT_EQ(capture.grab(out()).status, GrabStatus::kNone);  // SP1 sees no frame meanwhile
  EXPECT_EQ(source_.closes.load(), 1);
  // Open calls: the first at open(), then one 10 ms after the loss, then 20, 40, 80, 80 apart.
  const rcs::Nanos expected_gaps[] = {20 * kMs, 40 * kMs, 80 * kMs};
  for (std::size_t i = 0; i < 3; ++i) {
    const rcs::Nanos gap = source_.open_times[i + 2].load() - source_.open_times[i + 1].load();
    EXPECT_GE(gap, expected_gaps[i]) << "attempt " << i + 2;
  }
  // Plugged back in.
  source_.failing.store(false);
  source_.present.store(true);
  source_.available.store(2);
  ASSERT_TRUE(wait_for([&] { return capture.grab(out()).status == GrabStatus::kFrame; }));
  EXPECT_EQ(out().sequence, 1u);
  const CaptureStats s = capture.stats();
  EXPECT_EQ(s.state, CaptureState::kStreaming);
  EXPECT_EQ(s.reopens, 1u);
  EXPECT_EQ(s.source_errors, 3u);
  EXPECT_GE(s.reopen_attempts, 5u);
  capture.close();
  const std::string text = reports_.drain();
  EXPECT_NE(
      text.find(
          "sp1_left camera: source lost (read failed); reopening in 0.01 s, backing off to 0.08 s"),
      std::string::npos)
      << text;
  EXPECT_NE(text.find("sp1_left camera: reopen attempt 1 failed: /dev/video7: cannot open: No "
                      "such file or directory; next in 0.02 s"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("sp1_left camera: reopened after"), std::string::npos) << text;
}

TEST_F(CaptureThread, AnAbsentSourceIsAnErrorUnlessTheThreadMayWaitForIt) {
  source_.present.store(false);
  {
    ThreadedFrameSource capture("sp1_right camera", source_, options());
    OpenError error;
    EXPECT_FALSE(capture.open(error));
    EXPECT_EQ(error.to_string(),
              "/dev/video7: sp1_right camera: cannot open: No such file or directory");
  }
  CaptureOptions o = options();
  o.start_without_source = true;
  o.backoff_first = 10 * kMs;
  o.backoff_max = 20 * kMs;
  {
    ThreadedFrameSource capture("sp1_right camera", source_, o);  // no format: cannot size slots
    OpenError error;
    EXPECT_FALSE(capture.open(error));
    EXPECT_NE(error.reason.find("must be configured"), std::string::npos) << error.reason;
  }
  o.format = kFormat;
  ThreadedFrameSource capture("sp1_right camera", source_, o);
  OpenError error;
  ASSERT_TRUE(capture.open(error)) << error.to_string();
  EXPECT_EQ(capture.stats().state, CaptureState::kLost);
  EXPECT_EQ(capture.grab(out()).status, GrabStatus::kNone);
  ASSERT_TRUE(wait_for([&] { return capture.stats().reopen_attempts >= 2; }));
  source_.present.store(true);  // the USB camera is plugged in
  source_.available.store(1);
  ASSERT_TRUE(wait_for([&] { return capture.grab(out()).status == GrabStatus::kFrame; }));
  EXPECT_TRUE(holds(out(), 0));
  EXPECT_EQ(capture.stats().reopens, 1u);
  EXPECT_EQ(capture.stats().losses, 0u);
  capture.close();
  EXPECT_NE(reports_.drain().find("sp1_right camera: /dev/video7: cannot open: No such file or "
                                  "directory; retrying every 0.01 s to 0.02 s"),
            std::string::npos)
      << reports_.drain();
}

TEST_F(CaptureThread, ASourceSilentTooLongIsReopened) {
  CaptureOptions o = options();
  o.silence_before_reopen = 30 * kMs;
  o.backoff_first = 5 * kMs;
  ThreadedFrameSource capture("sp1_left camera", source_, o);
  OpenError error;
  ASSERT_TRUE(capture.open(error)) << error.to_string();
  ASSERT_TRUE(wait_for([&] { return capture.stats().reopens >= 1; }));
  EXPECT_GE(capture.stats().losses, 1u);
  EXPECT_NE(reports_.drain().find("no pair for longer than the silence limit"), std::string::npos);
}

TEST_F(CaptureThread, ARecordingsEndIsTheEndWhenNotReopened) {
  CaptureOptions o = options();
  o.reopen_at_end = false;
  ThreadedFrameSource capture("sp1_left camera", source_, o);
  OpenError error;
  ASSERT_TRUE(capture.open(error)) << error.to_string();
  source_.available.store(1);
  ASSERT_TRUE(wait_for([&] { return capture.stats().published == 1; }));
  source_.ended.store(true);
  ASSERT_TRUE(wait_for([&] { return capture.stats().state == CaptureState::kEnded; }));
  ASSERT_EQ(capture.grab(out()).status, GrabStatus::kFrame);  // the last pair is not lost
  EXPECT_EQ(capture.grab(out()).status, GrabStatus::kEnd);
  EXPECT_EQ(capture.stats().reopen_attempts, 0u);
}

TEST_F(CaptureThread, TheCaptureLoopAndGrabAllocateNothing) {
  ASSERT_TRUE(test::allocation_counting_active());
  source_.free_running.store(true);
  ThreadedFrameSource capture("sp1_left camera", source_, options());
  OpenError error;
  ASSERT_TRUE(capture.open(error)) << error.to_string();
  ASSERT_TRUE(wait_for([&] { return capture.stats().published > 10; }));
  const std::uint64_t before = capture.stats().published;
  std::uint64_t taken = 0;
  test::AllocationGuard guard;
  const rcs::Nanos end = now_ns() + 200 * kMs;
  while (now_ns() < end) {
    if (capture.grab(out()).status == GrabStatus::kFrame)
      ++taken;
    sleep_ms(1);
  }
  const std::uint64_t allocations = guard.count();
  const std::uint64_t published = capture.stats().published - before;
  capture.close();
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(published, 100u);
  EXPECT_GT(taken, 10u);
}

// traverse-sim stops (its writer closes the segment and removes the name) and starts again: the
// thread reports the loss, retries while there is no segment, and reads the new writer's frames.
TEST(CaptureThreadShm, TheSimulatorStopsAndComesBack) {
  const std::string name = "/traverse-test-capture-" + std::to_string(::getpid());
  constexpr ImageFormat kShmFormat{12, 6, PixelFormat::kGrey8};
  FrameRing pairs;
  ASSERT_TRUE(pairs.allocate(kShmFormat, 1));
  StereoFrame& pair = pairs.slot(0);
  auto publish = [&](ShmFrameWriter& writer, std::uint8_t value, rcs::Nanos t) {
    std::memset(pair.left.data, value, kShmFormat.bytes());
    std::memset(pair.right.data, value, kShmFormat.bytes());
    pair.timestamp = t;
    ASSERT_TRUE(writer.publish(pair));
  };
  auto writer = std::make_unique<ShmFrameWriter>();
  OpenError error;
  ASSERT_TRUE(writer->open({name, kShmFormat, 4}, error)) << error.to_string();
  publish(*writer, 10, 100);

  Reports reports;
  ShmFrameSource shm(ShmSourceConfig{name, kShmFormat});
  CaptureOptions o;
  o.report_fd = reports.fd();
  o.poll_interval = 1 * kMs;
  o.backoff_first = 5 * kMs;
  o.backoff_max = 20 * kMs;
  ThreadedFrameSource capture("sp1_left camera", shm, o);
  ASSERT_TRUE(capture.open(error)) << error.to_string();
  FrameRing ring;
  ASSERT_TRUE(ring.allocate(kShmFormat, 1));
  StereoFrame& out = ring.slot(0);
  ASSERT_TRUE(wait_for([&] { return capture.grab(out).status == GrabStatus::kFrame; }));
  EXPECT_EQ(out.left.data[0], 10);
  EXPECT_EQ(out.timestamp, 100);

  writer->close();  // traverse-sim stopped
  writer.reset();
  ASSERT_TRUE(wait_for([&] { return capture.stats().reopen_attempts >= 2; }));
  EXPECT_EQ(capture.stats().state, CaptureState::kLost);
  EXPECT_EQ(capture.grab(out).status, GrabStatus::kNone);

  writer = std::make_unique<ShmFrameWriter>();  // traverse-sim started again
  ASSERT_TRUE(writer->open({name, kShmFormat, 4}, error)) << error.to_string();
  publish(*writer, 20, 50);
  ASSERT_TRUE(wait_for([&] { return capture.stats().state == CaptureState::kStreaming; }));
  publish(*writer, 21, 70);  // at least one frame after the reader attached
  ASSERT_TRUE(wait_for(
      [&] { return capture.grab(out).status == GrabStatus::kFrame && out.left.data[0] == 21; }));
  EXPECT_EQ(out.timestamp, 70);
  EXPECT_EQ(capture.stats().losses, 1u);
  EXPECT_EQ(capture.stats().reopens, 1u);
  capture.close();
  writer->close();
  const std::string text = reports.drain();
  EXPECT_NE(text.find("sp1_left camera: source lost (the stream ended (its writer closed))"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("reopen attempt 1 failed: " + name), std::string::npos) << text;
  EXPECT_NE(text.find("sp1_left camera: reopened after"), std::string::npos) << text;
}

volatile std::sig_atomic_t g_writer_stop = 0;

void stop_writer(int) {
  g_writer_stop = 1;
}

// A writer process as traverse-sim is one: publishes pairs whose pixels are `generation` (left)
// and its complement (right) every 2 ms until SIGTERM (then it closes the segment cleanly and
// removes the name) or SIGKILL (the segment stays, its writer "live" but silent, as a crash
// leaves it). Says on `ready` whether the segment is up. Never returns.
[[noreturn]] void run_writer(const char* name, ImageFormat format, std::uint8_t generation,
                             int ready) {
  std::signal(SIGTERM, stop_writer);
  ShmFrameWriter writer;
  OpenError error;
  const char ok = writer.open({name, format, 4}, error) ? 1 : 0;
  [[maybe_unused]] ssize_t n = ::write(ready, &ok, 1);
  ::close(ready);
  FrameRing pairs;
  if (ok == 0 || !pairs.allocate(format, 1))
    ::_exit(1);
  StereoFrame& pair = pairs.slot(0);
  std::memset(pair.left.data, generation, format.bytes());
  std::memset(pair.right.data, 255 - generation, format.bytes());
  for (rcs::Nanos t = 0; g_writer_stop == 0; ++t) {
    pair.timestamp = t;
    writer.publish(pair);
    sleep_ms(2);
  }
  writer.close();
  ::_exit(0);
}

// The simulator's life from the test's side: a controller process, forked before the capture
// thread exists, starts and stops writer processes on command, so that this process does nothing
// between the measured marks but write a byte and read the answer (allocation-free). Commands:
// 'u' start a writer (the next generation; it replaces a stale segment as traverse-sim does),
// 't' stop it cleanly, 'k' SIGKILL it, 'r' remove the segment's name (what a dead writer left).
class SimulatorProcess {
 public:
  SimulatorProcess(const std::string& name, ImageFormat format) {
    if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, fds_) != 0)
      return;
    controller_ = ::fork();
    if (controller_ == 0) {
      ::close(fds_[0]);
      control(name.c_str(), format, fds_[1]);
    }
    ::close(fds_[1]);
    fds_[1] = -1;
  }
  ~SimulatorProcess() {
    command('q');
    if (controller_ > 0)
      ::waitpid(controller_, nullptr, 0);
    if (fds_[0] >= 0)
      ::close(fds_[0]);
  }
  SimulatorProcess(const SimulatorProcess&) = delete;
  SimulatorProcess& operator=(const SimulatorProcess&) = delete;

  // True once the controller has done it (within 5 s).
  bool command(char what) {
    if (controller_ <= 0 || ::send(fds_[0], &what, 1, MSG_NOSIGNAL) != 1)
      return false;
    pollfd p{fds_[0], POLLIN, 0};
    char answer = 0;
    return ::poll(&p, 1, 5000) == 1 && ::read(fds_[0], &answer, 1) == 1 && answer == what;
  }

 private:
  [[noreturn]] static void control(const char* name, ImageFormat format, int fd) {
    pid_t writer = -1;
    std::uint8_t generation = 0;
    auto end_writer = [&](int signal) {
      if (writer > 0) {
        ::kill(writer, signal);
        ::waitpid(writer, nullptr, 0);
      }
      writer = -1;
    };
    for (;;) {
      char what = 0;
      if (::read(fd, &what, 1) != 1)
        what = 'q';
      char answer = what;
      switch (what) {
        case 'u': {
          int ready[2];
          if (writer > 0 || ::pipe(ready) != 0) {
            answer = '!';
            break;
          }
          ++generation;
          writer = ::fork();
          if (writer == 0) {
            ::close(fd);
            ::close(ready[0]);
            run_writer(name, format, generation, ready[1]);
          }
          ::close(ready[1]);
          char up = 0;
          if (writer < 0 || ::read(ready[0], &up, 1) != 1 || up != 1)
            answer = '!';
          ::close(ready[0]);
          break;
        }
        case 't':
          end_writer(SIGTERM);
          break;
        case 'k':
          end_writer(SIGKILL);
          break;
        case 'r':
          ::shm_unlink(name);
          break;
        default:
          end_writer(SIGKILL);
          ::shm_unlink(name);
          ::_exit(0);
      }
      [[maybe_unused]] ssize_t n = ::write(fd, &answer, 1);
    }
  }

  int fds_[2] = {-1, -1};
  pid_t controller_ = -1;
};

// The HIL test's case and its neighbours, several times over: traverse-sim stops cleanly (the
// segment is closed and removed), is killed and its segment removed, or is killed and the next
// one replaces the stale segment under the same name. Each time the thread loses the source,
// fails its attempts while there is no segment, reattaches when the writer is back, and pairs of
// the new writer flow; from after the first open to the end nothing is allocated.
TEST(CaptureThreadShm, TheSimulatorRestartingAgainAndAgainCostsNoAllocation) {
  ASSERT_TRUE(test::allocation_counting_active());
  const std::string name = "/traverse-test-restart-" + std::to_string(::getpid());
  constexpr ImageFormat kShmFormat{12, 6, PixelFormat::kGrey8};
  SimulatorProcess simulator(name, kShmFormat);
  ASSERT_TRUE(simulator.command('u'));

  Reports reports;
  ShmFrameSource shm(ShmSourceConfig{name, kShmFormat});
  CaptureOptions o;
  o.report_fd = reports.fd();
  o.poll_interval = 1 * kMs;
  o.backoff_first = 5 * kMs;
  o.backoff_max = 20 * kMs;
  o.silence_before_reopen = 150 * kMs;  // a killed writer is only silent
  ThreadedFrameSource capture("sp1_left camera", shm, o);
  OpenError error;
  ASSERT_TRUE(capture.open(error)) << error.to_string();
  FrameRing ring;
  ASSERT_TRUE(ring.allocate(kShmFormat, 1));
  StereoFrame& out = ring.slot(0);
  auto pairs_of = [&](std::uint8_t generation) {
    return wait_for([&] {
      return capture.grab(out).status == GrabStatus::kFrame && out.left.data[0] == generation &&
             out.right.data[kShmFormat.bytes() - 1] == 255 - generation;
    });
  };
  auto failed_attempts = [&] {
    const CaptureStats s = capture.stats();
    return s.reopen_attempts - s.reopens;
  };
  std::uint8_t generation = 1;
  ASSERT_TRUE(pairs_of(generation));

  struct Stop {
    const char* commands;
    bool segment_stays;  // killed: its stale segment stays until the next writer replaces it
  };
  constexpr Stop kStops[] = {{"t", false}, {"kr", false}, {"k", true}};
  test::AllocationGuard guard;
  int absent_phases = 0;
  for (int round = 0; round < 3; ++round) {
    for (const Stop& stop : kStops) {
      const std::uint64_t failed_before = failed_attempts();
      for (const char* c = stop.commands; *c != '\0'; ++c)
        ASSERT_TRUE(simulator.command(*c)) << *c;
      if (!stop.segment_stays) {  // no segment: attempts fail until the writer is back
        ASSERT_TRUE(wait_for([&] { return failed_attempts() >= failed_before + 3; }))
            << stop.commands;
        EXPECT_EQ(capture.stats().state, CaptureState::kLost);
        capture.grab(out);  // may still hold the last pair from before the stop
        EXPECT_EQ(capture.grab(out).status, GrabStatus::kNone);
        ++absent_phases;
      }
      ASSERT_TRUE(simulator.command('u'));
      ++generation;
      ASSERT_TRUE(pairs_of(generation)) << "round " << round << ", after " << stop.commands;
    }
  }
  const std::uint64_t allocations = guard.count();
  const CaptureStats s = capture.stats();
  capture.close();
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(absent_phases, 6);
  EXPECT_GE(s.losses, 9u);
  EXPECT_GE(s.reopens, 9u);
  EXPECT_EQ(s.state, CaptureState::kStreaming);
  const std::string text = reports.drain();
  EXPECT_NE(text.find("sp1_left camera: source lost (the stream ended (its writer closed))"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("sp1_left camera: source lost (no pair for longer than the silence limit)"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("failed: " + name + ": shared memory '" + name +
                      "': cannot attach: No such file or directory; no frame segment of that "
                      "name"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("sp1_left camera: reopened after"), std::string::npos) << text;
  // Attempts are numbered per recovery: every absent phase starts again at 1.
  int first_failures = 0;
  for (std::size_t at = text.find("reopen attempt 1 failed"); at != std::string::npos;
       at = text.find("reopen attempt 1 failed", at + 1))
    ++first_failures;
  EXPECT_GE(first_failures, absent_phases) << text;  // more if a writer was caught mid-creation
}

}  // namespace
}  // namespace traverse::drivers::camera
