# The perception modules' parameter tables against their shipped TOML files and docs/config.md
# (issue 25: one definition per parameter).
traverse_add_test(perception_params_test
                  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/perception_params_test.cpp
                  LIBS traverse_obstacles traverse_contact traverse_stereo_config traverse_terrain_learning
                       traverse_color_model
                  LABELS perception TIMEOUT 60)
target_compile_definitions(perception_params_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
