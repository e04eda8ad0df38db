# Tests of the WM2 node (DESIGN.md sections 1 and 6; paper section 4): in lockstep with local
# channels, the map memory, known answers computed by hand, and no allocation per cycle.
traverse_add_test(wm2_node_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/wm2_node_test.cpp
                  LIBS traverse_wm2_node LABELS mapping TIMEOUT 120)
