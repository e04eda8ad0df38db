# BG1 follower (DESIGN.md sections 1 and 7; paper section 5; docs/bg-nodes.md): the waypoint
# follower and the behaviours over WM1, bound to channels and a rate.
traverse_add_library(traverse_follower_node
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/follower_node.cpp
  LIBS traverse_behaviours traverse_follower traverse_msg traverse_rcs_node)
