# Wake-up latency of the real-time executive vs a naive relative-sleep loop (plain main, --help).
traverse_add_executable(wakeup_latency
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/wakeup_latency.cpp
  LIBS traverse_rcs_executive)
