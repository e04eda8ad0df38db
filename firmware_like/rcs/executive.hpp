// The executive: runs Periodic members in rate groups from a static table, in real time (one
// thread per group, absolute deadlines that never drift, optional SCHED_FIFO and mlockall) or in
// lockstep (one thread, a virtual clock, fixed order, bit-for-bit repeatable, single-stepping).
// DESIGN.md section 3; paper section 5 (every module is a periodic process). See docs/executive.md.
#pragma once

#include <pthread.h>

#include <array>
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <mutex>
#include <span>
#include <string>

#include "firmware_like/rcs/clock.hpp"
#include "firmware_like/rcs/latency_histogram.hpp"
#include "firmware_like/rcs/periodic.hpp"
#include "firmware_like/rcs/time.hpp"

namespace traverse::rcs {

// One row of the static rate-group table. The period is the rational period / period_divisor ns,
// so rates such as 3 Hz (1e9 / 3 ns) are exact: release k is
//   start + offset + floor(k * period / period_divisor),
// computed from k each time, never accumulated, so there is no drift at any rate.
struct RateGroupSpec {
  const char* name;
  Nanos period;  // > 0; whole ns when period_divisor is 1
  Nanos offset;  // >= 0: first release at start + offset (spreads groups within a period)
  int priority;  // SCHED_FIFO priority when permitted (clamped to 1..99; higher preempts)
  std::int64_t period_divisor = 1;
  int cpu = -1;  // real time: the group's thread runs only on this CPU; -1: any
};

// A group running at exactly hz cycles per second (period 1e9 / hz ns).
constexpr RateGroupSpec rate_group_hz(const char* name, std::int64_t hz, Nanos offset,
                                      int priority) {
  return RateGroupSpec{name, kNanosPerSecond, offset, priority, hz};
}

class Executive {
 public:
  static constexpr std::size_t kMaxGroups = 8;
  static constexpr std::size_t kMaxMembersPerGroup = 16;
  // step() / next_release_time() when there is nothing to run.
  static constexpr Nanos kNoCycle = std::numeric_limits<Nanos>::min();
  // Longest single sleep in real time, so that a stop request is seen promptly by slow groups.
  static constexpr Nanos kStopPollInterval = 20 * kNanosPerMilli;
  // Group thread stacks, instead of the 8 MiB default: with mlockall every byte of them is locked
  // and resident. Cycles must not recurse deeply or keep large locals.
  static constexpr std::size_t kThreadStackBytes = 256 * 1024;

  enum class Mode { kIdle, kLockstep, kRealTime, kStopped };

  struct RealTimeOptions {
    bool try_sched_fifo = true;
    bool try_mlockall = true;
    // PR_SET_TIMERSLACK of 1 ns on group threads: without SCHED_FIFO the kernel may otherwise
    // defer each wake-up by up to 50 us to batch timers.
    bool minimal_timer_slack = true;
    // First releases at clock.now() + start_lead + offset, taken once every thread is up and
    // memory is locked.
    Nanos start_lead = 20 * kNanosPerMilli;
    std::size_t thread_stack_bytes = kThreadStackBytes;  // raised to PTHREAD_STACK_MIN if less
  };

  // A member's figures as any thread may read them while running (relaxed atomics; the member's
  // own CycleStats are its group thread's alone): compute time per cycle and deadline misses.
  struct MemberTiming {
    LatencyHistogram compute;
    std::atomic<std::uint32_t> deadline_misses{0};
  };

  struct GroupStats {
    std::uint64_t cycles = 0;    // cycles run
    std::uint64_t slips = 0;     // releases skipped because a cycle (or its wake-up) ran past them
    std::uint64_t overruns = 0;  // cycles that finished after the next release
    Nanos worst_lateness = 0;    // largest wake-up lateness, woke - release (0 in lockstep)
    Nanos last_release = kNoCycle;  // release time of the latest cycle
  };

  // Start-up. Rows beyond kMaxGroups, a period <= 0, a divisor < 1, a negative offset or a cpu
  // outside -1..CPU_SETSIZE-1 make the
  // executive invalid (valid() false; it then never starts).
  explicit Executive(std::span<const RateGroupSpec> groups);
  ~Executive();  // requests stop and joins
  Executive(const Executive&) = delete;
  Executive& operator=(const Executive&) = delete;

