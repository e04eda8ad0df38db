# The executables: which nodes run in which process, composed from a config file.
traverse_add_library(traverse_boards
  SOURCES demo_nodes.cpp demo_board.cpp demo_command.cpp hierarchy_table.cpp
  LIBS traverse_rcs traverse_msg)

include(${CMAKE_CURRENT_SOURCE_DIR}/plan_command.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/stereo_command.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/controller_board.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/run_command.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/sim_snapshot_command.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/classify_command.cmake)

# `traverse`: the one program with subcommands (demo, watch, nmea, can decode, can dump).
traverse_add_executable(traverse SOURCES traverse_main.cpp
  LIBS traverse_boards traverse_nmea traverse_vehicle_protocol traverse_can traverse_plan_command
  traverse_stereo_command traverse_classify_command)

# `traverse sim ...`: host builds only (TRAVERSE_SIM guards the subcommands in traverse_main.cpp).
if(NOT CMAKE_CROSSCOMPILING)
  target_link_libraries(traverse PRIVATE traverse_sim_snapshot_command traverse_run_command)
  target_compile_definitions(traverse PRIVATE TRAVERSE_SIM=1)
endif()
