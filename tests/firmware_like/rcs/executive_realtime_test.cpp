// Real-time executive on real threads: cycle counts, prompt stop, releases exactly on the
// computed schedule (lateness kept apart), slips instead of bursts, no allocation while running,
// and memory locking that, refused or not, never keeps the executive from starting.
// Tolerances are loose on purpose: this runs on a loaded 2-core machine and under qemu.
#include <gtest/gtest.h>
#include <linux/capability.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

#include "firmware_like/rcs/clock.hpp"
#include "firmware_like/rcs/executive.hpp"
#include "firmware_like/rcs/periodic.hpp"
#include "tests/support/alloc_guard.hpp"

namespace traverse::rcs {
namespace {

constexpr Nanos kMs = kNanosPerMilli;

// Defaults for tests: mlockall and SCHED_FIFO are exercised by their own tests only (mlockall
// under a lowered memlock limit, since it is process-wide and would lock every later test).
Executive::RealTimeOptions test_options() {
  Executive::RealTimeOptions options;
  options.try_sched_fifo = false;
  options.try_mlockall = false;
  return options;
}

void sleep_ms(int ms) {
  std::this_thread::sleep_for(std::chrono::milliseconds(ms));
}

// Records the scheduled start of each cycle (read after join()).
class Recorder final : public Periodic {
 public:
  static constexpr std::size_t kCapacity = 512;
  explicit Recorder(const char* name, int sleep_ms_per_cycle = 0)
      : name_(name), sleep_ms_(sleep_ms_per_cycle) {}
  const char* name() const override { return name_; }
  void run_cycle(const CycleContext& c) override {
    if (count_ < kCapacity) {
      now_[count_] = c.now;
      cycle_[count_] = c.cycle;
      ++count_;
    }
    if (sleep_ms_ > 0)
      sleep_ms(sleep_ms_);  // a deliberate overrun (blocking, not spinning)
  }
  std::size_t count() const { return count_; }
  Nanos now(std::size_t i) const { return now_[i]; }
  std::uint64_t cycle(std::size_t i) const { return cycle_[i]; }

