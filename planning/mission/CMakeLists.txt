# The BG2 mission logic (DESIGN.md sections 1 and 7; paper section 5): the goal file, the mission
# state machine with module health watching, and its config loader.
traverse_add_library(traverse_supervisor
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/goal_file.cpp ${CMAKE_CURRENT_SOURCE_DIR}/mission_supervisor.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/supervisor_config.cpp
  LIBS traverse_rcs_base traverse_rcs_config)