  bool valid() const { return valid_; }
  std::size_t group_count() const { return group_count_; }
  const RateGroupSpec& group_spec(std::size_t group) const { return groups_[group].spec; }
  std::size_t member_count(std::size_t group) const;
  Mode mode() const { return mode_.load(std::memory_order_acquire); }

  // Start-up only (before either start): false when the group is full, the index is bad or the
  // executive has started. Members run in the order added.
  bool add(std::size_t group_index, Periodic& member);

  // Release k of a group: start + offset + floor(k * period / period_divisor). Meaningful once
  // started (start_time() is set then).
  Nanos release_time(std::size_t group, std::uint64_t k) const;
  Nanos start_time() const { return start_time_; }

  // Lockstep: the caller's thread runs everything. Sets the clock to start_time.
  bool start_lockstep(VirtualClock& clock, Nanos start_time);
  // The earliest pending release over all groups (kNoCycle when not in lockstep or no groups).
  Nanos next_release_time() const;
  // Advances the clock to the earliest pending release and runs every group due then, in table
  // order, members in add order. Returns that time (kNoCycle when nothing can run).
  Nanos step();
  // Runs every release strictly before end_time, then advances the clock to end_time, so that
  // consecutive calls neither repeat nor skip a release. Returns the number of steps.
  std::uint64_t run_lockstep_until(Nanos end_time);

  // Real time: creates one thread per group (the only allocation), with SCHED_FIFO when asked and
  // permitted, then mlockall when asked. Anything not permitted is described in *warnings (may be
  // null) and the executive runs anyway; false only when a thread cannot be created at all
  // (never because of SCHED_FIFO or memory locking).
  bool start_real_time(Clock& clock, RealTimeOptions options, std::string* warnings);
  // Async-signal-safe: sets a lock-free flag.
  void request_stop() { stop_.store(true, std::memory_order_release); }
  bool stop_requested() const { return stop_.load(std::memory_order_acquire); }
  // Waits for the group threads (no-op in lockstep). Idempotent.
  void join();

  // Race-free from any thread while running. A member's own CycleStats are written by its group
  // thread without synchronisation: read those after join().
  GroupStats group_stats(std::size_t group) const;
  const LatencyHistogram& lateness(std::size_t group) const { return groups_[group].lateness; }
  // Member i of a group (add order) and its live timing; null past the end.
  const Periodic* member(std::size_t group, std::size_t i) const;
  const MemberTiming* member_timing(std::size_t group, std::size_t i) const;

 private:
  struct alignas(64) Group {
    RateGroupSpec spec{};
    std::array<Periodic*, kMaxMembersPerGroup> members{};
    // Taken by add() (start-up): 128 histograms in place would make the executive ~600 KB.
    std::array<std::unique_ptr<MemberTiming>, kMaxMembersPerGroup> timing{};
    std::size_t member_count = 0;
    Nanos base = 0;            // start + offset
    std::uint64_t next_k = 0;  // lockstep: index of the pending release
    std::atomic<std::uint64_t> cycles{0};
    std::atomic<std::uint64_t> slips{0};
    std::atomic<std::uint64_t> overruns{0};
    std::atomic<Nanos> worst_lateness{0};
    std::atomic<Nanos> last_release{kNoCycle};
    LatencyHistogram lateness;
    Executive* owner = nullptr;  // for the thread entry
    pthread_t thread{};
    bool thread_running = false;  // created and not yet joined
  };

  static Nanos release_of(const Group& group, std::uint64_t k);
  static std::uint64_t first_release_after(const Group& group, Nanos t);
  void set_bases(Nanos start_time);
  void run_group_cycle(Group& group, std::uint64_t k, Nanos lateness, bool real_time);
  bool sleep_until_release(Nanos release);
  int create_thread(Group& group, bool sched_fifo, std::size_t stack_bytes);
  static void* thread_entry(void* group);
  void real_time_loop(Group& group);
  void open_start_gate();

  std::array<Group, kMaxGroups> groups_{};
  std::size_t group_count_ = 0;
  bool valid_ = true;
  Nanos start_time_ = 0;
  VirtualClock* virtual_clock_ = nullptr;
  Clock* clock_ = nullptr;
  std::atomic<Mode> mode_{Mode::kIdle};
  std::atomic<bool> stop_{false};
  bool minimal_timer_slack_ = true;
  // Group threads wait here until the bases are set (after thread creation and mlockall).
  std::mutex start_mutex_;
  std::condition_variable start_cv_;
  bool start_gate_open_ = false;
};

}  // namespace traverse::rcs
