# Clocks (monotonic and virtual), the lateness histogram and the executive (DESIGN.md section 3).
traverse_add_library(traverse_rcs_executive
                     SOURCES ${CMAKE_CURRENT_LIST_DIR}/clock.cpp ${CMAKE_CURRENT_LIST_DIR}/executive.cpp
                     LIBS traverse_rcs_base traverse_rcs_thread_start Threads::Threads)
list(APPEND TRAVERSE_RCS_PARTS traverse_rcs_executive)
