# The background saver: results, refusals, bounded flush and stop, no allocation after start, and
# owners racing the thread (so the ThreadSanitizer preset runs it: label concurrency).
traverse_add_test(background_saver_test
                  SOURCES ${CMAKE_CURRENT_LIST_DIR}/background_saver_test.cpp
                  LIBS traverse_rcs_background_saver LABELS concurrency TIMEOUT 120)
