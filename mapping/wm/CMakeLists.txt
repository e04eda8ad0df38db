# WM1 and WM2 nodes (DESIGN.md sections 1 and 6; paper section 4): the config loader of
# config/world_model.toml and the two nodes that bind the map cells, the scrolling grid and the
# map memory to channels and a rate.
traverse_add_library(traverse_wm_config SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/wm_config.cpp
                     LIBS traverse_map_cells traverse_rcs_config)
traverse_add_library(traverse_wm_nodes
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/wm1_node.cpp ${CMAKE_CURRENT_SOURCE_DIR}/wm2_node.cpp
  LIBS traverse_wm_config traverse_map_cells traverse_map_memory traverse_msg traverse_rcs_node
       traverse_rcs_wire)
