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

// Bytes the heap holds for live allocations: glibc's mallinfo2 (in-use arena chunks plus mmapped
// blocks) or, under a sanitizer, its allocator's own count. Measured before and after start-up it
// gives what start-up took (`traverse run` prints the controller's). Takes the allocator's locks:
// start-up and reports only, never a cycle.
std::uint64_t heap_bytes_in_use();

}  // namespace traverse::rcs
