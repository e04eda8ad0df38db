# BG2 planner (DESIGN.md sections 1 and 7; paper section 5; docs/bg-nodes.md): the waypoint
# generator and A* over WM2 and the remembered route, bound to channels and a rate.
traverse_add_library(traverse_planner_node
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/planner_node.cpp
  LIBS traverse_cost_table traverse_astar traverse_waypoints traverse_route traverse_msg
       traverse_rcs_node traverse_rcs_background_saver)