 private:
  const char* name_;
  int sleep_ms_;
  std::array<Nanos, kCapacity> now_{};
  std::array<std::uint64_t, kCapacity> cycle_{};
  std::size_t count_ = 0;
};

// Releases at or before t: floor((t - base) / period) + 1.
std::uint64_t releases_up_to(const Executive& exec, std::size_t group, Nanos t) {
  const Nanos base = exec.release_time(group, 0);
  if (t < base)
    return 0;
  return static_cast<std::uint64_t>((t - base) / exec.group_spec(group).period) + 1;
}

TEST(ExecutiveRealTime, CountsReleasesWithoutDriftAndStopsPromptly) {
  const RateGroupSpec table[] = {
      {"rt200", 5 * kMs, 0, 30},
      {"rt50", 20 * kMs, 1 * kMs, 20},
      {"rt0.5", 2 * kNanosPerSecond, 0, 10},  // sleeps long: stop must not wait for it
  };
  Recorder fast("fast"), slow("slow"), idle("idle");
  Executive exec(table);
  ASSERT_TRUE(exec.add(0, fast));
  ASSERT_TRUE(exec.add(1, slow));
  ASSERT_TRUE(exec.add(2, idle));
  MonotonicClock clock;
  std::string warnings;
  ASSERT_TRUE(exec.start_real_time(clock, test_options(), &warnings));
  EXPECT_EQ(warnings, "");
  EXPECT_EQ(exec.mode(), Executive::Mode::kRealTime);

  sleep_ms(520);
  const Nanos stop_at = clock.now();
  exec.request_stop();
  exec.join();
  const Nanos join_took = clock.now() - stop_at;
  EXPECT_LT(join_took, 1000 * kMs) << "a 2 s group must not hold up the stop";
  EXPECT_EQ(exec.mode(), Executive::Mode::kStopped);

  const Recorder* recorders[] = {&fast, &slow, &idle};
  for (std::size_t g = 0; g < 3; ++g) {
    SCOPED_TRACE(table[g].name);
    const auto stats = exec.group_stats(g);
    const std::uint64_t due = releases_up_to(exec, g, stop_at);
    EXPECT_LE(stats.cycles + stats.slips, due + 1);  // never more cycles than releases
    EXPECT_GE(stats.cycles, due / 2);                // most ran even on a loaded machine
    EXPECT_EQ(exec.lateness(g).count(), stats.cycles);
    EXPECT_GE(stats.worst_lateness, 0);
    EXPECT_EQ(exec.lateness(g).max(), stats.worst_lateness);

    // Every cycle starts exactly on a computed release, lateness or not; in order.
    const Recorder& r = *recorders[g];
    ASSERT_EQ(r.count(), stats.cycles);
    for (std::size_t i = 0; i < r.count(); ++i) {
      const Nanos since = r.now(i) - exec.release_time(g, 0);
      ASSERT_GE(since, 0);
      ASSERT_EQ(since % table[g].period, 0) << "cycle " << i << " off the schedule";
      ASSERT_EQ(r.cycle(i), i);
      if (i > 0) {
        ASSERT_GT(r.now(i), r.now(i - 1));
      }
      if (stats.slips == 0) {
        ASSERT_EQ(r.now(i), exec.release_time(g, i));
      }
    }
    if (r.count() > 0) {
      EXPECT_EQ(stats.last_release, r.now(r.count() - 1));
    }
  }
  EXPECT_GE(exec.group_stats(0).cycles, 40u);  // about 104 due
  EXPECT_GE(exec.group_stats(2).cycles, 1u);   // the first release, at start
}

TEST(ExecutiveRealTime, OverrunCountsSlipsAndSkipsInsteadOfBursting) {
  const RateGroupSpec table[] = {{"over", 10 * kMs, 0, 10}};
  Recorder slow("slow", 25);  // 25 ms of work in a 10 ms period
  Executive exec(table);
  ASSERT_TRUE(exec.add(0, slow));
  MonotonicClock clock;
  ASSERT_TRUE(exec.start_real_time(clock, test_options(), nullptr));
  sleep_ms(400);
  exec.request_stop();
  exec.join();

  const auto stats = exec.group_stats(0);
  ASSERT_GE(stats.cycles, 3u);
  // Each cycle lasts at least 25 ms, so at least the two releases after it are missed.
  EXPECT_GE(stats.slips, 2 * stats.cycles);
  EXPECT_EQ(stats.overruns, stats.cycles);
  EXPECT_EQ(slow.stats().deadline_misses, stats.cycles);
  ASSERT_EQ(slow.count(), stats.cycles);
  for (std::size_t i = 1; i < slow.count(); ++i) {
    const Nanos gap = slow.now(i) - slow.now(i - 1);
    EXPECT_GE(gap, 30 * kMs) << "a late cycle was run as a burst";
    EXPECT_EQ(gap % (10 * kMs), 0);
  }
}

// A clock the member moves forward itself: overruns of known length, so slips have exact answers.
class Overrunner final : public Periodic {
 public:
  Overrunner(VirtualClock* clock, Executive* exec, Nanos overrun, std::uint64_t stop_after)
      : clock_(clock), exec_(exec), overrun_(overrun), stop_after_(stop_after) {}
  const char* name() const override { return "overrunner"; }
  void run_cycle(const CycleContext& c) override {
    if (count < now.size())
      now[static_cast<std::size_t>(count)] = c.now;
    ++count;
    clock_->advance_to(c.now + overrun_);
    if (count == stop_after_)
      exec_->request_stop();
  }
  std::array<Nanos, 16> now{};
  std::uint64_t count = 0;

