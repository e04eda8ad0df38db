# BG1 waypoint follower (DESIGN.md section 7; paper section 5): the preset trajectory sets, goal
# selection, scoring on the WM1 grid, side clearance, and its config file loader.
traverse_add_library(traverse_follower
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/trajectory_set.cpp ${CMAKE_CURRENT_SOURCE_DIR}/goal_point.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/follower.cpp ${CMAKE_CURRENT_SOURCE_DIR}/side_clearance.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/follower_config.cpp
  LIBS traverse_msg traverse_rcs_base traverse_rcs_config)
