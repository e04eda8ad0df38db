// Lockstep executive: a fixed, repeatable order (table order, then add order), exact release
// times with no drift (also for periods that are not whole nanoseconds), single-stepping,
// cycle statistics, and no allocation per step.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <cstring>
#include <memory>

#include "firmware_like/rcs/clock.hpp"
#include "firmware_like/rcs/executive.hpp"
#include "firmware_like/rcs/periodic.hpp"
#include "tests/support/alloc_guard.hpp"

namespace traverse::rcs {
namespace {

struct TraceEntry {
  Nanos time;
  const char* member;
  std::uint64_t cycle;
};

struct Trace {
  static constexpr std::size_t kCapacity = 1024;
  std::array<TraceEntry, kCapacity> entries{};
  std::size_t size = 0;
  void push(const TraceEntry& e) {
    if (size < kCapacity)
      entries[size++] = e;
  }
};

bool same(const TraceEntry& a, const TraceEntry& b) {
  return a.time == b.time && std::strcmp(a.member, b.member) == 0 && a.cycle == b.cycle;
}

class TraceMember final : public Periodic {
 public:
  TraceMember(const char* name, Trace* trace) : name_(name), trace_(trace) {}
  const char* name() const override { return name_; }
  void run_cycle(const CycleContext& context) override {
    trace_->push({context.now, name_, context.cycle});
  }

 private:
  const char* name_;
  Trace* trace_;
};

// Checks each release against an independent formula as it runs.
class ReleaseChecker final : public Periodic {
 public:
  ReleaseChecker(Nanos base, Nanos numerator, std::int64_t divisor)
      : base_(base), numerator_(numerator), divisor_(divisor) {}
  const char* name() const override { return "checker"; }
  void run_cycle(const CycleContext& c) override {
    const auto k = static_cast<Nanos>(c.cycle);
    if (c.now != base_ + (k * numerator_) / divisor_)
      ++errors;
    if (c.deadline != base_ + ((k + 1) * numerator_) / divisor_)
      ++errors;
    if (c.deadline != c.now + c.period)
      ++errors;
    if (c.cycle != cycles_seen)
      ++errors;
    if (c.period < min_period)
      min_period = c.period;
    if (c.period > max_period)
      max_period = c.period;
    period_sum += c.period;
    last_now = c.now;
    ++cycles_seen;
  }
  std::uint64_t errors = 0;
  std::uint64_t cycles_seen = 0;
  Nanos last_now = 0;
  Nanos period_sum = 0;
  Nanos min_period = INT64_MAX;
  Nanos max_period = 0;

 private:
  Nanos base_;
  Nanos numerator_;
  std::int64_t divisor_;
};

// Spins until it has used `spin` of CPU time: a member slower than its period.
class Spinner final : public Periodic {
 public:
  explicit Spinner(Nanos spin) : spin_(spin) {}
  const char* name() const override { return "spinner"; }
  void run_cycle(const CycleContext&) override {
    const Nanos until = thread_cpu_now() + spin_;
    while (thread_cpu_now() < until) {
    }
  }

