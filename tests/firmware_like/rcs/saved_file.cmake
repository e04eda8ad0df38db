# Tests of the saved-file format: damage of every kind is refused with its message, the replace is
# atomic, and nothing allocates.
traverse_add_test(saved_file_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/saved_file_test.cpp
                  LIBS traverse_rcs_saved_file TIMEOUT 120)
