# The counter epoch an authenticated sender keeps across restarts.
traverse_add_test(counter_epoch_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/counter_epoch_test.cpp
                  LIBS traverse_rcs_counter_epoch)
