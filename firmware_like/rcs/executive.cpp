// The executive's two modes over one cycle routine (DESIGN.md section 3, docs/executive.md).
#include "firmware_like/rcs/executive.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "firmware_like/rcs/thread_start.hpp"

namespace traverse::rcs {

namespace {

static_assert(std::atomic<bool>::is_always_lock_free, "request_stop must be async-signal-safe");

void append_warning(std::string* warnings, const std::string& text) {
  if (warnings == nullptr)
    return;
  if (!warnings->empty())
    warnings->append("\n");
  warnings->append(text);
}

std::string errno_name(int err) {
  switch (err) {
    case EPERM:
      return "EPERM";
    case ENOMEM:
      return "ENOMEM";
    case EINVAL:
      return "EINVAL";
    case EAGAIN:
      return "EAGAIN";
    default:
      return "errno " + std::to_string(err);
  }
}

std::string sched_fifo_warning(const char* group, int err) {
  if (err == EPERM) {
    return "SCHED_FIFO not permitted (EPERM): running with normal priority; run as root or grant "
           "CAP_SYS_NICE / rtprio (ulimit -r, limits.conf)";
  }
  return std::string("SCHED_FIFO for rate group ") + group + " failed (" + errno_name(err) + ": " +
         std::strerror(err) + "): that group runs with normal priority";
}

std::string mlockall_warning(int err) {
  if (err == EPERM || err == ENOMEM) {
    return "mlockall not permitted (" + errno_name(err) +
           "): memory may be paged out and page faults may delay cycles; run as root or grant "
           "CAP_IPC_LOCK, or raise the memlock limit (ulimit -l)";
  }
  return "mlockall failed (" + errno_name(err) + ": " + std::strerror(err) +
         "): memory may be paged out";
}

}  // namespace

Executive::Executive(std::span<const RateGroupSpec> groups) {
  if (groups.size() > kMaxGroups)
    valid_ = false;
  group_count_ = std::min(groups.size(), kMaxGroups);
  for (std::size_t i = 0; i < group_count_; ++i) {
    const RateGroupSpec& spec = groups[i];
    // period * divisor must fit, so that release arithmetic on a remainder cannot overflow.
    if (spec.period <= 0 || spec.period_divisor < 1 || spec.offset < 0 ||
        spec.period > std::numeric_limits<Nanos>::max() / spec.period_divisor || spec.cpu < -1 ||
        spec.cpu >= CPU_SETSIZE) {
      valid_ = false;
    }
    groups_[i].spec = spec;
    if (groups_[i].spec.name == nullptr)
      groups_[i].spec.name = "";
  }
}

Executive::~Executive() {
  request_stop();
  join();
}

std::size_t Executive::member_count(std::size_t group) const {
  return group < group_count_ ? groups_[group].member_count : 0;
}

bool Executive::add(std::size_t group_index, Periodic& member) {
  if (mode() != Mode::kIdle || group_index >= group_count_)
    return false;
  Group& group = groups_[group_index];
  if (group.member_count >= kMaxMembersPerGroup)
    return false;
  group.timing[group.member_count] = std::make_unique<MemberTiming>();
  group.members[group.member_count++] = &member;
  return true;
}

const Periodic* Executive::member(std::size_t group, std::size_t i) const {
  return group < group_count_ && i < groups_[group].member_count ? groups_[group].members[i]
                                                                 : nullptr;
}

const Executive::MemberTiming* Executive::member_timing(std::size_t group, std::size_t i) const {
  return group < group_count_ && i < groups_[group].member_count ? groups_[group].timing[i].get()
                                                                 : nullptr;
}

Nanos Executive::release_of(const Group& group, std::uint64_t k) {
  // floor(k * P / D) without forming k * P: k = q * D + r gives q * P + floor(r * P / D).
  const Nanos period = group.spec.period;
  const auto divisor = static_cast<std::uint64_t>(group.spec.period_divisor);
  const auto q = static_cast<Nanos>(k / divisor);
  const auto r = static_cast<Nanos>(k % divisor);
  return group.base + q * period + (r * period) / group.spec.period_divisor;
}

std::uint64_t Executive::first_release_after(const Group& group, Nanos t) {
  const Nanos x = t - group.base;
  if (x < 0)
    return 0;
  const Nanos period = group.spec.period;
  const Nanos divisor = group.spec.period_divisor;
  // floor(x * D / P), again without the overflowing product; then settle the rounding.
  auto k = static_cast<std::uint64_t>((x / period) * divisor + ((x % period) * divisor) / period);
  while (release_of(group, k) <= t)
    ++k;
  while (k > 0 && release_of(group, k - 1) > t)
    --k;
  return k;
}

Nanos Executive::release_time(std::size_t group, std::uint64_t k) const {
  return group < group_count_ ? release_of(groups_[group], k) : kNoCycle;
}

void Executive::set_bases(Nanos start_time) {
  start_time_ = start_time;
  for (std::size_t i = 0; i < group_count_; ++i) {
    groups_[i].base = start_time + groups_[i].spec.offset;
    groups_[i].next_k = 0;
  }
}

void Executive::run_group_cycle(Group& group, std::uint64_t k, Nanos lateness, bool real_time) {
  const Nanos release = release_of(group, k);
  const Nanos next_release = release_of(group, k + 1);
  const Nanos period = next_release - release;
  const std::uint64_t cycle = group.cycles.load(std::memory_order_relaxed);
  const CycleContext context{release, period, next_release, cycle};

  // A member misses its deadline when it finishes more than a period after the release. In real
  // time that is read on the executive's clock; in lockstep the virtual clock stands still during
  // a cycle, so the thread's measured CPU time since the cycle began counts instead (time spent
  // preempted by other processes on a shared host is not compute time).
  const auto measure = real_time ? steady_now : thread_cpu_now;
  const Nanos cycle_start = measure();
  Nanos t = cycle_start;
  Nanos finish = lateness;  // since release
  for (std::size_t i = 0; i < group.member_count; ++i) {
    Periodic& member = *group.members[i];
    const Nanos before = t;
    member.run_cycle(context);
    t = measure();
    finish = real_time ? clock_->now() - release : t - cycle_start;
    member.stats().record(t - before, finish > period);
    MemberTiming& timing = *group.timing[i];
    timing.compute.record(t - before);
    if (finish > period)
      timing.deadline_misses.store(timing.deadline_misses.load(std::memory_order_relaxed) + 1,
                                   std::memory_order_relaxed);
  }

  group.lateness.record(lateness);
  if (lateness > group.worst_lateness.load(std::memory_order_relaxed)) {
    group.worst_lateness.store(lateness, std::memory_order_relaxed);
  }
  if (finish > period) {
    group.overruns.store(group.overruns.load(std::memory_order_relaxed) + 1,
                         std::memory_order_relaxed);
  }
  group.last_release.store(release, std::memory_order_relaxed);
  group.cycles.store(cycle + 1, std::memory_order_release);
}

// ---------------------------------------------------------------------------------------------
// Lockstep

bool Executive::start_lockstep(VirtualClock& clock, Nanos start_time) {
  if (!valid_ || mode() != Mode::kIdle)
    return false;
  virtual_clock_ = &clock;
  clock_ = &clock;
  clock.set(start_time);
  set_bases(start_time);
  mode_.store(Mode::kLockstep, std::memory_order_release);
  return true;
}

Nanos Executive::next_release_time() const {
  if (mode() != Mode::kLockstep)
    return kNoCycle;
  Nanos earliest = kNoCycle;
  for (std::size_t i = 0; i < group_count_; ++i) {
    const Nanos t = release_of(groups_[i], groups_[i].next_k);
    if (earliest == kNoCycle || t < earliest)
      earliest = t;
  }
  return earliest;
}

Nanos Executive::step() {
  const Nanos t = next_release_time();
  if (t == kNoCycle)
    return kNoCycle;
  virtual_clock_->advance_to(t);
  for (std::size_t i = 0; i < group_count_; ++i) {
    Group& group = groups_[i];
    if (release_of(group, group.next_k) != t)
      continue;
    run_group_cycle(group, group.next_k, 0, false);
    ++group.next_k;
  }
  return t;
}

std::uint64_t Executive::run_lockstep_until(Nanos end_time) {
  if (mode() != Mode::kLockstep)
    return 0;
  std::uint64_t steps = 0;
  for (;;) {
    const Nanos t = next_release_time();
    if (t == kNoCycle || t >= end_time)
      break;
    step();
    ++steps;
  }
  virtual_clock_->advance_to(end_time);
  return steps;
}

// ---------------------------------------------------------------------------------------------
// Real time

bool Executive::start_real_time(Clock& clock, RealTimeOptions options, std::string* warnings) {
  if (!valid_) {
    append_warning(warnings, "executive: invalid rate-group table; not started");
    return false;
  }
  if (mode() != Mode::kIdle) {
    append_warning(warnings, "executive: already started");
    return false;
  }
  clock_ = &clock;
  minimal_timer_slack_ = options.minimal_timer_slack;
  stop_.store(false, std::memory_order_release);
  mode_.store(Mode::kRealTime, std::memory_order_release);

  // SCHED_FIFO is set through the thread attributes, so a group never runs a moment at normal
  // priority; when refused, the same group is created again as a normal thread.
  bool fifo_refused = !options.try_sched_fifo;
  for (std::size_t i = 0; i < group_count_; ++i) {
    Group& group = groups_[i];
    int rc = create_thread(group, !fifo_refused, options.thread_stack_bytes);
    if (rc != 0 && !fifo_refused) {
      append_warning(warnings, sched_fifo_warning(group.spec.name, rc));
      // Not permitted for one means not permitted for any: say it once.
      if (rc == EPERM)
        fifo_refused = true;
      rc = create_thread(group, false, options.thread_stack_bytes);
    }
    if (rc != 0) {
      append_warning(warnings, std::string("executive: cannot create thread for rate group ") +
                                   group.spec.name + " (" + errno_name(rc) +
                                   "): " + std::strerror(rc));
      request_stop();
      open_start_gate();
      join();
      return false;
    }
    char thread_name[16] = {};  // the kernel's limit, with the terminator
    std::strncpy(thread_name, group.spec.name, sizeof(thread_name) - 1);
    pthread_setname_np(group.thread, thread_name);
  }

  // Locked only now that every thread exists: MCL_CURRENT then also makes their (small) stacks
  // resident, and no thread creation can fail for want of lockable memory. A refusal leaves
  // nothing locked (the limit is checked up front), so the executive runs unlocked.
  if (options.try_mlockall && mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
    append_warning(warnings, mlockall_warning(errno));

  set_bases(clock.now() + options.start_lead);
  open_start_gate();
  return true;
}

int Executive::create_thread(Group& group, bool sched_fifo, std::size_t stack_bytes) {
  pthread_attr_t attr;
  int rc = pthread_attr_init(&attr);
  if (rc != 0)
    return rc;
  const auto min_stack = static_cast<std::size_t>(PTHREAD_STACK_MIN);
  rc = pthread_attr_setstacksize(&attr, std::max(stack_bytes, min_stack));
  if (rc == 0 && sched_fifo) {
    sched_param param{};
    param.sched_priority = std::clamp(group.spec.priority, sched_get_priority_min(SCHED_FIFO),
                                      sched_get_priority_max(SCHED_FIFO));
    rc = pthread_attr_setinheritsched(&attr, PTHREAD_EXPLICIT_SCHED);
    if (rc == 0)
      rc = pthread_attr_setschedpolicy(&attr, SCHED_FIFO);
    if (rc == 0)
      rc = pthread_attr_setschedparam(&attr, &param);
  }
  if (rc == 0 && group.spec.cpu >= 0) {
    cpu_set_t cpus;
    CPU_ZERO(&cpus);
    CPU_SET(static_cast<unsigned>(group.spec.cpu), &cpus);
    rc = pthread_attr_setaffinity_np(&attr, sizeof cpus, &cpus);
  }
  group.owner = this;
  if (rc == 0)
    rc = start_thread_and_wait(group.thread, &attr, &Executive::thread_entry, &group);
  pthread_attr_destroy(&attr);
  group.thread_running = rc == 0;
  return rc;
}

void* Executive::thread_entry(void* group) {
  Group& g = *static_cast<Group*>(group);
  g.owner->real_time_loop(g);
  return nullptr;
}

void Executive::open_start_gate() {
  {
    const std::lock_guard<std::mutex> lock(start_mutex_);
    start_gate_open_ = true;
  }
  start_cv_.notify_all();
}

bool Executive::sleep_until_release(Nanos release) {
  while (!stop_requested()) {
    const Nanos now = clock_->now();
    if (now >= release)
      return true;
    if (release - now <= kStopPollInterval) {
      clock_->sleep_until(release);
      return !stop_requested();
    }
    // An intermediate wake-up only; the release itself stays absolute.
    clock_->sleep_until(now + kStopPollInterval);
  }
  return false;
}

void Executive::real_time_loop(Group& group) {
  if (minimal_timer_slack_)
    prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);
  {
    // The bases are written after the threads are created; the gate orders that write before
    // the reads below.
    std::unique_lock<std::mutex> lock(start_mutex_);
    start_cv_.wait(lock, [this] { return start_gate_open_; });
  }
  std::uint64_t k = 0;
  while (sleep_until_release(release_of(group, k))) {
    const Nanos release = release_of(group, k);
    run_group_cycle(group, k, clock_->now() - release, true);
    // Releases that passed during the cycle are missed: count them and take the next future
    // one, rather than running a burst of late cycles.
    const std::uint64_t next = first_release_after(group, clock_->now());
    if (next > k + 1) {
      group.slips.store(group.slips.load(std::memory_order_relaxed) + (next - (k + 1)),
                        std::memory_order_relaxed);
      k = next;
    } else {
      k = k + 1;
    }
  }
}

void Executive::join() {
  for (std::size_t i = 0; i < group_count_; ++i) {
    Group& group = groups_[i];
    if (group.thread_running) {
      pthread_join(group.thread, nullptr);
      group.thread_running = false;
    }
  }
  if (mode() == Mode::kRealTime)
    mode_.store(Mode::kStopped, std::memory_order_release);
}

Executive::GroupStats Executive::group_stats(std::size_t group) const {
  GroupStats stats;
  if (group >= group_count_)
    return stats;
  const Group& g = groups_[group];
  stats.cycles = g.cycles.load(std::memory_order_acquire);
  stats.slips = g.slips.load(std::memory_order_relaxed);
  stats.overruns = g.overruns.load(std::memory_order_relaxed);
  stats.worst_lateness = g.worst_lateness.load(std::memory_order_relaxed);
  stats.last_release = g.last_release.load(std::memory_order_relaxed);
  return stats;
}

}  // namespace traverse::rcs
