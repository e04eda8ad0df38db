# Tests of what WM1 and WM2 share: the config/world_model.toml loader.
traverse_add_test(wm_config_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/wm_config_test.cpp
                  LIBS traverse_wm_config LABELS mapping TIMEOUT 60)
target_compile_definitions(wm_config_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The operator's confidence and elevation layers (map_layers.hpp) on a small known map.
traverse_add_test(map_surface_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/map_surface_test.cpp
                  LIBS traverse_wm1_node LABELS mapping TIMEOUT 60)
