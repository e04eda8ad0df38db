#The learnt files committed as one set : a manifest and the previous versions(saved_set.hpp).
traverse_add_library(traverse_rcs_saved_set SOURCES ${CMAKE_CURRENT_LIST_DIR} /
                     saved_set.cpp LIBS traverse_rcs_saved_file)
    list(APPEND TRAVERSE_RCS_PARTS traverse_rcs_saved_set)
