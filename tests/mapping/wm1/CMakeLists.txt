# Tests of the WM1 node (DESIGN.md sections 1 and 6; paper section 4): in lockstep with local
# channels, known answers computed by hand, and no allocation per cycle.
traverse_add_test(wm1_node_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/wm1_node_test.cpp
                  LIBS traverse_wm1_node LABELS mapping TIMEOUT 120)
