// Time as the kernel sees it: signed 64-bit nanoseconds on a monotonic (or virtual) time base.
// 64 bits everywhere, so armhf's 32-bit time_t and long never truncate a timestamp.
// Paper section 5: every module is a periodic process with a cycle period.
#pragma once

#include <cstdint>

namespace traverse::rcs {

using Nanos = std::int64_t;

constexpr Nanos kNanosPerMicro = 1'000;
constexpr Nanos kNanosPerMilli = 1'000'000;
constexpr Nanos kNanosPerSecond = 1'000'000'000;

// Truncates where hz does not divide 1e9 (3 Hz gives 333333333 ns): fine for a timeout, but a rate
// group must use rate_group_hz() (executive.hpp), whose releases are exact.
constexpr Nanos period_from_hz(std::int64_t hz) {
  return kNanosPerSecond / hz;
}
constexpr double to_seconds(Nanos t) {
  return static_cast<double>(t) / 1e9;
}

}  // namespace traverse::rcs
