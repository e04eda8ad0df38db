// Starting a helper thread so that its own start-up is over before the caller goes on (DESIGN.md
// section 3: no allocation after start-up, proven by the allocation counter). A new thread's
// first steps can allocate: under AddressSanitizer the runtime's per-thread set-up makes three
// callocs in the new thread before its entry function runs. pthread_create returns before the
// thread has been scheduled, so on a busy machine that set-up could land after the caller has
// started counting and be blamed on the cycles. start_thread_and_wait returns only once the new
// thread runs its entry function.
#pragma once

#include <pthread.h>

namespace traverse::rcs {

// pthread_create(thread, attr, entry, arg), then waits until the thread has begun `entry`.
// Returns pthread_create's error code (0 on success); start-up code only (it blocks).
int start_thread_and_wait(pthread_t& thread, const pthread_attr_t* attr, void* (*entry)(void*),
                          void* arg);

// Marks the calling thread as a helper outside every cycle: the allocation counter then counts
// its allocations apart from the control loop's (allocation_counter.hpp). Never allocates.
void mark_helper_thread();

}  // namespace traverse::rcs
