# Map cells, confidence-based mapping and cost fusion (DESIGN.md section 6; paper section 4), with
# the loader of config/mapping.toml.
traverse_add_library(traverse_map_cells
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/fusion.cpp ${CMAKE_CURRENT_SOURCE_DIR}/fusion_config.cpp
  LIBS traverse_scrolling_grid traverse_rcs_config)
