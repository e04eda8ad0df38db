# The executables: which nodes run in which process, composed from a config file.
traverse_add_library(traverse_boards
  SOURCES demo_nodes.cpp demo_board.cpp demo_command.cpp hierarchy_table.cpp
  LIBS traverse_rcs traverse_msg)

include(${CMAKE_CURRENT_SOURCE_DIR}/plan_command.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/stereo_command.cmake)

# `traverse`: the one program with subcommands (demo, watch, nmea, can decode, can dump).
traverse_add_executable(traverse SOURCES traverse_main.cpp
  LIBS traverse_boards traverse_nmea traverse_vehicle_protocol traverse_can traverse_plan_command
  traverse_stereo_command)
