// The allocation guard must see the allocations it is meant to catch, or every "zero allocations"
// assertion elsewhere would pass vacuously.
#include "tests/support/alloc_guard.hpp"

#include <gtest/gtest.h>
#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "firmware_like/rcs/allocation_counter.hpp"

namespace traverse::test {
namespace {

// Keeps the optimiser from removing an allocation whose result is otherwise unused.
void escape(void* p) {
  asm volatile("" : : "g"(p) : "memory");
}

TEST(AllocGuard, CountsOperatorNew) {
  AllocationGuard guard;
  auto p = std::make_unique<std::array<int, 64>>();
  escape(p.get());
  EXPECT_GE(guard.count(), 1u);
}

TEST(AllocGuard, HeapBytesInUseRiseAndFallWithALiveBlock) {
  constexpr std::uint64_t kBlock = 4u << 20;
  const std::uint64_t before = rcs::heap_bytes_in_use();
  void* p = std::malloc(kBlock);
  escape(p);
  const std::uint64_t during = rcs::heap_bytes_in_use();
  EXPECT_GE(during, before + kBlock);
  std::free(p);
  EXPECT_LT(rcs::heap_bytes_in_use(), during - kBlock / 2);
}

TEST(AllocGuard, CountsMallocFamily) {
  AllocationGuard guard;
  void* a = std::malloc(100);
  void* b = std::calloc(10, 10);
  a = std::realloc(a, 1000);
  void* c = nullptr;
  ASSERT_EQ(posix_memalign(&c, 64, 128), 0);
  escape(a);
  escape(b);
  escape(c);
  EXPECT_GE(guard.count(), 4u);
  std::free(a);
  std::free(b);
  std::free(c);
}

TEST(AllocGuard, CountsGrowingContainers) {
  std::vector<int> v;
  const auto n = allocations_in_steady_state(0, 100, [&] { v.push_back(1); });
  EXPECT_GE(n, 3u);  // geometric growth: at least a few reallocations in 100 pushes
}

TEST(AllocGuard, ZeroForAllocationFreeWork) {
  std::array<int, 16> buffer{};
  int i = 0;
  const auto n = allocations_in_steady_state(10, 1000, [&] { buffer[i++ % 16] += 1; });
  EXPECT_EQ(n, 0u);
}

TEST(AllocGuard, CountsEigenAllocations) {
  AllocationGuard guard;
  Eigen::MatrixXd m = Eigen::MatrixXd::Identity(10, 10);
  escape(m.data());
  EXPECT_GE(guard.count(), 1u);
}

TEST(AllocGuard, FixedSizeEigenAllocatesNothing) {
  Eigen::Matrix<double, 6, 6> a = Eigen::Matrix<double, 6, 6>::Identity();
  Eigen::Matrix<double, 6, 1> x = Eigen::Matrix<double, 6, 1>::Ones();
  const auto n = allocations_in_steady_state(1, 100, [&] {
    x = a * x;
    escape(x.data());
  });
  EXPECT_EQ(n, 0u);
}

#ifndef NDEBUG
// Eigen's check is an assertion, so it exists only where assertions do.
TEST(AllocGuardDeathTest, EigenHeapAllocationInSteadyStateAsserts) {
  EXPECT_DEATH(allocations_in_steady_state(0, 1,
                                           [] {
                                             Eigen::MatrixXd m(8, 8);
                                             escape(m.data());
                                           }),
               "heap allocation is forbidden");
}
#endif

}  // namespace
}  // namespace traverse::test
