# The vehicle images (DESIGN.md section 2): which nodes run on which board, composed from config.
# Only what runs on a vehicle board lives here: no simulator, no reports, no pictures.
add_subdirectory(demo)

# The controller board (docs/architecture.md): the whole hierarchy composed from config/. Built
# for the boards too: it needs no OpenCV and no simulator.
traverse_add_library(traverse_controller_board
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/controller_board.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/rate_group_table.cpp
  LIBS traverse_sp1_node traverse_sp1_colour traverse_spc_node traverse_sp2_node
       traverse_pose_node traverse_pose traverse_wm1_node traverse_wm2_node traverse_wm_config
       traverse_map_cells traverse_planner_node traverse_follower_node traverse_supervisor_node
       traverse_comms_node traverse_comms_interface traverse_stereo_config traverse_obstacles
       traverse_operator_link_node
       traverse_color_model traverse_contact traverse_cost_table traverse_follower
       traverse_behaviours traverse_supervisor traverse_vehicle_protocol traverse_rcs traverse_udp
       traverse_recorder)
add_subdirectory(vehicle)
