# The planning modules' parameter tables against their shipped TOML files and docs/config.md
# (issue 25: one definition per parameter).
traverse_add_test(planning_params_test
                  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/planning_params_test.cpp
                  LIBS traverse_behaviours traverse_comms_interface traverse_cost_table traverse_follower
                       traverse_supervisor
                  LABELS planning TIMEOUT 60)
target_compile_definitions(planning_params_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
