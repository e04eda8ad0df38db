// Allocation guard for tests: counts every heap allocation the process makes, so a test can
// assert that a node's steady-state cycle allocates nothing (DESIGN.md section 3).
//
// Plain builds replace operator new/delete and the malloc family (forwarding to glibc's
// allocator). Sanitizer builds keep the sanitizer's allocator and count through its malloc hook,
// because replacing malloc there would hide the sanitizer's own checks.
#pragma once

#include <cstdint>
#include <utility>

namespace traverse::test {

// Allocations (malloc, calloc, realloc, aligned variants, operator new) since the process started,
// from all threads.
std::uint64_t allocation_count();

// Counts the allocations between its construction (the first mark) and count() (the second).
class AllocationGuard {
 public:
  AllocationGuard() : start_(allocation_count()) {}
  std::uint64_t count() const { return allocation_count() - start_; }

 private:
  std::uint64_t start_;
};

// Eigen's own check (EIGEN_RUNTIME_NO_MALLOC): while disallowed, any Eigen heap allocation fails
// an assertion naming it, which points straight at the offending expression. Returns the old value.
bool set_eigen_malloc_allowed(bool allowed);

// Runs `cycle` warmup times, then counts allocations over `iterations` more runs, with Eigen's
// heap allocations disallowed meanwhile.
template <class Fn>
std::uint64_t allocations_in_steady_state(int warmup, int iterations, Fn&& cycle) {
  for (int i = 0; i < warmup; ++i)
    cycle();
  const bool eigen_was_allowed = set_eigen_malloc_allowed(false);
  AllocationGuard guard;
  for (int i = 0; i < iterations; ++i)
    cycle();
  const std::uint64_t count = guard.count();
  set_eigen_malloc_allowed(eigen_was_allowed);
  return count;
}

// True when the guard counts allocations in this build (a self-test checks it really does).
bool allocation_counting_active();

}  // namespace traverse::test
