# WM2 (DESIGN.md sections 1 and 6; paper section 4): the 200x200 global map at 0.6 m with the map
# memory kept between runs, the node that binds them to channels and a rate.
traverse_add_library(traverse_wm2_node SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/wm2_node.cpp
  LIBS traverse_wm_config traverse_map_cells traverse_map_memory traverse_msg traverse_rcs_node
       traverse_rcs_background_saver
       traverse_rcs_wire)
