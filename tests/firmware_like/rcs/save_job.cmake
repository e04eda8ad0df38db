# The commanded save and the periodic checkpoint over the background saver, as WM2 and the BG2
# planner drive them; its thread runs beside the test's cycles (label concurrency: ThreadSanitizer).
traverse_add_test(save_job_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/save_job_test.cpp
                  LIBS traverse_rcs_background_saver LABELS concurrency TIMEOUT 120)
