# Linked into every test binary: counts heap allocations (DESIGN.md section 3).
add_library(traverse_test_support STATIC alloc_guard.cpp)
find_package(Eigen3 REQUIRED NO_MODULE)
target_link_libraries(traverse_test_support PUBLIC GTest::gtest Eigen3::Eigen traverse_allocation_counter
                      PRIVATE traverse_warnings)
# Eigen's own check: any Eigen heap allocation while malloc is disallowed asserts.
target_compile_definitions(traverse_test_support PUBLIC EIGEN_RUNTIME_NO_MALLOC)
