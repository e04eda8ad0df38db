# WM1 (DESIGN.md sections 1 and 6; paper section 4): the 200x200 local map at 0.2 m, the node that
# binds the map cells and the scrolling grid to channels and a rate.
traverse_add_library(traverse_wm1_node SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/wm1_node.cpp
  LIBS traverse_wm_config traverse_map_cells traverse_msg traverse_rcs_node traverse_rcs_wire)
