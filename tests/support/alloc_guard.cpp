// See alloc_guard.hpp. The counting itself is firmware_like/rcs/allocation_counter, shared
// with the programs that report their own allocations.
#include "tests/support/alloc_guard.hpp"

#include <Eigen/Core>

#include "firmware_like/rcs/allocation_counter.hpp"

namespace traverse::test {
std::uint64_t allocation_count() {
  return rcs::allocation_count();
}
bool allocation_counting_active() {
  return true;
}
bool set_eigen_malloc_allowed(bool allowed) {
  const bool was = Eigen::internal::is_malloc_allowed();
  Eigen::internal::set_is_malloc_allowed(allowed);
  return was;
}
}  // namespace traverse::test
