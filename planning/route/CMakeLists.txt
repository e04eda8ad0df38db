# BG2 route memory (DESIGN.md section 7; paper section 5): recording the driven route, cleaning it
# of loops and excursions at the goal, saving it for the next run and rasterising it as guidance
# for the planner.
traverse_add_library(traverse_route
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/route.cpp ${CMAKE_CURRENT_SOURCE_DIR}/route_clean.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/route_memory.cpp ${CMAKE_CURRENT_SOURCE_DIR}/route_raster.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/map_shortcut_check.cpp
  LIBS traverse_msg traverse_rcs_saved_file traverse_map_memory traverse_rcs_containers)
