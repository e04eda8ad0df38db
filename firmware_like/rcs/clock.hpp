// The one clock abstraction the executive schedules on: a monotonic system clock for real time and
// a settable virtual clock for lockstep (simulation, log replay, single-stepping).
// DESIGN.md section 3 (two executive modes, same node code); no module reads the system clock
// itself.
#pragma once

#include <atomic>
#include <ctime>

#include "firmware_like/rcs/time.hpp"

namespace traverse::rcs {

class Clock {
 public:
  virtual ~Clock() = default;
  virtual Nanos now() const = 0;
  // Returns at or after absolute time t on this clock (at once when t has passed).
  virtual void sleep_until(Nanos t) = 0;
};

// CLOCK_MONOTONIC with absolute clock_nanosleep, so sleeps never accumulate error.
class MonotonicClock final : public Clock {
 public:
  Nanos now() const override;
  void sleep_until(Nanos t) override;
};

// Virtual time for lockstep. Time only moves when told to; sleeping is advancing. Atomic so that
// a diagnostics thread may read now() while the lockstep thread advances it.
class VirtualClock final : public Clock {
 public:
  explicit VirtualClock(Nanos start = 0) : now_(start) {}
  Nanos now() const override { return now_.load(std::memory_order_acquire); }
  void sleep_until(Nanos t) override { advance_to(t); }
  // Sets the time, backwards too (start of a run, replay seek).
  void set(Nanos t) { now_.store(t, std::memory_order_release); }
  // Moves the time forward to t; never backwards.
  void advance_to(Nanos t);

 private:
  std::atomic<Nanos> now_;
};

// Monotonic nanoseconds for measuring compute time (even in lockstep). Besides MonotonicClock the
// only reader of the system clock.
Nanos steady_now();

// CPU nanoseconds the calling thread has used (CLOCK_THREAD_CPUTIME_ID). Lockstep measures compute
// time with it: on a shared host, time the thread spent preempted is not the controller's compute.
Nanos thread_cpu_now();

// Nanos <-> timespec. With a 32-bit time_t (armhf) seconds beyond 2^31-1 (about 68 years) do not
// fit: to_timespec then clamps to the largest (or smallest) representable time and reports it.
// Monotonic time counts from boot, so a clamped sleep deadline is "forever", which is what the
// caller asked for. Negative times keep tv_nsec in [0, 1e9) (floor division).
struct TimespecResult {
  timespec value;
  bool clamped;
};
TimespecResult to_timespec(Nanos t);
// Saturates at the Nanos range (a 64-bit time_t can hold about 9e18 s, Nanos only about 292 years).
Nanos from_timespec(const timespec& ts);

}  // namespace traverse::rcs
