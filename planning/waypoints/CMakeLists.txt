# BG2 waypoint generator (DESIGN.md section 7; paper section 5): path pricing, the choice between
# the A* path and the remembered route, resampling to local waypoints, and the replan policy.
traverse_add_library(traverse_waypoints
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/path_cost.cpp ${CMAKE_CURRENT_SOURCE_DIR}/waypoint_generator.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/replan_policy.cpp
  LIBS traverse_msg traverse_rcs_base)
