# Helper threads whose start-up is over before the caller starts counting allocations.
traverse_add_test(thread_start_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/thread_start_test.cpp
                  LIBS traverse_rcs_thread_start LABELS concurrency)
