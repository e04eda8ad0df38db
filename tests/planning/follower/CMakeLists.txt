# Tests of the BG1 follower (DESIGN.md section 7): trajectory generation, goal selection, choices
# on crafted WM1 maps, slowing on poor ground, no allocations, and the config file.
traverse_add_test(follower_test
                  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/trajectory_set_test.cpp
                          ${CMAKE_CURRENT_SOURCE_DIR}/goal_point_test.cpp
                          ${CMAKE_CURRENT_SOURCE_DIR}/follower_test.cpp
                  LIBS traverse_follower LABELS planning TIMEOUT 120)
traverse_add_test(follower_config_test
                  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/follower_config_test.cpp
                  LIBS traverse_follower LABELS planning TIMEOUT 120)
target_compile_definitions(follower_config_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
