# Tests of the BG0 comms node (DESIGN.md sections 1 and 5): in lockstep against a mock drive base
# over a socketpair carrying struct can_frame.
traverse_add_test(comms_node_test
                  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/comms_node_test.cpp
                          ${CMAKE_CURRENT_SOURCE_DIR}/mock_drive_base.cpp
                  LIBS traverse_comms_node traverse_drive_base_peer LABELS planning TIMEOUT 120)
target_compile_definitions(comms_node_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
