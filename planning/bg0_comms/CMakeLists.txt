# BG0 comms (DESIGN.md sections 1 and 5): the node that binds planning/comms's limiter and safety
# rules to the drive command channel and the drive base over CAN, at 50 Hz.
traverse_add_library(traverse_comms_node
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/comms_node.cpp
  LIBS traverse_comms_interface traverse_rcs_node traverse_can traverse_vehicle_protocol)
