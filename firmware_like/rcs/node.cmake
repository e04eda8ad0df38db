# Nodes with the RCS command/status handshake, and the supervisor skeleton.
traverse_add_library(traverse_rcs_node
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/node.cpp ${CMAKE_CURRENT_LIST_DIR}/supervisor.cpp
          ${CMAKE_CURRENT_LIST_DIR}/kernel_messages.cpp
  LIBS traverse_rcs_channel)
list(APPEND TRAVERSE_RCS_PARTS traverse_rcs_node)
