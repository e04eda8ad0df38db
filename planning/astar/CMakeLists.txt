# BG2 A* planner (DESIGN.md section 7; docs/planner.md): the fixed-size grid search (header-only,
# cycle-safe) and the Moving AI benchmark loaders (start-up and tool code).
traverse_add_library(traverse_astar)
traverse_add_library(traverse_movingai SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/movingai.cpp
                     LIBS traverse_astar traverse_rcs_config)
