# Tests for the channel placement loader, the parameter descriptor rows, CRC-32C and the wire encoding.
traverse_add_test(channel_config_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/channel_config_test.cpp
                  LIBS traverse_rcs_config TIMEOUT 60)
traverse_add_test(config_params_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/config_params_test.cpp
                  LIBS traverse_rcs_config TIMEOUT 60)
traverse_add_test(crc32c_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/crc32c_test.cpp
                  LIBS traverse_rcs_wire TIMEOUT 60)
traverse_add_test(wire_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/wire_test.cpp
                  LIBS traverse_rcs_wire TIMEOUT 120)
# The example placement file in config/ is loaded as a test, so it cannot rot.
target_compile_definitions(channel_config_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The authentication trailer (libsodium HMAC-SHA-256) and the operator key file.
traverse_add_test(wire_auth_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/wire_auth_test.cpp
                  LIBS traverse_rcs_wire TIMEOUT 120)
traverse_add_test(operator_key_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/operator_key_test.cpp
                  LIBS traverse_rcs_operator_key TIMEOUT 60)
