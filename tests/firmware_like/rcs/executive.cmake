# Clocks, the lateness histogram and the executive (DESIGN.md section 3).
traverse_add_test(clock_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/clock_test.cpp ${CMAKE_CURRENT_LIST_DIR}/latency_histogram_test.cpp
  LIBS traverse_rcs_executive
  LABELS concurrency)
traverse_add_test(executive_lockstep_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/executive_lockstep_test.cpp
  LIBS traverse_rcs_executive)
traverse_add_test(executive_realtime_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/executive_realtime_test.cpp
  LIBS traverse_rcs_executive
  LABELS concurrency
  TIMEOUT 120)
