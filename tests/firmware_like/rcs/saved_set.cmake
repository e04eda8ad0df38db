# The learnt files committed as one set.
traverse_add_test(saved_set_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/saved_set_test.cpp
                  LIBS traverse_rcs_saved_set)
