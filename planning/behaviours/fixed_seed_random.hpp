// A small fixed-seed pseudo-random generator (SplitMix64) for the SLIPPING behaviour's random
// series of speeds and directions (paper section 5): repeatable run to run and in lockstep
// replays, no allocation, no global state.
#pragma once

#include <cstdint>

namespace traverse::planning::behaviours {

class FixedSeedRandom {
 public:
  explicit FixedSeedRandom(std::uint64_t seed = 0) : state_(seed) {}

  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // In [0, 1), from the top 53 bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  // In [-1, 1).
  double symmetric() { return 2.0 * uniform() - 1.0; }

 private:
  std::uint64_t state_;
};

}  // namespace traverse::planning::behaviours