 private:
  Nanos spin_;
};

constexpr Nanos kMs = kNanosPerMilli;

// Table order deliberately not by rate; slow5 and mid10 share a 20 ms offset so that all three
// groups coincide at 20 ms, 220 ms, ...
constexpr std::array<RateGroupSpec, 3> kTable{{
    {"slow5", 200 * kMs, 20 * kMs, 10},
    {"fast50", 20 * kMs, 0, 30},
    {"mid10", 100 * kMs, 20 * kMs, 20},
}};

constexpr Nanos kStart = 1'000'000;  // not zero, so release times are not accidentally relative

// A run of the table for one virtual second; fresh state each time.
void run_table(Trace* trace) {
  TraceMember a("A", trace), b("B", trace), c("C", trace), d("D", trace), e("E", trace);
  Executive exec(kTable);
  ASSERT_TRUE(exec.valid());
  ASSERT_TRUE(exec.add(1, a));
  ASSERT_TRUE(exec.add(1, b));
  ASSERT_TRUE(exec.add(2, c));
  ASSERT_TRUE(exec.add(0, d));
  ASSERT_TRUE(exec.add(0, e));
  VirtualClock clock;
  ASSERT_TRUE(exec.start_lockstep(clock, kStart));
  exec.run_lockstep_until(kStart + kNanosPerSecond);
  EXPECT_EQ(clock.now(), kStart + kNanosPerSecond);
}

TEST(ExecutiveLockstep, OrderIsTableThenAddOrderAndMatchesAnIndependentSchedule) {
  Trace trace;
  run_table(&trace);

  // Brute force over every millisecond: who is due, in table order then add order.
  Trace expected;
  const std::array<std::array<const char*, 2>, 3> members{{{"D", "E"}, {"A", "B"}, {"C", nullptr}}};
  for (Nanos t = 0; t < kNanosPerSecond; t += kMs) {
    for (std::size_t g = 0; g < kTable.size(); ++g) {
      const Nanos since = t - kTable[g].offset;
      if (since < 0 || since % kTable[g].period != 0)
        continue;
      for (const char* m : members[g]) {
        if (m != nullptr) {
          expected.push({kStart + t, m, static_cast<std::uint64_t>(since / kTable[g].period)});
        }
      }
    }
  }
  // fast50: 50 cycles x 2 members; slow5: 5 x 2; mid10: 10 x 1 (the 20 ms offset still fits 10).
  ASSERT_EQ(expected.size, 50u * 2 + 5u * 2 + 10u * 1);
  ASSERT_EQ(trace.size, expected.size);
  for (std::size_t i = 0; i < trace.size; ++i) {
    EXPECT_TRUE(same(trace.entries[i], expected.entries[i]))
        << "entry " << i << ": got " << trace.entries[i].time << " " << trace.entries[i].member
        << " " << trace.entries[i].cycle << ", want " << expected.entries[i].time << " "
        << expected.entries[i].member << " " << expected.entries[i].cycle;
  }
  // The 20 ms instant spelled out: slow5 (D, E), fast50 (A, B), mid10 (C).
  ASSERT_GE(trace.size, 7u);
  const char* at20[] = {"D", "E", "A", "B", "C"};
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(trace.entries[2 + i].time, kStart + 20 * kMs);
    EXPECT_STREQ(trace.entries[2 + i].member, at20[i]);
  }
}

TEST(ExecutiveLockstep, TwoRunsGiveIdenticalTraces) {
  auto first = std::make_unique<Trace>();
  auto second = std::make_unique<Trace>();
  run_table(first.get());
  run_table(second.get());
  ASSERT_EQ(first->size, second->size);
  for (std::size_t i = 0; i < first->size; ++i) {
    EXPECT_TRUE(same(first->entries[i], second->entries[i])) << i;
  }
}

TEST(ExecutiveLockstep, StepSingleStepsAndAdvancesTheClock) {
  Trace trace;
  TraceMember a("A", &trace), b("B", &trace), c("C", &trace), d("D", &trace);
  Executive exec(kTable);
  ASSERT_TRUE(exec.add(1, a));
  ASSERT_TRUE(exec.add(1, b));
  ASSERT_TRUE(exec.add(2, c));
  ASSERT_TRUE(exec.add(0, d));
  EXPECT_EQ(exec.step(), Executive::kNoCycle);  // not started
  VirtualClock clock(-77);
  ASSERT_TRUE(exec.start_lockstep(clock, kStart));
  EXPECT_EQ(clock.now(), kStart);
  EXPECT_FALSE(exec.add(0, a));  // start-up is over

  EXPECT_EQ(exec.next_release_time(), kStart);
  EXPECT_EQ(exec.step(), kStart);  // fast50 alone
  EXPECT_EQ(clock.now(), kStart);
  EXPECT_EQ(trace.size, 2u);

  EXPECT_EQ(exec.next_release_time(), kStart + 20 * kMs);
  EXPECT_EQ(exec.step(), kStart + 20 * kMs);  // all three groups in one step
  EXPECT_EQ(clock.now(), kStart + 20 * kMs);
  ASSERT_EQ(trace.size, 6u);
  EXPECT_STREQ(trace.entries[2].member, "D");
  EXPECT_STREQ(trace.entries[3].member, "A");
  EXPECT_STREQ(trace.entries[4].member, "B");
  EXPECT_STREQ(trace.entries[5].member, "C");

  EXPECT_EQ(exec.step(), kStart + 40 * kMs);
  EXPECT_EQ(trace.size, 8u);
  EXPECT_EQ(exec.group_stats(1).cycles, 3u);
  EXPECT_EQ(exec.group_stats(0).cycles, 1u);
  EXPECT_EQ(exec.group_stats(2).cycles, 1u);
  EXPECT_EQ(exec.group_stats(1).last_release, kStart + 40 * kMs);
  EXPECT_EQ(exec.group_stats(1).slips, 0u);
  EXPECT_EQ(exec.lateness(1).count(), 3u);
  EXPECT_EQ(exec.lateness(1).max(), 0);  // virtual time is never late

  // run_lockstep_until is half-open: a release at end_time waits for the next call.
  EXPECT_EQ(exec.run_lockstep_until(kStart + 60 * kMs), 0u);
  EXPECT_EQ(clock.now(), kStart + 60 * kMs);
  EXPECT_EQ(exec.run_lockstep_until(kStart + 60 * kMs + 1), 1u);
  EXPECT_EQ(exec.group_stats(1).last_release, kStart + 60 * kMs);
}

TEST(ExecutiveLockstep, OneKilohertzReleasesAreExactAfterTenThousandCycles) {
  constexpr Nanos kOffset = 250 * kNanosPerMicro;
  constexpr Nanos kStart1 = 5 * kNanosPerSecond + 3;
  const RateGroupSpec table[] = {{"k1", kNanosPerMilli, kOffset, 1}};
  ReleaseChecker checker(kStart1 + kOffset, kNanosPerMilli, 1);
  Executive exec(table);
  ASSERT_TRUE(exec.add(0, checker));
  VirtualClock clock;
  ASSERT_TRUE(exec.start_lockstep(clock, kStart1));
  // Releases kStart1 + kOffset + k ms for k = 0..9999 are before this end; k = 10000 is not.
  const Nanos end = kStart1 + kOffset + 10'000 * kNanosPerMilli;
  EXPECT_EQ(exec.run_lockstep_until(end), 10'000u);
  EXPECT_EQ(checker.errors, 0u);
  EXPECT_EQ(checker.cycles_seen, 10'000u);
  EXPECT_EQ(checker.last_now, kStart1 + kOffset + 9'999 * kNanosPerMilli);
  EXPECT_EQ(exec.release_time(0, 10'000), end);
  EXPECT_EQ(exec.next_release_time(), end);
  EXPECT_EQ(checker.stats().cycles, 10'000u);
}

TEST(ExecutiveLockstep, ThreeHertzIsExactWithARationalPeriod) {
  // 1 s / 3 is not a whole number of ns. An accumulated 333333333 ns period would be 1 us behind
  // after 3000 cycles; release k = floor(k * 1e9 / 3) is exact for every k.
  static_assert(3000 * period_from_hz(3) != 1000 * kNanosPerSecond);
  constexpr Nanos kOffset = 7 * kMs;
  const RateGroupSpec table[] = {rate_group_hz("three", 3, kOffset, 1)};
  ReleaseChecker checker(kStart + kOffset, kNanosPerSecond, 3);
  Executive exec(table);
  ASSERT_TRUE(exec.add(0, checker));
  VirtualClock clock;
  ASSERT_TRUE(exec.start_lockstep(clock, kStart));
  exec.run_lockstep_until(kStart + 1000 * kNanosPerSecond);
  EXPECT_EQ(checker.errors, 0u);
  EXPECT_EQ(checker.cycles_seen, 3000u);
  EXPECT_EQ(checker.min_period, 333'333'333);
  EXPECT_EQ(checker.max_period, 333'333'334);
  EXPECT_EQ(checker.period_sum, 1000 * kNanosPerSecond);  // exactly 1000 s in 3000 cycles
  EXPECT_EQ(exec.release_time(0, 3000), kStart + kOffset + 1000 * kNanosPerSecond);
  EXPECT_EQ(exec.release_time(0, 3'000'000'000ULL),
            kStart + kOffset + 1'000'000'000 * kNanosPerSecond);  // ~31 years: no overflow
}

TEST(ExecutiveLockstep, RecordsCycleStatsAndDeadlineMissesFromTheRelease) {
  const RateGroupSpec table[] = {{"k1", kNanosPerMilli, 0, 1}, {"slow", 100 * kMs, 0, 1}};
  Trace trace;
  Spinner spinner(3 * kNanosPerMilli / 2);  // 1.5 ms compute in a 1 ms group
  TraceMember after("after", &trace);       // fast itself, but finishes late
  TraceMember other("other", &trace);
  Executive exec(table);
  ASSERT_TRUE(exec.add(0, spinner));
  ASSERT_TRUE(exec.add(0, after));
  ASSERT_TRUE(exec.add(1, other));
  VirtualClock clock;
  ASSERT_TRUE(exec.start_lockstep(clock, 0));
  exec.run_lockstep_until(3 * kNanosPerMilli);
  EXPECT_EQ(spinner.stats().cycles, 3u);
  EXPECT_EQ(spinner.stats().deadline_misses, 3u);
  EXPECT_GE(spinner.stats().min_or_zero(), 3 * kNanosPerMilli / 2);
  EXPECT_EQ(after.stats().cycles, 3u);
  EXPECT_EQ(after.stats().deadline_misses, 3u);  // measured from the release, not its own start
  EXPECT_LT(after.stats().max, kNanosPerMilli);
  EXPECT_EQ(other.stats().cycles, 1u);
  EXPECT_EQ(exec.group_stats(0).overruns, 3u);
  EXPECT_EQ(exec.group_stats(0).slips, 0u);  // lockstep never slips: virtual time waits
}

TEST(ExecutiveLockstep, StepsDoNotAllocate) {
  const RateGroupSpec table[] = {{"k1", kNanosPerMilli, 0, 1}, rate_group_hz("three", 3, 0, 1)};
  Trace trace;
  TraceMember a("A", &trace), b("B", &trace);
  ReleaseChecker checker(0, kNanosPerSecond, 3);
  Executive exec(table);
  ASSERT_TRUE(exec.add(0, a));
  ASSERT_TRUE(exec.add(1, b));
  ASSERT_TRUE(exec.add(1, checker));
  VirtualClock clock;
  ASSERT_TRUE(exec.start_lockstep(clock, 0));
  EXPECT_EQ(traverse::test::allocations_in_steady_state(10, 5000, [&] { exec.step(); }), 0u);
  Nanos end = clock.now();
  EXPECT_EQ(traverse::test::allocations_in_steady_state(
                2, 50, [&] { exec.run_lockstep_until(end += 10 * kNanosPerMilli); }),
            0u);
  EXPECT_EQ(checker.errors, 0u);
}

TEST(ExecutiveLockstep, RejectsBadTablesAndFullGroups) {
  const RateGroupSpec zero_period[] = {{"bad", 0, 0, 1}};
  EXPECT_FALSE(Executive(zero_period).valid());
  const RateGroupSpec negative_offset[] = {{"bad", kMs, -1, 1}};
  EXPECT_FALSE(Executive(negative_offset).valid());
  const RateGroupSpec zero_divisor[] = {{"bad", kMs, 0, 1, 0}};
  EXPECT_FALSE(Executive(zero_divisor).valid());
  std::array<RateGroupSpec, Executive::kMaxGroups + 1> too_many{};
  for (auto& spec : too_many)
    spec = {"g", kMs, 0, 1};
  Executive overfull(too_many);
  EXPECT_FALSE(overfull.valid());
  VirtualClock clock;
  EXPECT_FALSE(overfull.start_lockstep(clock, 0));

  const RateGroupSpec one[] = {{"g", kMs, 0, 1}};
  Executive exec(one);
  Trace trace;
  TraceMember m("m", &trace);
  EXPECT_FALSE(exec.add(1, m));  // no such group
  for (std::size_t i = 0; i < Executive::kMaxMembersPerGroup; ++i)
    EXPECT_TRUE(exec.add(0, m));
  EXPECT_FALSE(exec.add(0, m));  // full
  EXPECT_EQ(exec.member_count(0), Executive::kMaxMembersPerGroup);
}

}  // namespace
}  // namespace traverse::rcs
