# The background saver (issue 26 item 3; DESIGN.md sections 3 and 6): one thread outside every rate
# group writes the saved files that cycles hand it in preallocated buffers; save_job.cpp is the
# commanded save and the periodic checkpoint that WM2 and the BG2 planner run through it.
traverse_add_library(
  traverse_rcs_background_saver
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/background_saver.cpp ${CMAKE_CURRENT_LIST_DIR}/save_job.cpp
  LIBS traverse_rcs_saved_file traverse_rcs_base traverse_rcs_thread_start Threads::Threads)
list(APPEND TRAVERSE_RCS_PARTS traverse_rcs_background_saver)
