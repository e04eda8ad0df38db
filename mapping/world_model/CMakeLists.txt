# What WM1 and WM2 share (DESIGN.md sections 1 and 6; paper section 4): the loader of
# config/world_model.toml, the map layers message view, batch insertion and the status words.
traverse_add_library(traverse_wm_config SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/wm_config.cpp
                     LIBS traverse_map_cells traverse_rcs_config)
