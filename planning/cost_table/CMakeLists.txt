# BG2 cost table (DESIGN.md section 7; docs/planner.md): terrain costs to A* step multipliers with
# the heading bias, and its loader for config/planner.toml.
traverse_add_library(traverse_cost_table
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/cost_table.cpp ${CMAKE_CURRENT_SOURCE_DIR}/planner_config.cpp
  LIBS traverse_astar traverse_rcs_config)
