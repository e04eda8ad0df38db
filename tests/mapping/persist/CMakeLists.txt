# Tests of the saved-file format (DESIGN.md section 6): damage of every kind is refused with its
# message, the replace is atomic, and nothing allocates.
traverse_add_test(saved_file_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/saved_file_test.cpp
                  LIBS traverse_saved_file LABELS mapping TIMEOUT 120)
