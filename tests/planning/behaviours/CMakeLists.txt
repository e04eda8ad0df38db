# Tests of the BG1 behaviour table (DESIGN.md section 7) in lockstep virtual time with mock
# vehicle status sequences, the fixed-seed generator against reference values, and the config.
traverse_add_test(behaviour_table_test
                  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/behaviour_table_test.cpp
                  LIBS traverse_behaviours LABELS planning TIMEOUT 120)
traverse_add_test(behaviours_config_test
                  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/behaviours_config_test.cpp
                  LIBS traverse_behaviours LABELS planning TIMEOUT 120)
target_compile_definitions(behaviours_config_test
                           PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
