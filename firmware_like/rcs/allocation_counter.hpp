// Counts every heap allocation the process makes (DESIGN.md section 3: no allocation after
// start-up), for the tests' allocation guard and for the programs' own reports (`traverse run`
// prints allocations_after_start). Linking this library replaces operator new/delete and the
// malloc family, forwarding to glibc's allocator; sanitizer builds keep the sanitizer's allocator
// and count through its malloc hook, because replacing malloc there would hide its checks.
#pragma once

#include <cstdint>

namespace traverse::rcs {

// Allocations (malloc, calloc, realloc, aligned variants, operator new) since the process
// started, from all threads. Never allocates or locks.
std::uint64_t allocation_count();

// Helper threads outside every cycle (the background saver, the recorder's writer, capture and
// serial relays) mark themselves at their start (rcs::mark_helper_thread, thread_start.hpp);
// their allocations are then also counted apart, so that a run's "allocations after start" is
// the control loop's (DESIGN.md section 3), and a helper's lazy first-use allocations (a new
// thread's run-time set-up under a sanitizer) can never be blamed on the cycles. The helpers' own
// steady state is proven allocation-free by their tests, and their count is reported beside the
// control loop's.
// Allocations made by threads marked as helpers, since the process started.
std::uint64_t helper_allocation_count();
// allocation_count() less helper_allocation_count(): the cycles' threads and the main thread.
inline std::uint64_t control_allocation_count() {
  // Read in this order, a helper allocating in between is never counted as the control loop's.
  const std::uint64_t helpers = helper_allocation_count();
  const std::uint64_t all = allocation_count();
  return all > helpers ? all - helpers : 0;
}

// Bytes the heap holds for live allocations: glibc's mallinfo2 (in-use arena chunks plus mmapped
// blocks) or, under a sanitizer, its allocator's own count. Measured before and after start-up it
// gives what start-up took (`traverse run` prints the controller's). Takes the allocator's locks:
// start-up and reports only, never a cycle.
std::uint64_t heap_bytes_in_use();

}  // namespace traverse::rcs