 private:
  VirtualClock* clock_;
  Executive* exec_;
  Nanos overrun_;
  std::uint64_t stop_after_;
};

TEST(ExecutiveRealTime, SlipArithmeticIsExactWithARationalPeriod) {
  // 3 Hz; each cycle takes 2.5 periods of clock time, so it misses exactly the next two releases
  // and the following cycle starts 3 periods (exactly 1 s) later.
  const RateGroupSpec table[] = {rate_group_hz("three", 3, 5 * kMs, 1)};
  Executive exec(table);
  VirtualClock clock(1'000);
  Overrunner member(&clock, &exec, 5 * kNanosPerSecond / 6, 10);
  ASSERT_TRUE(exec.add(0, member));
  Executive::RealTimeOptions options = test_options();
  options.start_lead = 0;
  ASSERT_TRUE(exec.start_real_time(clock, options, nullptr));
  exec.join();  // the member stops it after 10 cycles

  const auto stats = exec.group_stats(0);
  EXPECT_EQ(stats.cycles, 10u);
  EXPECT_EQ(stats.slips, 20u);
  EXPECT_EQ(stats.overruns, 10u);
  EXPECT_EQ(stats.worst_lateness, 0);
  EXPECT_EQ(member.stats().deadline_misses, 10u);
  for (std::size_t i = 0; i < 10; ++i) {
    EXPECT_EQ(member.now[i], 1'000 + 5 * kMs + static_cast<Nanos>(i) * kNanosPerSecond) << i;
  }
}

TEST(ExecutiveRealTime, DoesNotAllocateWhileRunning) {
  const RateGroupSpec table[] = {{"a", 2 * kMs, 0, 20}, {"b", 5 * kMs, kMs, 10}};
  Recorder a("a"), b("b");
  Executive exec(table);
  ASSERT_TRUE(exec.add(0, a));
  ASSERT_TRUE(exec.add(1, b));
  MonotonicClock clock;
  ASSERT_TRUE(exec.start_real_time(clock, test_options(), nullptr));
  sleep_ms(60);  // threads up and cycling
  const std::uint64_t before = exec.group_stats(0).cycles;
  EXPECT_EQ(traverse::test::allocations_in_steady_state(1, 10, [] { sleep_ms(15); }), 0u);
  const std::uint64_t during = exec.group_stats(0).cycles - before;
  exec.request_stop();
  exec.join();
  EXPECT_GE(during, 10u) << "the loop must actually have been running while counted";
}

TEST(ExecutiveRealTime, StopBeforeTheFirstReleaseRunsNothing) {
  const RateGroupSpec table[] = {{"late", 10 * kMs, 0, 1}};
  Recorder r("r");
  Executive exec(table);
  ASSERT_TRUE(exec.add(0, r));
  MonotonicClock clock;
  Executive::RealTimeOptions options = test_options();
  options.start_lead = 5 * kNanosPerSecond;
  ASSERT_TRUE(exec.start_real_time(clock, options, nullptr));
  EXPECT_FALSE(exec.add(0, r));
  std::string warnings;
  EXPECT_FALSE(exec.start_real_time(clock, options, &warnings));  // already running
  EXPECT_NE(warnings.find("already started"), std::string::npos);
  const Nanos t0 = clock.now();
  exec.request_stop();
  exec.join();
  EXPECT_LT(clock.now() - t0, 1000 * kMs);
  EXPECT_EQ(exec.group_stats(0).cycles, 0u);
  EXPECT_EQ(r.count(), 0u);
}

TEST(ExecutiveRealTime, RefusesAnInvalidTable) {
  const RateGroupSpec table[] = {{"bad", -1, 0, 1}};
  Executive exec(table);
  MonotonicClock clock;
  std::string warnings;
  EXPECT_FALSE(exec.start_real_time(clock, test_options(), &warnings));
  EXPECT_NE(warnings.find("invalid"), std::string::npos);
}

// Reports the scheduling policy its thread really runs with.
class PolicyProbe final : public Periodic {
 public:
  const char* name() const override { return "probe"; }
  void run_cycle(const CycleContext&) override {
    sched_param param{};
    int policy = 0;
    if (pthread_getschedparam(pthread_self(), &policy, &param) == 0) {
      policy_.store(policy);
      priority_.store(param.sched_priority);
    }
  }
  std::atomic<int> policy_{-1};
  std::atomic<int> priority_{-1};
};

TEST(ExecutiveRealTime, SchedFifoIsAppliedOrClearlyWarnedAbout) {
  const RateGroupSpec table[] = {{"fifo", 5 * kMs, 0, 500}};  // clamped to the maximum
  PolicyProbe probe;
  Executive exec(table);
  ASSERT_TRUE(exec.add(0, probe));
  MonotonicClock clock;
  Executive::RealTimeOptions options = test_options();
  options.try_sched_fifo = true;
  std::string warnings;
  ASSERT_TRUE(exec.start_real_time(clock, options, &warnings));
  sleep_ms(80);
  exec.request_stop();
  exec.join();
  ASSERT_GE(exec.group_stats(0).cycles, 1u);
  if (warnings.empty()) {
    EXPECT_EQ(probe.policy_.load(), SCHED_FIFO);
    EXPECT_EQ(probe.priority_.load(), sched_get_priority_max(SCHED_FIFO));
  } else {
    EXPECT_NE(warnings.find("SCHED_FIFO"), std::string::npos) << warnings;
    EXPECT_NE(probe.policy_.load(), SCHED_FIFO);
  }
}

// The sanitizer runtimes intercept mlockall and return 0 without locking anything (the kernel can
// stall locking their terabytes of shadow), so there the refusal path cannot be reached.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr bool kMlockallIsANoOp = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
constexpr bool kMlockallIsANoOp = true;
#else
constexpr bool kMlockallIsANoOp = false;
#endif
#else
constexpr bool kMlockallIsANoOp = false;
#endif

// A "Name:  N kB" line of /proc/self/status, in KiB (-1 when missing).
long status_kib(const char* name) {
  std::FILE* f = std::fopen("/proc/self/status", "r");
  if (f == nullptr)
    return -1;
  long kib = -1;
  char line[256];
  const std::size_t len = std::strlen(name);
  while (std::fgets(line, sizeof(line), f) != nullptr) {
    if (std::strncmp(line, name, len) == 0 && line[len] == ':') {
      kib = std::strtol(line + len + 1, nullptr, 10);
      break;
    }
  }
  std::fclose(f);
  return kib;
}

// Sets the RLIMIT_MEMLOCK soft limit (raising the hard one if needed and allowed); restores both.
class ScopedMemlockLimit {
 public:
  explicit ScopedMemlockLimit(rlim_t bytes) {
    if (getrlimit(RLIMIT_MEMLOCK, &saved_) != 0)
      return;
    rlimit limit = saved_;
    limit.rlim_cur = bytes;
    if (limit.rlim_max != RLIM_INFINITY && limit.rlim_max < bytes)
      limit.rlim_max = bytes;
    ok_ = setrlimit(RLIMIT_MEMLOCK, &limit) == 0;
  }
  ~ScopedMemlockLimit() {
    if (ok_)
      setrlimit(RLIMIT_MEMLOCK, &saved_);
  }
  ScopedMemlockLimit(const ScopedMemlockLimit&) = delete;
  ScopedMemlockLimit& operator=(const ScopedMemlockLimit&) = delete;
  bool ok() const { return ok_; }

 private:
  rlimit saved_{};
  bool ok_ = false;
};

// Drops a capability from this thread's effective set (kept in the permitted set, so that it can
// be restored), so that root here meets the limits a board's unprivileged user does. Raw
// capget/capset: capabilities are per thread, and only this one (which creates the group threads
// and calls mlockall) should change; the group threads inherit it.
class ScopedWithoutCapability {
 public:
  explicit ScopedWithoutCapability(int capability) : bit_(1u << capability) {
    if (syscall(SYS_capget, &header_, data_) != 0)
      return;
    saved_ = data_[0].effective;
    if ((saved_ & bit_) == 0)
      return;
    data_[0].effective = saved_ & ~bit_;
    dropped_ = syscall(SYS_capset, &header_, data_) == 0;
    data_[0].effective = saved_;
  }
  ~ScopedWithoutCapability() {
    if (dropped_)
      syscall(SYS_capset, &header_, data_);
  }
  ScopedWithoutCapability(const ScopedWithoutCapability&) = delete;
  ScopedWithoutCapability& operator=(const ScopedWithoutCapability&) = delete;
  // Whether this thread still holds it (it could not be dropped).
  bool still_held() const { return (saved_ & bit_) != 0 && !dropped_; }

 private:
  std::uint32_t bit_;  // the capabilities used here are < 32: in the first word
  __user_cap_header_struct header_{_LINUX_CAPABILITY_VERSION_3, 0};
  __user_cap_data_struct data_[_LINUX_CAPABILITY_U32S_3]{};
  std::uint32_t saved_ = 0;
  bool dropped_ = false;
};

struct LockedRun {
  bool started = false;
  std::string warnings;
  Nanos start_took = 0;
  std::uint64_t min_cycles = 0;  // over the groups
  long locked_kib = -1;          // VmLck while running
};

// Three groups with try_mlockall, under the current limit; unlocks afterwards (MCL_FUTURE would
// otherwise outlive the test).
LockedRun run_with_mlockall() {
  const RateGroupSpec table[] = {
      {"m5", 5 * kMs, 0, 30}, {"m10", 10 * kMs, kMs, 20}, {"m20", 20 * kMs, 2 * kMs, 10}};
  Recorder a("a"), b("b"), c("c");
  Executive exec(table);
  exec.add(0, a);
  exec.add(1, b);
  exec.add(2, c);
  MonotonicClock clock;
  Executive::RealTimeOptions options = test_options();
  options.try_mlockall = true;
  LockedRun run;
  const Nanos t0 = clock.now();
  run.started = exec.start_real_time(clock, options, &run.warnings);
  run.start_took = clock.now() - t0;
  if (run.started) {
    sleep_ms(120);
    run.locked_kib = status_kib("VmLck");
    exec.request_stop();
    exec.join();
    run.min_cycles = std::min(
        {exec.group_stats(0).cycles, exec.group_stats(1).cycles, exec.group_stats(2).cycles});
  }
  munlockall();
  return run;
}

TEST(ExecutiveRealTime, RefusedMemoryLockingIsWarnedAboutAndRunsAnyway) {
  ScopedMemlockLimit limit(64 * 1024);  // far below the process
  ASSERT_TRUE(limit.ok());
  ScopedWithoutCapability no_ipc_lock(CAP_IPC_LOCK);
  const LockedRun run = run_with_mlockall();
  ASSERT_TRUE(run.started) << run.warnings;
  EXPECT_LT(run.start_took, 2 * kNanosPerSecond);
  EXPECT_GE(run.min_cycles, 2u);  // 120 ms of 20 ms periods
  if (kMlockallIsANoOp) {
    EXPECT_EQ(run.warnings, "");
  } else if (no_ipc_lock.still_held()) {
    EXPECT_EQ(run.warnings, "");
    EXPECT_GT(run.locked_kib, 0);
  } else {
    EXPECT_NE(run.warnings.find("mlockall not permitted (ENOMEM)"), std::string::npos)
        << run.warnings;
    EXPECT_NE(run.warnings.find("ulimit -l"), std::string::npos) << run.warnings;
    EXPECT_EQ(run.locked_kib, 0);
  }
}

TEST(ExecutiveRealTime, MemoryLockingThatFitsTheProcessLeavesRoomForTheGroupThreads) {
  // Room for 16 MiB more than the process maps now: ample for three small group stacks, but not
  // for three 8 MiB default ones, which once were created after locking and failed (EAGAIN).
  const long vm_kib = status_kib("VmSize");
  ASSERT_GT(vm_kib, 0);
  ScopedMemlockLimit limit(static_cast<rlim_t>(vm_kib + 16 * 1024) * 1024);
  if (!limit.ok())
    GTEST_SKIP() << "cannot raise RLIMIT_MEMLOCK to VmSize + 16 MiB here";
  ScopedWithoutCapability no_ipc_lock(CAP_IPC_LOCK);
  const LockedRun run = run_with_mlockall();
  ASSERT_TRUE(run.started) << run.warnings;
  EXPECT_EQ(run.warnings, "");
  EXPECT_LT(run.start_took, 2 * kNanosPerSecond);
  EXPECT_GE(run.min_cycles, 2u);
  if (!kMlockallIsANoOp) {
    EXPECT_GT(run.locked_kib, 0);
  }
}

TEST(ExecutiveRealTime, RefusedSchedFifoFallsBackToNormalThreadsWithOneWarning) {
  // Without CAP_SYS_NICE and with RLIMIT_RTPRIO 0, creating a SCHED_FIFO thread fails (EPERM).
  rlimit rtprio{};
  ASSERT_EQ(getrlimit(RLIMIT_RTPRIO, &rtprio), 0);
  ScopedWithoutCapability no_nice(CAP_SYS_NICE);
  if (no_nice.still_held() || rtprio.rlim_cur != 0)
    GTEST_SKIP() << "SCHED_FIFO cannot be refused here (CAP_SYS_NICE kept or RLIMIT_RTPRIO > 0)";
  const RateGroupSpec table[] = {{"f1", 5 * kMs, 0, 50}, {"f2", 10 * kMs, kMs, 40}};
  PolicyProbe p1, p2;
  Executive exec(table);
  ASSERT_TRUE(exec.add(0, p1));
  ASSERT_TRUE(exec.add(1, p2));
  MonotonicClock clock;
  Executive::RealTimeOptions options = test_options();
  options.try_sched_fifo = true;
  std::string warnings;
  ASSERT_TRUE(exec.start_real_time(clock, options, &warnings)) << warnings;
  sleep_ms(80);
  exec.request_stop();
  exec.join();
  EXPECT_GE(exec.group_stats(0).cycles, 2u);
  EXPECT_GE(exec.group_stats(1).cycles, 2u);
  EXPECT_EQ(warnings,
            "SCHED_FIFO not permitted (EPERM): running with normal priority; run as root or grant "
            "CAP_SYS_NICE / rtprio (ulimit -r, limits.conf)");  // once, not per group
  EXPECT_EQ(p1.policy_.load(), SCHED_OTHER);
  EXPECT_EQ(p2.policy_.load(), SCHED_OTHER);
}

}  // namespace
}  // namespace traverse::rcs
