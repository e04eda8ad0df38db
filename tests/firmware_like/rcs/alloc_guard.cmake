traverse_add_test(alloc_guard_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/alloc_guard_test.cpp)
