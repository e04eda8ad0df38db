# The BG0 comms interface's rules (DESIGN.md sections 1 and 5): drive limits, the watchdog and the
# e-stop as a plain library; planning/bg0_comms binds them to channels and the drive base.
traverse_add_library(traverse_comms_interface
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/drive_limiter.cpp ${CMAKE_CURRENT_SOURCE_DIR}/comms_interface.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/comms_config.cpp
  LIBS traverse_msg traverse_rcs_base traverse_rcs_config)
