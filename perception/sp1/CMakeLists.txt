# SP1, one per eye (paper section 3.1; DESIGN.md sections 1 and 3; docs/sp1-nodes.md): the node that
# binds the stereo, obstacle and colour algorithms to a frame ring, channels and a rate.
# OpenCV-free; the OpenCV rectification stage is a separate host-only library.
traverse_add_library(traverse_sp1_node SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/sp1_node.cpp
                     ${CMAKE_CURRENT_SOURCE_DIR}/pose_at_time.cpp
                     LIBS traverse_rcs_node traverse_msg traverse_camera_frame
                          traverse_stereo_matcher traverse_stereo_reprojection traverse_obstacles)
if(NOT CMAKE_CROSSCOMPILING)
  # Header-only: StereoRectifier behind RectifyStage (opencv_rectify_stage.hpp).
  traverse_add_library(traverse_sp1_rectify LIBS traverse_sp1_node traverse_stereo_rectifier)
endif()
# Header-only: the colour-model classifier behind ColourStage (colour_stage.hpp).
traverse_add_library(traverse_sp1_colour LIBS traverse_sp1_node traverse_color_model)
