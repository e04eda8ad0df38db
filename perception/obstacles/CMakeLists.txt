# SP1 obstacle detection (paper section 3.1.1; DESIGN.md sections 1 and 3; docs/obstacles.md):
# the column-by-column labeler, negative obstacles from a fine ground map, cost cells and
# labelled points for SP2, and the config loader. OpenCV-free: builds for every board.
# The vehicle-to-local transform is its own header-only library, shared with SPc (contact).
traverse_add_library(traverse_vehicle_frame LIBS traverse_msg)
traverse_add_library(traverse_obstacles
                     SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/obstacle_labeler.cpp
                             ${CMAKE_CURRENT_SOURCE_DIR}/negative_obstacles.cpp
                             ${CMAKE_CURRENT_SOURCE_DIR}/cost_cells.cpp
                             ${CMAKE_CURRENT_SOURCE_DIR}/obstacle_config.cpp
                     LIBS traverse_vehicle_frame traverse_msg traverse_rcs_config)
