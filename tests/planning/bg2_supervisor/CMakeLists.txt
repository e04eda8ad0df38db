# Tests of the BG2 supervisor node (DESIGN.md sections 1 and 7): the mission through the command
# and status channels in lockstep.
traverse_add_test(supervisor_node_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/supervisor_node_test.cpp
                  LIBS traverse_supervisor_node LABELS planning TIMEOUT 120)
