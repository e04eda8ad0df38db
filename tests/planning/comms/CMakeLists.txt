# Tests of the BG0 comms interface's rules (DESIGN.md sections 1 and 5): the limiter and the safety
# rules in virtual time (the node's tests are in tests/planning/bg0_comms).
traverse_add_test(drive_limiter_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/drive_limiter_test.cpp
                  LIBS traverse_comms_interface LABELS planning TIMEOUT 60)
traverse_add_test(comms_interface_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/comms_interface_test.cpp
                  LIBS traverse_comms_interface LABELS planning TIMEOUT 60)
traverse_add_test(comms_config_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/comms_config_test.cpp
                  LIBS traverse_comms_interface LABELS planning TIMEOUT 60)
target_compile_definitions(comms_config_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
