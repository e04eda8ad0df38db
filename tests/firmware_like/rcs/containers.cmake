# Fixed-capacity containers: behaviour against std:: references, element lifetime, errors and
# zero allocations; the SPSC ring also between two real threads (run by the ThreadSanitizer preset).
traverse_add_test(containers_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/static_vector_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/overwrite_ring_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/fixed_pool_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/spsc_ring_test.cpp
  LIBS traverse_rcs_containers
  TIMEOUT 120)
traverse_add_test(spsc_ring_threads_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/spsc_ring_threads_test.cpp
  LIBS traverse_rcs_containers Threads::Threads
  LABELS concurrency
  TIMEOUT 120)
