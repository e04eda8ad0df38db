// Real-time executive on real threads: cycle counts, prompt stop, releases exactly on the
// computed schedule (lateness kept apart), slips instead of bursts, no allocation while running.
// Tolerances are loose on purpose: this runs on a loaded 2-core machine and under qemu.
#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <string>
#include <thread>

#include "firmware_like/rcs/clock.hpp"
#include "firmware_like/rcs/executive.hpp"
#include "firmware_like/rcs/periodic.hpp"
#include "tests/support/alloc_guard.hpp"

namespace traverse::rcs {
namespace {

constexpr Nanos kMs = kNanosPerMilli;

// Safe defaults for tests: mlockall would try to lock the sanitizers' huge shadow mappings, and
// SCHED_FIFO is exercised by its own test only.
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

}  // namespace
}  // namespace traverse::rcs
