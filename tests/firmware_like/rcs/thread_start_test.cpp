// start_thread_and_wait: the new thread has begun when it returns, so its own start-up (three
// callocs in the new thread under AddressSanitizer) is never counted after the caller starts
// counting; the entry function gets its argument, and an error from pthread_create comes back.
#include "firmware_like/rcs/thread_start.hpp"

#include <gtest/gtest.h>
#include <semaphore.h>

#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <thread>

#include "firmware_like/rcs/allocation_counter.hpp"
#include "tests/support/alloc_guard.hpp"

namespace traverse::rcs {
namespace {

struct Blocked {
  std::atomic<bool> entered{false};
  sem_t release;
  int value = 0;
};

void* block_until_released(void* arg) {
  auto* b = static_cast<Blocked*>(arg);
  b->value = 42;
  b->entered.store(true, std::memory_order_release);
  while (sem_wait(&b->release) != 0 && errno == EINTR) {
  }
  return nullptr;
}

TEST(StartThreadAndWait, TheThreadsStartUpIsOverWhenItReturns) {
  // Repeated: with a plain pthread_create the thread is often not yet scheduled on return, and
  // its start-up allocations (under ASan) would then fall between the two counts.
  for (int round = 0; round < 20; ++round) {
    Blocked blocked;
    ASSERT_EQ(sem_init(&blocked.release, 0, 0), 0);
    pthread_t thread{};
    ASSERT_EQ(start_thread_and_wait(thread, nullptr, &block_until_released, &blocked), 0);
    const test::AllocationGuard guard;
    while (!blocked.entered.load(std::memory_order_acquire))
      std::this_thread::yield();
    EXPECT_EQ(guard.count(), 0u) << "round " << round;
    EXPECT_EQ(blocked.value, 42);
    sem_post(&blocked.release);
    pthread_join(thread, nullptr);
    sem_destroy(&blocked.release);
  }
  EXPECT_TRUE(test::allocation_counting_active());
}

TEST(StartThreadAndWait, AnErrorFromPthreadCreateIsReturnedWithoutWaiting) {
  pthread_attr_t attr;
  ASSERT_EQ(pthread_attr_init(&attr), 0);
  // A stack no address space can hold: pthread_create fails, and the caller must not wait for a
  // thread that never started.
  ASSERT_EQ(pthread_attr_setstacksize(&attr, SIZE_MAX & ~static_cast<std::size_t>(0xFFFFF)), 0);
  Blocked blocked;
  ASSERT_EQ(sem_init(&blocked.release, 0, 1), 0);
  pthread_t thread{};
  EXPECT_NE(start_thread_and_wait(thread, &attr, &block_until_released, &blocked), 0);
  EXPECT_FALSE(blocked.entered.load());
  pthread_attr_destroy(&attr);
  sem_destroy(&blocked.release);
}

// ::operator new itself, which unlike a new-expression the compiler may not leave out.
std::atomic<void*> g_allocated{nullptr};
void allocate_one() {
  g_allocated.store(::operator new(64));
  ::operator delete(g_allocated.exchange(nullptr));
}

// A helper thread's allocations are counted apart: the control loop's count (the cycles' threads
// and the main thread) does not see them, the helpers' does, and every thread's sum stays whole.
TEST(MarkHelperThread, AHelpersAllocationsAreCountedApartFromTheControlLoops) {
  ASSERT_TRUE(test::allocation_counting_active());
  const std::uint64_t control_before = control_allocation_count();
  const std::uint64_t helper_before = helper_allocation_count();
  const std::uint64_t all_before = allocation_count();
  std::thread helper([] {
    mark_helper_thread();
    for (int i = 0; i < 10; ++i)
      allocate_one();
  });
  helper.join();
  EXPECT_GE(helper_allocation_count() - helper_before, 10u);
  const std::uint64_t control_mid = control_allocation_count();
  EXPECT_LT(control_mid - control_before, 10u) << "the helper's ten were counted as the loop's";
  allocate_one();  // the main thread is the control loop's
  EXPECT_EQ(control_allocation_count() - control_mid, 1u);
  EXPECT_EQ(allocation_count() - all_before, (control_allocation_count() - control_before) +
                                                 (helper_allocation_count() - helper_before));
}

}  // namespace
}  // namespace traverse::rcs
