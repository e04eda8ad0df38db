# Tests of the BG1 follower node (DESIGN.md sections 1, 3 and 7): in lockstep on virtual time over
# local channels, with known answers, and zero allocations per cycle.
traverse_add_test(follower_node_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/follower_node_test.cpp
                  LIBS traverse_follower_node LABELS planning TIMEOUT 300)
