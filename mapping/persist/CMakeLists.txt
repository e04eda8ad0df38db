# Saved files (DESIGN.md section 6): the versioned, checksummed, atomically replaced file format
# shared by the map memory and the route memory.
traverse_add_library(traverse_saved_file SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/saved_file.cpp
                     LIBS traverse_rcs_wire)
