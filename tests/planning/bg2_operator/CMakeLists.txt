# The operator link node over a real loopback UDP socket, with BG0 comms and a mock drive base
# (docs/security.md): an e-stop reaches the wheels within 2 comms cycles, nothing allocates, the
# counter survives a restart.
traverse_add_test(operator_link_node_test
                  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/operator_link_node_test.cpp
                          ${PROJECT_SOURCE_DIR}/tests/planning/bg0_comms/mock_drive_base.cpp
                  LIBS traverse_operator_link_node traverse_comms_node traverse_drive_base_peer
                  LABELS planning TIMEOUT 120)
target_compile_definitions(operator_link_node_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
