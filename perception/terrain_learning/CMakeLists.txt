# SP2 terrain learning (paper section 3.2; DESIGN.md sections 1 and 3; docs/terrain-learning.md):
# appearance models of the terrain learned from SP1's labelled points and from experience, and
# the config loader. OpenCV-free. Its map is mapping/grid's ScrollingGrid (a header-only
# container; SP2 reads no world-model state).
traverse_add_library(
  traverse_terrain_learning
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/terrain_features.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/terrain_learner.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/terrain_config.cpp
  LIBS traverse_scrolling_grid traverse_vehicle_frame traverse_obstacles traverse_msg traverse_rcs_saved_file
       traverse_rcs_config traverse_rcs_wire)
