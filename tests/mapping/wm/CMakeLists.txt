# Tests of the WM1 and WM2 nodes (DESIGN.md sections 1 and 6; paper section 4): in lockstep with
# local channels, known answers computed by hand, and no allocation per cycle.
traverse_add_test(wm1_node_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/wm1_node_test.cpp
                  LIBS traverse_wm_nodes LABELS mapping TIMEOUT 120)
traverse_add_test(wm2_node_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/wm2_node_test.cpp
                  LIBS traverse_wm_nodes LABELS mapping TIMEOUT 120)
traverse_add_test(wm_config_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/wm_config_test.cpp
                  LIBS traverse_wm_config LABELS mapping TIMEOUT 60)
target_compile_definitions(wm_config_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
