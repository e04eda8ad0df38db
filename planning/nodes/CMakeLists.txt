# The behaviour-generation nodes (DESIGN.md sections 1 and 7; paper section 5; docs/bg-nodes.md):
# BG2 planner (waypoint generator + A*), BG1 follower with the behaviours, BG2 supervisor. Each
# binds its plain algorithm library to channels and a rate; traverse_bg_nodes is all three.
traverse_add_library(traverse_planner_node
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/planner_node.cpp
  LIBS traverse_cost_table traverse_astar traverse_waypoints traverse_route traverse_msg
       traverse_rcs_node)
traverse_add_library(traverse_follower_node
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/follower_node.cpp
  LIBS traverse_behaviours traverse_follower traverse_msg traverse_rcs_node)
traverse_add_library(traverse_supervisor_node
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/supervisor_node.cpp
  LIBS traverse_supervisor traverse_msg traverse_rcs_node)
traverse_add_library(traverse_bg_nodes
  LIBS traverse_planner_node traverse_follower_node traverse_supervisor_node)
