# Tests of the vehicle protocol (DESIGN.md section 5): DBC parser and codec against the cantools
# test files (tests/fixtures/dbc) and the Traverse drive-base protocol.
foreach(test dbc_codec_test drive_base_protocol_test)
  traverse_add_test(${test} SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/${test}.cpp
                    LIBS traverse_vehicle_protocol LABELS drivers TIMEOUT 60)
  target_compile_definitions(${test} PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()

# The one drive-base peer (drivers/vehicle/drive_base_peer.hpp) over a socketpair.
traverse_add_test(drive_base_peer_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/drive_base_peer_test.cpp
                  LIBS traverse_drive_base_peer LABELS drivers TIMEOUT 60)
target_compile_definitions(drive_base_peer_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
