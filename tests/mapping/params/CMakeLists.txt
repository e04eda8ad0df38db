# The mapping modules' parameter tables against their shipped TOML files and docs/config.md
# (issue 25: one definition per parameter).
traverse_add_test(mapping_params_test
                  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/mapping_params_test.cpp
                  LIBS traverse_map_cells traverse_wm_config traverse_pose
                  LABELS mapping TIMEOUT 60)
target_compile_definitions(mapping_params_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
