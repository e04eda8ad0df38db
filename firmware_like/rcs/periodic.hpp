// The interface between the executive and anything it runs on a rate: one call per cycle, plus
// the cycle-time statistics the executive keeps for it (paper section 5: every module sleeps
// until its cycle starts, reads inputs, computes, writes outputs; DESIGN.md section 3).
#pragma once

#include <cstdint>
#include <limits>

#include "firmware_like/rcs/time.hpp"

namespace traverse::rcs {

struct CycleContext {
  Nanos now = 0;            // scheduled start of this cycle on the executive's clock
  Nanos period = 0;         // of the rate group
  Nanos deadline = 0;       // now + period
  std::uint64_t cycle = 0;  // count of this rate group's cycles, from 0
};

// Measured compute time per cycle. Measured on a monotonic clock even in lockstep, so a lockstep
// run still reports how long its cycles really took.
struct CycleStats {
  Nanos min = std::numeric_limits<Nanos>::max();
  Nanos max = 0;
  Nanos total = 0;
  std::uint64_t cycles = 0;
  std::uint32_t deadline_misses = 0;

  void record(Nanos elapsed, bool missed_deadline) {
    if (elapsed < min)
      min = elapsed;
    if (elapsed > max)
      max = elapsed;
    total += elapsed;
    ++cycles;
    if (missed_deadline)
      ++deadline_misses;
  }
  Nanos mean() const { return cycles == 0 ? 0 : total / static_cast<Nanos>(cycles); }
  Nanos min_or_zero() const { return cycles == 0 ? 0 : min; }
};

class Periodic {
 public:
  virtual ~Periodic() = default;
  virtual const char* name() const = 0;
  // Runs one cycle. Must not allocate, throw or block.
  virtual void run_cycle(const CycleContext& context) = 0;

  CycleStats& stats() { return stats_; }
  const CycleStats& stats() const { return stats_; }

 private:
  CycleStats stats_;
};

}  // namespace traverse::rcs
