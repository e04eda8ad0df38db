# BG0 comms interface (DESIGN.md sections 1 and 5): the limiter and safety rules as a plain
# library, and the node that binds them to channels and the drive base over CAN.
traverse_add_library(traverse_comms_interface
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/drive_limiter.cpp ${CMAKE_CURRENT_SOURCE_DIR}/comms_interface.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/comms_config.cpp
  LIBS traverse_msg traverse_rcs_base traverse_rcs_config)
traverse_add_library(traverse_comms_node
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/comms_node.cpp
  LIBS traverse_comms_interface traverse_rcs_node traverse_can traverse_vehicle_protocol)
