# Tests of the BG2 A* planner (DESIGN.md section 7): against a brute-force Dijkstra on random
# grids, against the Moving AI benchmark's published optimal lengths (the `traverse plan` tool's tests are in
# tests/tools).
traverse_add_test(grid_astar_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/grid_astar_test.cpp
                  LIBS traverse_astar LABELS planning TIMEOUT 120)
traverse_add_test(movingai_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/movingai_test.cpp
                  LIBS traverse_movingai LABELS planning TIMEOUT 120)
target_compile_definitions(movingai_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
traverse_add_test(taut_path_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/taut_path_test.cpp
                  LIBS traverse_astar LABELS planning TIMEOUT 120)
