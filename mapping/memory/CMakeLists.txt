# The remembered WM2 map (DESIGN.md section 6; paper section 4): a fixed global raster saved and
# loaded through the saved-file format.
traverse_add_library(traverse_map_memory SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/map_memory.cpp
                     LIBS traverse_rcs_saved_file)
