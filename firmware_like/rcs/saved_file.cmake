# Saved files (DESIGN.md sections 6 and 7): one versioned, checksummed, atomically replaced file
# format for everything remembered between runs (map memory, route, colour models).
traverse_add_library(traverse_rcs_saved_file SOURCES ${CMAKE_CURRENT_LIST_DIR}/saved_file.cpp
                     LIBS traverse_rcs_wire)
list(APPEND TRAVERSE_RCS_PARTS traverse_rcs_saved_file)
