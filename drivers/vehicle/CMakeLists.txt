# The vehicle protocol as data (DESIGN.md section 5): DBC parser, signal codec, counter and
# checksum and the logical signal mapping table.
traverse_add_library(
  traverse_vehicle_protocol
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/dbc.cpp ${CMAKE_CURRENT_SOURCE_DIR}/signal_codec.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/frame_integrity.cpp ${CMAKE_CURRENT_SOURCE_DIR}/signal_map.cpp
  LIBS traverse_rcs_config traverse_can)

# The drive base's side of the protocol (drive_base_peer.hpp): the one peer the simulator's drive
# base and the comms tests share. Builds for the boards too.
traverse_add_library(traverse_drive_base_peer
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/drive_base_peer.cpp
  LIBS traverse_vehicle_protocol traverse_can)
