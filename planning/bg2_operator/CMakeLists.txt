# The operator link node (docs/security.md): operator commands by UDP through the operator gate.
traverse_add_library(traverse_operator_link_node
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/operator_link_node.cpp
  LIBS traverse_operator_gate traverse_udp traverse_rcs_channel traverse_rcs_background_saver
       traverse_msg)
