# Tests of the BG2 cost table and its config (DESIGN.md section 7).
traverse_add_test(cost_table_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/cost_table_test.cpp
                  LIBS traverse_cost_table LABELS planning TIMEOUT 120)
traverse_add_test(planner_config_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/planner_config_test.cpp
                  LIBS traverse_cost_table LABELS planning TIMEOUT 60)
target_compile_definitions(planner_config_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
