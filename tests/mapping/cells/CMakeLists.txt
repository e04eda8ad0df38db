# Tests of the map cells (DESIGN.md section 6): confidence-based mapping and fusion with hand-worked
# values, inserting frames into a grid, and the config file's errors.
traverse_add_test(map_fusion_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/fusion_test.cpp
                  LIBS traverse_map_cells LABELS mapping TIMEOUT 120)
traverse_add_test(map_update_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/map_update_test.cpp
                  LIBS traverse_map_cells LABELS mapping TIMEOUT 120)
traverse_add_test(fusion_config_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/fusion_config_test.cpp
                  LIBS traverse_map_cells LABELS mapping TIMEOUT 120)
target_compile_definitions(fusion_config_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
