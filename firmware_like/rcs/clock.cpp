// Clocks: CLOCK_MONOTONIC for real time, virtual time for lockstep (DESIGN.md section 3).
#include "firmware_like/rcs/clock.hpp"

#include <cerrno>
#include <limits>

namespace traverse::rcs {

namespace {

using TimeT = decltype(timespec{}.tv_sec);

Nanos read_monotonic() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return from_timespec(ts);
}

}  // namespace

TimespecResult to_timespec(Nanos t) {
  Nanos sec = t / kNanosPerSecond;
  Nanos nsec = t % kNanosPerSecond;
  if (nsec < 0) {  // floor, so that tv_nsec is never negative
    nsec += kNanosPerSecond;
    sec -= 1;
  }
  constexpr Nanos kMaxSec = static_cast<Nanos>(std::numeric_limits<TimeT>::max());
  constexpr Nanos kMinSec = static_cast<Nanos>(std::numeric_limits<TimeT>::min());
  TimespecResult result{};
  if (sec > kMaxSec) {
    result.value.tv_sec = std::numeric_limits<TimeT>::max();
    result.value.tv_nsec = kNanosPerSecond - 1;
    result.clamped = true;
  } else if (sec < kMinSec) {
    result.value.tv_sec = std::numeric_limits<TimeT>::min();
    result.value.tv_nsec = 0;
    result.clamped = true;
  } else {
    result.value.tv_sec = static_cast<TimeT>(sec);
    result.value.tv_nsec = static_cast<decltype(result.value.tv_nsec)>(nsec);
    result.clamped = false;
  }
  return result;
}

Nanos from_timespec(const timespec& ts) {
  constexpr Nanos kMax = std::numeric_limits<Nanos>::max();
  constexpr Nanos kMin = std::numeric_limits<Nanos>::min();
  const Nanos sec = static_cast<Nanos>(ts.tv_sec);
  const Nanos nsec = static_cast<Nanos>(ts.tv_nsec);  // [0, 1e9)
  if (sec >= 0) {
    if (sec > (kMax - nsec) / kNanosPerSecond)
      return kMax;
    return sec * kNanosPerSecond + nsec;
  }
  // Negative: borrow a second so that the product stays in range down to the Nanos minimum.
  const Nanos whole = sec + 1;
  const Nanos part = nsec - kNanosPerSecond;
  if (whole < (kMin - part) / kNanosPerSecond)
    return kMin;
  return whole * kNanosPerSecond + part;
}

Nanos MonotonicClock::now() const {
  return read_monotonic();
}

void MonotonicClock::sleep_until(Nanos t) {
  const timespec deadline = to_timespec(t).value;
  // Absolute deadline: a signal only interrupts, the retry sleeps to the same instant.
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, nullptr) == EINTR) {
  }
}

void VirtualClock::advance_to(Nanos t) {
  Nanos current = now_.load(std::memory_order_relaxed);
  while (current < t && !now_.compare_exchange_weak(current, t, std::memory_order_acq_rel,
                                                    std::memory_order_relaxed)) {
  }
}

Nanos steady_now() {
  return read_monotonic();
}

Nanos thread_cpu_now() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<Nanos>(ts.tv_sec) * kNanosPerSecond + ts.tv_nsec;
}

}  // namespace traverse::rcs
