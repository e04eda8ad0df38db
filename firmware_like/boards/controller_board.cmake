#The controller board(docs / controller.md) : the whole hierarchy composed from config /.Built for
#the boards too : it needs no OpenCV and no simulator.
traverse_add_library(
    traverse_controller_board SOURCES ${CMAKE_CURRENT_LIST_DIR} /
    controller_board.cpp LIBS traverse_boards traverse_sp1_node traverse_sp1_colour
        traverse_spc_node traverse_sp2_node traverse_pose_node traverse_pose traverse_wm_nodes traverse_wm_config
            traverse_map_cells traverse_bg_nodes traverse_comms_node traverse_comms_interface
                traverse_stereo_config traverse_obstacles traverse_color_model traverse_contact
                    traverse_cost_table traverse_follower traverse_behaviours traverse_supervisor
                        traverse_vehicle_protocol traverse_rcs)
