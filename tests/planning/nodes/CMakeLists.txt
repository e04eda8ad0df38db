# Tests of the behaviour-generation nodes (DESIGN.md sections 1, 3 and 7): each node in lockstep
# on virtual time over local channels, with known answers, and zero allocations per cycle.
traverse_add_test(planner_node_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/planner_node_test.cpp
                  LIBS traverse_planner_node LABELS planning TIMEOUT 300)
traverse_add_test(follower_node_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/follower_node_test.cpp
                  LIBS traverse_follower_node LABELS planning TIMEOUT 300)
traverse_add_test(supervisor_node_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/supervisor_node_test.cpp
                  LIBS traverse_supervisor_node LABELS planning TIMEOUT 120)
