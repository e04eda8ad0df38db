# BG2 supervisor (DESIGN.md sections 1 and 7; paper section 5; docs/supervisor.md): the mission
# supervisor of planning/mission bound to the goal file, module status and command channels.
traverse_add_library(traverse_supervisor_node
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/supervisor_node.cpp
  LIBS traverse_supervisor traverse_msg traverse_rcs_node)
